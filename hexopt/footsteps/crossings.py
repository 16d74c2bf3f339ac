"""Crossings with a known answer: stone fields and trenches with their exact foothold cost.

The footstep search is measured on terrains whose safe footholds are known from their
geometry, so a failure is the search's, not the cost map's: a stone field (square stones on a
jittered lattice over a pit, some stones missing) and a trench across level ground, both from
:mod:`hexopt.terrain.generators`, with the **exact-geometry cost map** of issue 10: a cell is
safe (cost 0) when every point within ``radius`` of it lies on a top face, else unsafe
(cost 1). :func:`random_crossing` draws one instance of a family with randomised parameters
(the ranges of issue 10's done-when: stones ≥ 9 cm, 12–13 cm pitch, 15–20 cm drops, 20–25 %
missing; trenches ≤ 12 cm wide, 25 cm deep) for the benchmark and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.errors import ConfigError
from hexopt.footsteps.state import Goal
from hexopt.terrain.generators import gap, stepping_stones
from hexopt.terrain.heightmap import HeightMap

#: Families :func:`random_crossing` draws from.
FAMILIES = ("stones", "trench")

#: Half side [m] of the solid start platform of a stone field (wider than the robot).
START_PLATFORM = 0.45


@dataclass(frozen=True, eq=False)
class Crossing:
    """A terrain, its exact-geometry foothold cost and the goal beyond the obstacle.

    Attributes:
        terrain: The height map.
        cost: ``[ny, nx]`` 0 where a foot centred on the cell is safe, 1 elsewhere.
        goal: Goal region on the far side.
        params: The drawn parameters (SI units), for reports.

    """

    terrain: HeightMap
    cost: NDArray[np.float64]
    goal: Goal
    params: dict[str, float]


def exact_cost(terrain: HeightMap, top: NDArray[np.bool_], radius: float = 0.03) -> NDArray:
    """Return ``[ny, nx]`` cost: 0 where every point within ``radius`` [m] is on ``top``, else 1.

    Args:
        terrain: The height map (for its grid).
        top: ``[ny, nx]`` True on the top faces (stone tops, solid ground).
        radius: Safety radius [m] about the foot centre (foot radius plus placement error).

    Raises:
        ConfigError: ``top`` does not match the grid, or ``radius`` is negative.

    """
    top = np.asarray(top, dtype=bool)
    if top.shape != terrain.shape:
        raise ConfigError("top", top.shape, f"must have the height map's shape {terrain.shape}")
    if not radius >= 0:
        raise ConfigError("radius", radius, "must be >= 0 [m]")
    cells = int(np.floor(radius / terrain.resolution + 1e-9))
    offsets = np.arange(-cells, cells + 1)
    disk = offsets[:, None] ** 2 + offsets[None, :] ** 2 <= cells**2
    safe = ndimage.binary_erosion(top, structure=disk, border_value=1) if cells else top
    return np.where(safe, 0.0, 1.0)


def stone_field(
    *,
    stone_size: float,
    spacing: float,
    depth: float,
    missing: float,
    seed: int,
    jitter: float = 0.01,
    length: float = 2.5,
    width: float = 1.2,
) -> tuple[HeightMap, NDArray[np.bool_]]:
    """Stepping stones (tops at z = 0) with a fraction ``missing`` of them removed.

    Returns the height map and its top-face mask. The start platform
    (``|x|, |y| ≤ START_PLATFORM``) is kept; each other stone is removed with probability
    ``missing`` (random generator ``seed``).

    Raises:
        ConfigError: ``missing`` outside [0, 1), or a bad generator parameter.

    """
    if not 0.0 <= missing < 1.0:
        raise ConfigError("missing", missing, "must be in [0, 1)")
    hm = stepping_stones(
        length=length, width=width, stone_size=stone_size, spacing=spacing, depth=depth,
        jitter=jitter, seed=seed, flat_start=START_PLATFORM,
    )  # fmt: skip
    top = hm.heights > -0.5 * depth
    labels, count = ndimage.label(top)
    X, Y = np.meshgrid(hm.x_coords, hm.y_coords)
    platform = np.unique(labels[(np.abs(X) <= START_PLATFORM) & (np.abs(Y) <= START_PLATFORM)])
    drop = np.random.default_rng([seed, 1]).random(count + 1) < missing
    drop[platform] = False
    drop[0] = False
    top &= ~drop[labels]
    name = f"{hm.name}, missing={missing:.3f}"
    return hm.with_heights(np.where(top, 0.0, -depth), name=name), top


def trench(
    *, gap_width: float, depth: float, start_x: float = 0.6, length: float = 2.5, width: float = 1.2
) -> tuple[HeightMap, NDArray[np.bool_]]:
    """Level ground with a trench ``start_x ≤ x < start_x + gap_width``; the map and its top."""
    hm = gap(length=length, width=width, start_x=start_x, gap_width=gap_width, depth=depth)
    return hm, hm.heights > -0.5 * depth


def random_crossing(family: str, seed: int, radius: float = 0.03) -> Crossing:
    """Draw one crossing of ``family`` ('stones' or 'trench') with issue 10's ranges.

    Stones: side U(9, 10) cm, pitch U(12, 13) cm, drop U(15, 20) cm, U(20, 25) % missing,
    goal 1.2 m ahead. Trench: width U(4, 12) cm, 25 cm deep, starting U(0.5, 0.7) m ahead,
    goal 1.4 m ahead.

    Raises:
        ConfigError: unknown family.

    """
    rng = np.random.default_rng([seed, 10])
    if family == "stones":
        params = {
            "stone_size": float(rng.uniform(0.09, 0.10)),
            "spacing": float(rng.uniform(0.12, 0.13)),
            "depth": float(rng.uniform(0.15, 0.20)),
            "missing": float(rng.uniform(0.20, 0.25)),
        }
        hm, top = stone_field(**params, seed=seed)  # type: ignore[arg-type]
        goal = Goal(1.2, 0.0, 0.1)
    elif family == "trench":
        params = {
            "gap_width": float(rng.uniform(0.04, 0.12)),
            "depth": 0.25,
            "start_x": float(rng.uniform(0.5, 0.7)),
        }
        hm, top = trench(**params)
        goal = Goal(1.4, 0.0, 0.1)
    else:
        raise ConfigError("family", family, f"must be one of {', '.join(FAMILIES)}")
    return Crossing(hm, exact_cost(hm, top, radius), goal, params)
