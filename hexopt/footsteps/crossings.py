"""Crossings with a known answer: stone fields and trenches with their exact foothold cost.

The footstep search is measured on terrains whose safe footholds are known from their
geometry, so a failure is the search's, not the cost map's. The terrains and their truth are
those of :mod:`hexopt.terrain.families` (the one source of procedural terrains with exact
truth): a crossing pins a family's parameters to issue 10's ranges and turns the family's
``safe`` truth into the **exact-geometry cost map** of issue 10: cost 0 where a foot centred on
the cell is safe, 1 elsewhere. The one terrain that is no family, a trench too wide to cross
with solid ground beside it (:func:`bridged_trench`, the detour), gets the same truth.

Issue 10 calls a cell safe when every grid point within 3 cm of it lies on a top face; that is
the families' truth with ``radius`` 2 cm (it tests the grid points within ``radius`` plus one
cell, 1 cm), :data:`CROSSING_RADIUS`.

:func:`random_crossing` draws one instance of a family with randomised parameters (the ranges
of issue 10's done-when: stones 9–10 cm, 12–13 cm pitch, 15–20 cm drops, 20–25 % missing;
trenches 4–12 cm wide, 25 cm deep) for the benchmark and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.state import Goal
from hexopt.terrain.families import FamilyTerrain, make_family, planar_safe_mask
from hexopt.terrain.generators import gap
from hexopt.terrain.heightmap import HeightMap

#: Families :func:`random_crossing` draws from.
FAMILIES = ("stones", "trench", "detour")

#: Half side [m] of the solid start platform of a stone field (wider than the robot).
START_PLATFORM = 0.45

#: Radius [m] of the families' safe truth that gives issue 10's cost (module doc).
CROSSING_RADIUS = 0.02

#: The crossings' map: 2.5 m long (x from −0.5 m), 1.2 m wide [m].
CROSSING_MAP = {"length": 2.5, "width": 1.2}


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


def truth_cost(truth: FamilyTerrain) -> NDArray[np.float64]:
    """Return ``[ny, nx]`` cost of a family terrain's truth: 0 where ``safe``, else 1."""
    return np.where(truth.safe, 0.0, 1.0)


def family_crossing(family: str, seed: int = 0, **params: Any) -> FamilyTerrain:
    """A stone field or trench of :mod:`hexopt.terrain.families` on the crossings' map.

    Stones get the crossings' platform (:data:`START_PLATFORM`), level tops and 1 cm jitter
    unless pinned otherwise; the truth is taken with :data:`CROSSING_RADIUS`.

    Args:
        family: ``"stones"`` or ``"trench"``.
        seed: The family's seed (the stones' layout and which are missing).
        **params: The family's parameters to pin (``stone_size``, ``gap``, ``depth``,
            ``missing``; ``gap_width``, ``depth``, ``start_x``), all others drawn.

    Raises:
        ConfigError: another family, or a parameter the family does not have.

    """
    if family == "stones":
        params = {"jitter": 0.01, "height_variation": 0.0, **params}
    elif family != "trench":
        raise ConfigError("family", family, "crossings of the families are stones or trench")
    return make_family(
        family, seed, **CROSSING_MAP, flat_start=START_PLATFORM, radius=CROSSING_RADIUS, **params
    )


def bridged_trench(
    *,
    bridge_y: float,
    side: int = 1,
    gap_width: float = 0.5,
    depth: float = 0.25,
    start_x: float = 0.6,
    length: float = 2.5,
    width: float = 2.4,
) -> tuple[HeightMap, NDArray[np.float64]]:
    """A trench too wide to cross, except over solid ground beside it; the map and its cost.

    The trench ``start_x ≤ x < start_x + gap_width`` covers ``side · y < bridge_y``
    (``side`` = +1: the bridge is to the left, y > ``bridge_y``; -1: to the right). The cost is
    that of the families' truth (:data:`CROSSING_RADIUS`) off the trench's floor.
    """
    hm = gap(length=length, width=width, start_x=start_x, gap_width=gap_width, depth=depth)
    Y = hm.y_coords[:, None] * np.ones((1, hm.nx))
    hole = (hm.heights < -0.5 * depth) & (side * Y < bridge_y)
    name = f"{hm.name}, bridge at {side:+d}·y >= {bridge_y:.3f}"
    terrain = hm.with_heights(np.where(hole, -depth, 0.0), name=name)
    safe = planar_safe_mask(terrain, CROSSING_RADIUS) & ~hole
    return terrain, np.where(safe, 0.0, 1.0)


def random_crossing(family: str, seed: int) -> Crossing:
    """Draw one crossing of ``family`` (one of :data:`FAMILIES`), issue 10's ranges.

    Stones: side U(9, 10) cm, pitch U(12, 13) cm, drop U(15, 20) cm, U(20, 25) % missing,
    goal 1.2 m ahead. Trench: width U(4, 12) cm, 25 cm deep, starting U(0.5, 0.7) m ahead,
    goal 1.4 m ahead. Detour: a 50 cm trench, 25 cm deep, 0.6 m ahead across the straight
    way, solid beyond ``|y|`` = U(0.1, 0.3) m on a random side; goal 1.6 m ahead.

    Raises:
        ConfigError: unknown family.

    """
    rng = np.random.default_rng([seed, 10])
    if family == "stones":
        size = float(rng.uniform(0.09, 0.10))
        pitch = float(rng.uniform(0.12, 0.13))
        depth = float(rng.uniform(0.15, 0.20))
        missing = float(rng.uniform(0.20, 0.25))
        truth = family_crossing(
            "stones", seed, stone_size=size, gap=pitch - size, depth=depth, missing=missing
        )
        return Crossing(truth.heightmap, truth_cost(truth), Goal(1.2, 0.0, 0.1), truth.params)
    if family == "trench":
        width, start = float(rng.uniform(0.04, 0.12)), float(rng.uniform(0.5, 0.7))
        truth = family_crossing("trench", seed, gap_width=width, depth=0.25, start_x=start)
        return Crossing(truth.heightmap, truth_cost(truth), Goal(1.4, 0.0, 0.1), truth.params)
    if family == "detour":
        params = {"bridge_y": float(rng.uniform(0.1, 0.3)), "side": float(rng.choice([-1, 1]))}
        hm, cost = bridged_trench(bridge_y=params["bridge_y"], side=int(params["side"]))
        return Crossing(hm, cost, Goal(1.6, 0.0, 0.1), params)
    raise ConfigError("family", family, f"must be one of {', '.join(FAMILIES)}")
