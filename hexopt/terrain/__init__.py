"""Terrain: height maps, generators, loaders."""

from hexopt.terrain.heightmap import HeightMap

__all__ = ["HeightMap"]
