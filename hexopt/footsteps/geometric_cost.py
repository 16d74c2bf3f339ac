"""A simple geometric foothold cost, for tests, benchmarks and runs without a learned model.

A cell costs 1 when it lies within ``edge_radius`` of a steep cell (slope above ``max_slope``:
an edge, a riser, a hole wall) or below ``floor`` (the bottom of a pit or gap); elsewhere its
cost grows with the local slope, ``slope / max_slope`` scaled into [0, ``slope_cost``]. Unlike
the learned cost map this is exact on generated terrains, so tests with a known answer do not
depend on a model.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.terrain.heightmap import HeightMap


def geometric_cost(
    terrain: HeightMap,
    *,
    edge_radius: float = 0.03,
    max_slope: float = 0.6,
    floor: float | None = None,
    slope_cost: float = 0.5,
) -> NDArray[np.float64]:
    """Return ``[ny, nx]`` foothold costs in [0, 1] from the terrain's geometry alone.

    Args:
        terrain: The height map.
        edge_radius: Distance [m] from a steep cell within which footholds are forbidden
            (about the foot radius).
        max_slope: Slope [m/m] above which a cell is an edge.
        floor: Cells lower than this [m] are forbidden (pits, gaps); None: no floor.
        slope_cost: Cost of a cell just below ``max_slope``.

    Raises:
        ConfigError: a parameter is out of range.

    """
    if not edge_radius >= 0 or not max_slope > 0 or not 0 <= slope_cost <= 1:
        raise ConfigError(
            "geometric_cost", (edge_radius, max_slope, slope_cost),
            "needs edge_radius >= 0, max_slope > 0, slope_cost in [0, 1]",
        )  # fmt: skip
    gy, gx = np.gradient(terrain.heights, terrain.resolution)
    slope = np.hypot(gx, gy)
    bad = slope > max_slope
    cells = int(np.ceil(edge_radius / terrain.resolution))
    if cells > 0 and bad.any():
        bad = ndimage.binary_dilation(bad, iterations=cells)
    if floor is not None:
        bad |= terrain.heights < floor
    cost = np.clip(slope / max_slope, 0.0, 1.0) * slope_cost
    return np.where(bad, 1.0, cost)
