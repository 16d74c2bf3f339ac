"""States, counters and results of the footstep search, and how a failure is explained."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

REASONS = (
    "stance foot out of reach",
    "no reachable foothold for a swing leg",
    "feet too close or legs crossing",
    "centre of mass outside the support polygon",
)


@dataclass(eq=False)
class SearchNode:
    """A state of the search: the situation at the end of ``phase`` phases.

    Attributes:
        phase: Number of phases done.
        feet: ``[n_legs, 3]`` world footholds [m].
        feet_cost: ``[n_legs]`` cost-map value of each foothold.
        body: ``[6]`` body pose ``(x, y, z, yaw, roll, pitch)`` [m, rad].
        g: Cost so far.
        f: Ranking value (cost so far + estimate of the rest).
        margin: Stability margin of the step that led here [m].
        dist: Distance of the body from the goal centre [m].
        parent: The state before.

    """

    phase: int
    feet: NDArray[np.float64]
    feet_cost: NDArray[np.float64]
    body: NDArray[np.float64]
    g: float
    f: float
    margin: float
    dist: float
    parent: SearchNode | None = None

    def path(self) -> list[SearchNode]:
        """States from the start to this one."""
        nodes: list[SearchNode] = []
        node: SearchNode | None = self
        while node is not None:
            nodes.append(node)
            node = node.parent
        return nodes[::-1]


@dataclass
class SearchStats:
    """Counters of a search: work done and why body poses were rejected (first failing test)."""

    nodes_expanded: int = 0
    children_generated: int = 0
    layers: int = 0
    backtracks: int = 0
    rejections: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))
    last_layer: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))
    dead_ends: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))


@dataclass(frozen=True)
class SearchResult:
    """A successful search: the states from start to goal and the search's counters."""

    path: tuple[SearchNode, ...]
    stats: SearchStats
    stride: float
    time: float


@dataclass(frozen=True)
class SearchFailure:
    """Why and where a search stopped; carried by the :class:`PlanningError` it raises."""

    reason: str
    furthest: SearchNode | None
    stats: SearchStats
    start_distance: float


@dataclass(frozen=True)
class Goal:
    """Goal region: centre ``(x, y)`` [m], radius ``tolerance`` [m], optional ``yaw`` [rad]."""

    x: float
    y: float
    tolerance: float = 0.1
    yaw: float | None = None


def failure_message(failure: SearchFailure, goal: Goal) -> str:
    """Say how far a failed search got and why, in one paragraph."""
    node = failure.furthest
    assert node is not None
    done = 100.0 * (1.0 - node.dist / failure.start_distance) if failure.start_distance else 0.0
    counts = ", ".join(f"{k}: {v}" for k, v in failure.stats.dead_ends.items() if v)
    return (
        f"footstep search found no path to the goal ({goal.x:.2f}, {goal.y:.2f}) m: "
        f"{failure.reason}; furthest state after {node.phase} phases has the body at "
        f"({node.body[0]:.3f}, {node.body[1]:.3f}) m, {node.dist:.3f} m from the goal "
        f"({done:.0f} % of the way); {failure.stats.nodes_expanded} nodes expanded, "
        f"{failure.stats.backtracks} backtracks"
        + (f"; body poses rejected at the dead ends: {counts}" if counts else "")
    )


def failure_hint(stats: SearchStats) -> str:
    """Suggest a fix for the most common reason body poses were rejected at the dead ends."""
    worst = max(stats.dead_ends, key=lambda r: stats.dead_ends[r])
    if stats.dead_ends[worst] == 0:
        return "the goal may be too far or the beam too narrow: raise planner.beam_width"
    return {
        REASONS[0]: "a foot was left behind: no safe foothold within its longest step ahead "
        "(a gap or unsafe patch wider than the leg reaches, or planner.max_stride too short?), "
        "or the body cannot follow the terrain height",
        REASONS[1]: "no safe cell within reach: the gap or rough patch is wider than a leg's "
        "longest step",
        REASONS[2]: "lower planner.min_foot_distance or raise candidates_per_leg",
        REASONS[3]: "lower planner.stability_margin or use a gait with more feet down",
    }[worst]
