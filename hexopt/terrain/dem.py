"""Real terrain: the two digital elevation models that ship with matplotlib, rescaled.

The founding report trained its foothold classifier on small real height maps: 100 × 100 cells
with heights in [0, 0.05] m. We make the same from matplotlib's sample DEMs
(``matplotlib.cbook.get_sample_data``):

- ``jacksboro``: ``jacksboro_fault_dem.npz``, 344 × 403 cells of 3 arc-second elevation
  [m] (236 … 1076 m) around the Jacksboro fault, Tennessee; its rows run north to south.
- ``topobathy``: ``topobathy.npz``, 91 × 120 cells of topography and bathymetry [m]
  (−1437 … 2205 m) around Vancouver Island; its rows run south to north.

Recipe (deterministic): (1) orient rows so the row index grows northwards (= +y); (2) crop the
central square of side ``min(rows, cols)`` cells; (3) resample it to ``cells × cells`` points
by bilinear interpolation on evenly spaced sample positions spanning the crop corner to corner;
(4) scale the heights affinely to ``[0, max_height]`` (min → 0, max → ``max_height``). The
horizontal scale is then simply ``resolution`` [m/cell]: a 100-cell map at 0.01 m is 0.99 m
wide. This is a shape-preserving toy terrain, not a metric reconstruction: the vertical
exaggeration differs between the two maps.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import TerrainError
from hexopt.terrain.grid import (
    check_count,
    check_non_negative,
    check_positive,
    describe,
    make_grid,
)
from hexopt.terrain.grid import flatten_start as flatten_start_area
from hexopt.terrain.heightmap import HeightMap

#: matplotlib sample file and the array inside it, per DEM name.
SOURCES = {
    "jacksboro": ("jacksboro_fault_dem.npz", "elevation"),
    "topobathy": ("topobathy.npz", "topo"),
}


@cache
def _raw_elevation(name: str) -> NDArray[np.float64]:
    """Read the DEM [m], rows flipped if needed so the row index grows northwards."""
    from matplotlib import cbook

    filename, key = SOURCES[name]
    try:
        data: Any
        with cbook.get_sample_data(filename) as data:  # type: ignore[union-attr]
            elevation = np.asarray(data[key], dtype=np.float64)
            if name == "jacksboro":
                north_to_south = float(data["ymin"]) > float(data["ymax"])
            else:
                north_to_south = bool(np.asarray(data["latitude"])[0] > data["latitude"][-1])
    except (OSError, KeyError) as exc:
        raise TerrainError(
            f"matplotlib sample DEM {filename} is not available: {exc}",
            hint="reinstall matplotlib (its sample data ships with the wheel)",
        ) from exc
    return elevation[::-1] if north_to_south else elevation


def rescale_dem(
    elevation: NDArray[np.float64], cells: int, max_height: float
) -> NDArray[np.float64]:
    """Centre-crop to a square, resample bilinearly to ``cells × cells``, scale to [0, max_height].

    Args:
        elevation: ``[rows, cols]`` heights, any unit, rows along +y.
        cells: Side of the output [cells], ≥ 2.
        max_height: Height [m] of the highest output cell (the lowest is 0).

    Returns:
        ``[cells, cells]`` heights [m].

    """
    from scipy.ndimage import map_coordinates

    rows, cols = elevation.shape
    side = min(rows, cols)
    r0, c0 = (rows - side) // 2, (cols - side) // 2
    square = elevation[r0 : r0 + side, c0 : c0 + side]
    samples = np.linspace(0.0, side - 1.0, cells)
    rr, cc = np.meshgrid(samples, samples, indexing="ij")
    resampled = map_coordinates(square, [rr, cc], order=1, mode="nearest")
    low, high = resampled.min(), resampled.max()
    return (resampled - low) / (high - low) * max_height


def _dem(
    name: str,
    resolution: float,
    cells: int,
    max_height: float,
    origin: Sequence[float] | None,
    flat_start: float,
) -> HeightMap:
    resolution = check_positive("resolution", resolution)
    cells = check_count("cells", cells, 2)
    max_height = check_positive("max_height", max_height)
    flat_start = check_non_negative("flat_start", flat_start)
    heights = rescale_dem(_raw_elevation(name), cells, max_height)
    span = (cells - 1) * resolution
    grid = make_grid(span, span, resolution, origin)
    origin_xy = grid.origin
    if flat_start > 0.0:
        X, Y = grid.mesh()
        level = float(
            np.median(heights[flatten_start_area(X, Y, np.ones_like(X), flat_start) == 0])
        )
        heights = flatten_start_area(X, Y, heights, flat_start, level=level, blend=0.1)
    params: dict[str, object] = {"resolution": resolution, "cells": cells}
    params |= {"max_height": max_height}
    params |= {"origin": origin_xy, "flat_start": flat_start}
    return HeightMap(heights, resolution, origin_xy, describe(name, params))


def jacksboro(
    *,
    resolution: float = 0.01,
    cells: int = 100,
    max_height: float = 0.05,
    origin: Sequence[float] | None = None,
    flat_start: float = 0.0,
) -> HeightMap:
    """Make the Jacksboro fault DEM into a ``cells × cells`` map, heights in [0, max_height] m.

    ``flat_start`` > 0 [m] levels the square ``|x|, |y| ≤ flat_start`` at its median height
    (blended over 0.1 m) so a robot can stand at (0, 0); by default the terrain is untouched.
    """
    return _dem("jacksboro", resolution, cells, max_height, origin, flat_start)


def topobathy(
    *,
    resolution: float = 0.01,
    cells: int = 100,
    max_height: float = 0.05,
    origin: Sequence[float] | None = None,
    flat_start: float = 0.0,
) -> HeightMap:
    """Make the Vancouver Island topography/bathymetry DEM into a map, like :func:`jacksboro`."""
    return _dem("topobathy", resolution, cells, max_height, origin, flat_start)
