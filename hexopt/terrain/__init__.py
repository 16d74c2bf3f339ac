"""Terrain: height maps, generators, real DEMs, loaders and plots.

``make_terrain(name, **params)`` builds any of :func:`terrain_names` (see
:mod:`hexopt.terrain.generators` and :mod:`hexopt.terrain.dem`); ``terrain_from_spec`` reads a
problem file's terrain table; ``load_terrain``/``save_terrain`` handle files; ``plot_terrain``
draws a map (top view + 3-D view).
"""

from hexopt.terrain.files import load_terrain, open_terrain, save_terrain
from hexopt.terrain.heightmap import HeightMap
from hexopt.terrain.plot import plot_terrain
from hexopt.terrain.registry import (
    make_terrain,
    terrain_from_spec,
    terrain_names,
    terrain_parameters,
)

__all__ = [
    "HeightMap",
    "load_terrain",
    "make_terrain",
    "open_terrain",
    "plot_terrain",
    "save_terrain",
    "terrain_from_spec",
    "terrain_names",
    "terrain_parameters",
]
