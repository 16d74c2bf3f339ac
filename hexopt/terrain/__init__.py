"""Terrain: height maps, generators and real DEMs.

``make_terrain(name, **params)`` builds any of :func:`terrain_names` (see
:mod:`hexopt.terrain.generators` and :mod:`hexopt.terrain.dem`). This package holds values and
their generators only and imports nothing of hexopt but :mod:`hexopt.errors`: terrain files are
:mod:`hexopt.io.terrain_file` (``load_terrain``/``save_terrain``), a problem's ``[terrain]``
table is :mod:`hexopt.pipeline.terrain_spec`, the picture of a map is
:func:`hexopt.viz.terrain.plot_terrain`.
"""

from hexopt.terrain.heightmap import HeightMap
from hexopt.terrain.registry import make_terrain, terrain_names, terrain_parameters

__all__ = ["HeightMap", "make_terrain", "terrain_names", "terrain_parameters"]
