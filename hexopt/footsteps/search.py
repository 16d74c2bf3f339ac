r"""The footstep search: beam search over a body-pose lattice × foothold choices.

**Why beam search, not A\*.** A state is the body pose plus all six footholds; from each state
the lattice offers ~10–20 body poses and, per pose, every combination of the swing legs'
candidate footholds (hundreds of children). An admissible A\* heuristic can only count the
phases still needed (foothold costs are unknown ahead), so on real cost maps A\* expands a
near-exhaustive front of states that differ by a few centimetres before it commits, and its
time grows exponentially with plan length. Beam search keeps the ``beam_width`` best states
per phase (ranked by cost so far + that same phase-count estimate), so its work is linear in
the plan length and bounded per phase (predictable, which the ≤ 125 ms target for 30 steps
needs), and it is complete enough in practice at widths 4–8. It is not optimal and not
complete, so it backtracks: when every child of a layer is rejected, or the layer makes no
progress for ``stall_phases`` phases, it resumes from the best children cut from the deepest
earlier layer (``reserve`` × ``beam_width`` are kept per layer), jumping back 1, 2, 4, …
layers after repeated dead ends without progress, and never revisiting a state. It
stops — never loops — after ``max_backtracks`` backtracks, ``max_expansions`` expansions or
when no layer has children left, and then reports how far it got and why.

The expansion of one phase (lattice, candidates, constraints, costs) is in
:mod:`hexopt.footsteps.expansion`; states and failure reports in :mod:`hexopt.footsteps.state`.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import PlanningError
from hexopt.footsteps.expansion import Expansion
from hexopt.footsteps.frames import planar_rotations
from hexopt.footsteps.state import (
    REASONS,
    Goal,
    SearchFailure,
    SearchNode,
    SearchResult,
    SearchStats,
    failure_hint,
    failure_message,
)
from hexopt.footsteps.support import stability_margins

#: Least distance [m] a child must get closer to the goal than the beam's best to count as
#: progress (below it the next stride level is tried).
PROGRESS = 0.005

__all__ = [
    "REASONS",
    "FootstepSearch",
    "Goal",
    "SearchFailure",
    "SearchNode",
    "SearchResult",
    "SearchStats",
]


class FootstepSearch(Expansion):
    """Beam search with backtracking for one robot, gait and cost map (see the module doc).

    Args: as :class:`~hexopt.footsteps.expansion.Expansion`.
    """

    # --- start state ---------------------------------------------------------------------------

    def start_node(self, x: float, y: float, yaw: float, goal: Goal) -> SearchNode:
        """Build the standing state at ``(x, y, yaw)``: nominal feet projected on the terrain.

        Raises:
            PlanningError: feet off the map, unreachable, or not statically stable.

        """
        geom = self.geom
        xy = np.array([x, y]) + geom.nominal_feet[:, :2] @ planar_rotations(np.array(yaw)).T
        inside = self.terrain.contains(xy[:, 0], xy[:, 1])
        if not inside.all():
            leg = geom.leg_names[int(np.flatnonzero(~inside)[0])]
            raise PlanningError(
                f"start pose ({x:.3f}, {y:.3f}) m puts the {leg} foot at "
                f"({xy[~inside][0, 0]:.3f}, {xy[~inside][0, 1]:.3f}) m, off the height map "
                f"{tuple(round(v, 3) for v in self.terrain.extent)}",
                furthest=SearchFailure("start off the map", None, SearchStats(), np.nan),
                hint="move [start] onto the map, at least one leg span from its edge",
            )
        z = self.terrain.height(xy[:, 0], xy[:, 1])
        feet = np.column_stack([xy, z])
        body = np.array([x, y, 0.0, yaw, 0.0, 0.0])
        self._attitude(body[None], feet)
        dist = float(np.hypot(goal.x - x, goal.y - y))
        node = SearchNode(0, feet, self._foot_costs(feet), body, 0.0, 0.0, np.inf, dist)
        local = self._local(feet[None], body[None])[0]
        reach_ok = geom.reach.contains(self.legs, local)
        if not reach_ok.all():
            leg = geom.leg_names[int(np.flatnonzero(~reach_ok)[0])]
            raise PlanningError(
                f"the robot cannot stand at the start pose: the {leg} foot cannot reach the "
                "terrain below its nominal foothold",
                furthest=SearchFailure("start not standable", node, SearchStats(), dist),
                hint="move [start] to more level ground",
            )
        com = self._com(body[None], feet[None])[0]
        margin = float(stability_margins(feet, ~self.gait.swing_mask(0), com))
        if margin < self.opt.stability_margin:
            raise PlanningError(
                f"the start stance is not statically stable for the first phase "
                f"(margin {margin:.3f} m < {self.opt.stability_margin} m)",
                furthest=SearchFailure("start not stable", node, SearchStats(), dist),
                hint="lower planner.stability_margin or start on more level ground",
            )
        node.margin = margin
        node.f = self._heuristic(dist, goal)
        return node

    def _foot_costs(self, feet: NDArray[np.float64]) -> NDArray[np.float64]:
        iy, ix = self.terrain.cell_of(feet[:, 0], feet[:, 1])
        return np.where(self.valid[iy, ix], self.cost[iy, ix], 1.0)

    def run(
        self, start: tuple[float, float, float], goal: Goal, progress: Any = None
    ) -> SearchResult:
        """Search from ``start = (x, y, yaw)`` to ``goal``.

        Args:
            start: Start pose ``(x [m], y [m], yaw [rad])``.
            goal: Goal region.
            progress: Optional tqdm-like bar (``update(n)``, ``set_postfix_str``).

        Raises:
            PlanningError: the goal is off the map, the start is not standable, or every branch
                died out / stalled / hit ``max_phases`` or ``max_expansions``
                (``error.furthest`` is the :class:`SearchFailure`).

        """
        t0 = time.perf_counter()
        if not self.terrain.contains(goal.x, goal.y):
            raise PlanningError(
                f"goal ({goal.x:.3f}, {goal.y:.3f}) m is off the height map "
                f"{tuple(round(v, 3) for v in self.terrain.extent)}",
                furthest=SearchFailure("goal off the map", None, SearchStats(), np.nan),
                hint="move [goal] onto the map (the feet need a leg span of map around it)",
            )
        node = self.start_node(*start, goal)
        stats = SearchStats()
        if self._at_goal(np.array(node.dist), np.array(node.body[3]), goal):
            return SearchResult((node,), stats, self.stride, time.perf_counter() - t0)
        opt = self.opt
        beam, furthest, start_dist = [node], node, node.dist
        reserves: list[list[SearchNode]] = []  # per layer: children cut from the beam
        best_dist, stalled = node.dist, 0
        seen: set[tuple[Any, ...]] = set()
        reason, streak = "", 0
        while True:
            if stats.nodes_expanded >= opt.max_expansions:
                reason = f"gave up after max_expansions={opt.max_expansions} expansions"
                break
            children = self._layer(beam, goal, stats, seen)
            if progress is not None:
                progress.update(1)
            dead = ""
            if not children:
                worst = max(stats.last_layer, key=lambda r: stats.last_layer[r])
                dead = f"every next step was rejected (mostly: {worst})"
            elif children[0].phase >= opt.max_phases:
                dead = f"no plan within max_phases={opt.max_phases} phases"
            else:
                beam = children[: opt.beam_width]
                reserves.append(children[opt.beam_width : opt.beam_width * (1 + opt.reserve)])
                reached = [
                    c for c in beam if self._at_goal(np.array(c.dist), np.array(c.body[3]), goal)
                ]
                if reached:
                    best = min(reached, key=lambda c: c.g)
                    return SearchResult(
                        tuple(best.path()), stats, self.stride, time.perf_counter() - t0
                    )
                lead = min(beam, key=lambda c: c.dist)
                if lead.dist < furthest.dist - 0.01:
                    streak = 0
                furthest = lead if lead.dist < furthest.dist else furthest
                if progress is not None:
                    progress.set_postfix_str(f"{furthest.dist:.2f} m to go")
                if lead.dist < best_dist - 0.01:
                    best_dist, stalled = lead.dist, 0
                else:
                    stalled += 1
                    if stalled >= opt.stall_phases:
                        dead = f"no progress for {stalled} phases"
            if not dead:
                continue
            # Dead end: back up to the deepest layer that still has unexplored children,
            # further back (1, 2, 4, ... layers) after each dead end without new progress.
            reason = dead
            for key, count in stats.last_layer.items():
                stats.dead_ends[key] += count
            streak += 1
            drop = min(len(reserves) - 1, 2 ** (streak - 1) - 1)
            if drop > 0:
                del reserves[len(reserves) - drop :]
            while reserves and not reserves[-1]:
                reserves.pop()
            if not reserves or stats.backtracks >= opt.max_backtracks:
                if reserves:
                    reason += f" (and {stats.backtracks} backtracks did not help)"
                break
            stats.backtracks += 1
            beam = reserves[-1][: opt.beam_width]
            reserves[-1] = reserves[-1][opt.beam_width :]
            best_dist, stalled = min(c.dist for c in beam), 0
        failure = SearchFailure(reason, furthest, stats, start_dist)
        raise PlanningError(
            failure_message(failure, goal), furthest=failure, hint=failure_hint(stats)
        )

    def _layer(
        self, beam: list[SearchNode], goal: Goal, stats: SearchStats, seen: set[tuple[Any, ...]]
    ) -> list[SearchNode]:
        """Expand every node of the beam; return the new distinct children, best first.

        The beam is expanded at the nominal stride, then at each longer stride level (with the
        lattice's detour turns) until some child gets closer to the goal than the beam's
        best; after such a stretch, children that get closer come first and the rest (kept
        for backtracking) after.
        Children equal (to 5 mm, 0.01 rad) to a state generated before are dropped, so
        backtracking never explores a state twice.
        """
        stats.last_layer = dict.fromkeys(REASONS, 0)
        wanted = self.opt.beam_width * (1 + self.opt.reserve)
        children: dict[tuple[Any, ...], SearchNode] = {}
        closest = min(n.dist for n in beam) - PROGRESS
        stretched = False
        for level, stride in enumerate(self.steps.levels):
            stretched = level > 0
            found = 0
            for child in self.expand(beam, goal, stats, 4 * wanted, stride, level > 0):
                key = (
                    *np.round(child.body[[0, 1]] / 0.005).astype(int),
                    int(np.round(child.body[3] / 0.01)),
                    *np.round(child.feet[:, :2].ravel() / 0.005).astype(int),
                )
                if key in seen or key in children:
                    continue
                children[key] = child
                found += 1
                if found >= wanted:
                    break
            if any(c.dist < closest for c in children.values()):
                break
        for reason, count in stats.last_layer.items():
            stats.rejections[reason] += count
        stats.layers += 1
        first = (lambda c: c.dist >= closest) if stretched else (lambda c: False)
        kept = sorted(children.items(), key=lambda kc: (first(kc[1]), kc[1].f))[:wanted]
        seen.update(k for k, _ in kept)
        return [c for _, c in kept]
