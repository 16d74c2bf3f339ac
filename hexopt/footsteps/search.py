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

**Per phase** ``k`` (gait swing group ``G_k``): the body moves to a lattice pose (advances
toward the goal, sideways offsets, a yaw step toward the goal heading; parallel to the plane
of the feet, at the nominal height above it, lowered for a foot below it); the stance feet
must stay reachable from the new pose; each swing leg takes its ``candidates_per_leg`` best
reachable candidates (cost-map value + distance from its nominal foothold; within a stride of
its old foothold; step height ≤ ``max_step_height``; the swing arc clears the terrain; the
foot stays on its own side); every combination is checked for foot spacing ≥
``min_foot_distance``, no crossing of neighbouring legs, and static stability: the centre of
mass at the new pose is inside the support polygon of phase ``k``'s stance feet *and* of
phase ``k+1``'s (with the new footholds) by ``stability_margin`` — the body moves in a
straight line inside phase ``k+1``'s polygon, which is convex, so the robot may freeze at any
instant without tipping.

**Cost** of a phase: ``w_phase`` (effort/time) + ``w_foothold`` · Σ new foothold costs +
``w_nominal`` · Σ squared distance from the nominal footholds / (stride/2)² + ``w_stability``
· max(0, 2m − margin)/m + ``w_turn`` · |Δyaw| + ``w_lateral`` · |sideways offset| / largest
advance; the ranking adds ``w_phase`` × the phases still needed at full stride.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from itertools import product
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.errors import PlanningError
from hexopt.footsteps.candidates import FootholdCandidates
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.support import stability_margins
from hexopt.footsteps.walker import REACH_HALF_EXTENT, LegGeometry
from hexopt.gait.schedule import Gait
from hexopt.terrain.heightmap import HeightMap

#: Largest body roll and pitch the search tries [rad] (the body is parallel to the footholds).
MAX_TILT = 0.35

#: Foothold combinations per body pose checked for spacing and stability (the cheapest ones).
COMBOS_PER_POSE = 16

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


def _wrap(angle: NDArray[np.float64] | float) -> Any:
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _rotations(body: NDArray[np.float64]) -> NDArray[np.float64]:
    """``[B, 3, 3]`` base-to-world rotations ``Rz(yaw) Ry(pitch) Rx(roll)`` of poses ``[B, 6]``."""
    cy, sy = np.cos(body[:, 3]), np.sin(body[:, 3])
    cr, sr = np.cos(body[:, 4]), np.sin(body[:, 4])
    cp, sp = np.cos(body[:, 5]), np.sin(body[:, 5])
    return np.stack(
        [
            np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], -1),
            np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], -1),
            np.stack([-sp, cp * sr, cp * cr], -1),
        ],
        -2,
    )


def _rot(yaw: NDArray[np.float64]) -> NDArray[np.float64]:
    """``[..., 2, 2]`` planar rotations."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


class FootstepSearch:
    """Beam search for one robot, gait and cost map (see the module doc).

    Args:
        terrain: Height map.
        cost: ``[ny, nx]`` foothold cost in [0, 1].
        valid: ``[ny, nx]`` where the cost is known.
        candidates: Foothold candidates (:func:`hexopt.footsteps.candidates.foothold_candidates`).
        geom: The robot's search geometry.
        gait: The contact schedule.
        options: Planner options.

    """

    def __init__(
        self,
        terrain: HeightMap,
        cost: NDArray[np.float64],
        valid: NDArray[np.bool_],
        candidates: FootholdCandidates,
        geom: LegGeometry,
        gait: Gait,
        options: PlannerOptions,
    ) -> None:
        if tuple(gait.leg_names) != tuple(geom.leg_names):
            raise PlanningError(
                f"gait legs {gait.leg_names} differ from the robot's {geom.leg_names}",
                hint="build the gait from the robot's leg names",
            )
        self.terrain, self.cost, self.valid = terrain, cost, valid
        self.cands, self.geom, self.gait, self.opt = candidates, geom, gait, options
        self.stride = options.stride if options.stride is not None else geom.default_stride()
        self.dmax = self.stride / gait.n_phases
        n = geom.n_legs
        self.legs = np.arange(n)
        self.front = np.array([a for a, _ in geom.neighbours], dtype=np.int64)
        self.back = np.array([b for _, b in geom.neighbours], dtype=np.int64)
        self.iu = np.triu_indices(n, 1)
        self.window = max(REACH_HALF_EXTENT[0], REACH_HALF_EXTENT[1]) + 0.01
        self.tall = ndimage.maximum_filter(terrain.heights, size=3, mode="nearest")
        n = max(5, int(np.ceil(self.stride / terrain.resolution)))
        self.swing_samples = np.linspace(0.0, 1.0, n + 2)[1:-1]

    # --- start state ---------------------------------------------------------------------------

    def start_node(self, x: float, y: float, yaw: float, goal: Goal) -> SearchNode:
        """Build the standing state at ``(x, y, yaw)``: nominal feet projected on the terrain.

        Raises:
            PlanningError: feet off the map, unreachable, or not statically stable.

        """
        geom = self.geom
        xy = np.array([x, y]) + geom.nominal_feet[:, :2] @ _rot(np.array(yaw)).T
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

    # --- geometry helpers ----------------------------------------------------------------------

    def _local(self, feet: NDArray[np.float64], body: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points ``[B, ..., 3]`` [m] in the base frames of body poses ``[B, 6]``."""
        d = feet - body.reshape(len(body), *([1] * (feet.ndim - 2)), 6)[..., :3]
        flat = d.reshape(len(body), -1, 3) @ _rotations(body)  # row vectors: (Rᵀ d)ᵀ = dᵀ R
        return flat.reshape(d.shape)

    def _com(self, body: NDArray[np.float64], feet: NDArray[np.float64]) -> NDArray[np.float64]:
        """Ground projection ``[B, 2]`` [m] of the CoM: poses ``[B, 6]``, feet ``[B, n, 3]``."""
        local = self.geom.com_in_base(self._local(feet, body))
        return body[:, :2] + (_rotations(body) @ local[..., None])[:, :2, 0]

    def _windows(
        self, old_xy: NDArray[np.float64], nominal_xy: NDArray[np.float64]
    ) -> NDArray[np.int64]:
        """Per swing leg, candidates within a stride of its foot and near its nominal foothold.

        Args:
            old_xy: ``[B, L, 2]`` the swing feet before the step, per pose.
            nominal_xy: ``[B, L, 2]`` their nominal footholds at each pose.

        Returns:
            ``[L, C]`` candidate indices, padded with -1.
        """
        r = self.stride
        lo = np.maximum(old_xy.min(axis=0) - r, nominal_xy.min(axis=0) - self.window)
        hi = np.minimum(old_xy.max(axis=0) + r, nominal_xy.max(axis=0) + self.window)
        found = [self.cands.window(a[0], b[0], a[1], b[1]) for a, b in zip(lo, hi)]
        width = max((len(f) for f in found), default=0)
        out = np.full((len(found), width), -1, dtype=np.int64)
        for k, f in enumerate(found):
            out[k, : len(f)] = f
        return out

    def _attitude(self, body: NDArray[np.float64], feet: NDArray[np.float64]) -> None:
        """Fill height, roll and pitch of poses ``body [B, 6]`` (in place) from the feet.

        The body is parallel to the plane fitted through ``feet`` (tilt clipped to
        ``MAX_TILT``), its height ``body_height`` above that plane, lowered by half the depth
        of the lowest foot below the plane (a leg reaches further up than down).
        """
        design = np.column_stack([feet[:, 0], feet[:, 1], np.ones(len(feet))])
        normal = design.T @ design
        if abs(np.linalg.det(normal)) < 1e-12:
            a, b, c = 0.0, 0.0, float(feet[:, 2].mean())
        else:
            a, b, c = np.linalg.solve(normal, design.T @ feet[:, 2])
        low = min(0.0, float((feet[:, 2] - design @ np.array([a, b, c])).min()))
        yaw = body[:, 3]
        slope_x = a * np.cos(yaw) + b * np.sin(yaw)
        slope_y = -a * np.sin(yaw) + b * np.cos(yaw)
        body[:, 2] = a * body[:, 0] + b * body[:, 1] + c + self.geom.body_height + 0.5 * low
        body[:, 4] = np.clip(np.arctan(slope_y), -MAX_TILT, MAX_TILT)
        body[:, 5] = np.clip(-np.arctan(slope_x), -MAX_TILT, MAX_TILT)

    def _heuristic(self, dist: float | NDArray[np.float64], goal: Goal) -> Any:
        return self.opt.w_phase * np.maximum(0.0, dist - goal.tolerance) / self.dmax

    def _at_goal(self, dist: NDArray[np.float64], yaw: NDArray[np.float64], goal: Goal) -> Any:
        ok = dist <= goal.tolerance
        if goal.yaw is not None:
            ok &= np.abs(_wrap(yaw - goal.yaw)) <= max(self.opt.max_turn, 0.05)
        return ok

    # --- expansion -----------------------------------------------------------------------------

    def _body_lattice(
        self, node: SearchNode, goal: Goal
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return candidate body poses ``[B, 6]`` after the next phase, and sideways offsets.

        Poses are ``(x, y, z, yaw, roll, pitch)``; height and tilt are filled in later
        (:meth:`_attitude`); the offsets ``[B]`` are in units of the largest advance.
        """
        pos, yaw = node.body[:2], float(node.body[3])
        to_goal = np.array([goal.x, goal.y]) - pos
        dist = float(np.linalg.norm(to_goal))
        u = to_goal / dist if dist > 1e-9 else np.array([np.cos(yaw), np.sin(yaw)])
        v = np.array([-u[1], u[0]])
        reach = min(self.dmax, dist)
        advances = sorted({round(a * reach, 6) for a in self.opt.advance_fractions})
        laterals = sorted({round(o * self.dmax, 6) for o in self.opt.lateral_offsets})
        heading = float(np.arctan2(u[1], u[0]))
        if goal.yaw is not None and dist < self.stride:
            heading = goal.yaw
        dyaw = float(np.clip(_wrap(heading - yaw), -self.opt.max_turn, self.opt.max_turn))
        yaws = [yaw] if abs(dyaw) < 1e-3 else [yaw, yaw + dyaw]
        A, Lt, Y = np.meshgrid(advances, laterals, yaws, indexing="ij")
        A, Lt, Y = A.ravel(), Lt.ravel(), Y.ravel()
        moves = (A > 0) | (Lt != 0) | (Y != yaw)
        A, Lt, Y = A[moves], Lt[moves], Y[moves]
        zero = np.zeros(len(A))
        body = np.column_stack(
            [pos[0] + A * u[0] + Lt * v[0], pos[1] + A * u[1] + Lt * v[1], zero, Y, zero, zero]
        )
        return body, np.abs(Lt) / self.dmax

    def expand(
        self, beam: list[SearchNode], goal: Goal, stats: SearchStats, limit: int
    ) -> list[SearchNode]:
        """Children of the nodes of ``beam`` (all at the same phase), best first.

        All poses of all nodes are evaluated in one vectorised pass; at most ``limit`` children
        (the lowest ranking values) are returned, duplicates included (see :meth:`_layer`).
        """
        opt, geom, gait = self.opt, self.geom, self.gait
        stats.nodes_expanded += len(beam)
        phase = beam[0].phase
        swing = gait.swing_mask(phase)
        stance_next = ~gait.swing_mask(phase + 1)
        S = np.flatnonzero(swing)
        T = np.flatnonzero(~swing)
        if len(S) == 0:
            children = [c for n in beam for c in self._all_stance_children(n, goal, stats)]
            return sorted(children, key=lambda c: c.f)[:limit]
        lattices = [self._body_lattice(node, goal) for node in beam]
        parent = np.concatenate([np.full(len(b), k) for k, (b, _) in enumerate(lattices)])
        if len(parent) == 0:
            return []
        body = np.concatenate([b for b, _ in lattices])
        lateral = np.concatenate([lat for _, lat in lattices])
        for k, node in enumerate(beam):
            rows = parent == k
            sub = body[rows]
            self._attitude(sub, node.feet)
            body[rows] = sub
        feet0 = np.stack([n.feet for n in beam])[parent]  # [B, n, 3]
        cost0 = np.stack([n.feet_cost for n in beam])[parent]
        B, L = len(body), len(S)
        nominal_xy = body[:, None, :2] + np.einsum(
            "bij,lj->bli", _rot(body[:, 3]), geom.nominal_feet[S, :2]
        )
        # Stance feet must stay reachable.
        stance_ok = geom.reach.contains(T[None, :], self._local(feet0[:, T], body)).all(axis=1)
        stats.last_layer[REASONS[0]] += int((~stance_ok).sum())
        # Candidate footholds of each swing leg at each pose.
        old = feet0[:, S]  # [B, L, 3]
        idx = self._windows(old[..., :2], nominal_xy)  # [L, C]
        if idx.shape[1] == 0 or not stance_ok.any():
            stats.last_layer[REASONS[1]] += int(stance_ok.sum())
            return []
        pts = self.cands.points[idx]  # [L, C, 3]
        pcost = np.where(idx >= 0, self.cands.cost[idx], np.inf)  # [L, C]
        local = self._local(np.broadcast_to(pts, (B, *pts.shape)), body)  # [B, L, C, 3]
        ok = geom.reach.contains(S[None, :, None], local) & (idx >= 0)[None]
        ok &= np.abs(pts[None, ..., 2] - old[:, :, None, 2]) <= opt.max_step_height
        step = (pts[None, ..., 0] - old[:, :, None, 0]) ** 2
        step += (pts[None, ..., 1] - old[:, :, None, 1]) ** 2
        ok &= step <= self.stride**2
        # The swing arc depends on the old and new footholds only: once per beam node.
        lifts = np.stack([n.feet[S] for n in beam])  # [nodes, L, 3]
        clear = self._swing_clears(lifts, np.broadcast_to(pts, (len(beam), *pts.shape)))
        ok &= clear[parent]
        ok &= local[..., 1] * geom.side[S][None, :, None] >= 0.5 * opt.min_foot_distance
        nom = geom.nominal_feet[S]
        dev = (local[..., 0] - nom[None, :, None, 0]) ** 2
        dev += (local[..., 1] - nom[None, :, None, 1]) ** 2
        score = opt.w_foothold * pcost[None] + opt.w_nominal * dev / (self.stride / 2) ** 2
        score = np.where(ok, score, np.inf)
        top, top_score = self._choices(score, local[..., 0], opt.candidates_per_leg)
        K = top.shape[2]
        no_foot = ~np.isfinite(top_score.min(axis=2)).all(axis=1) & stance_ok
        stats.last_layer[REASONS[1]] += int(no_foot.sum())
        combos = np.array(list(product(range(K), repeat=L)), dtype=np.int64)  # [M, L]
        chosen = top[:, np.arange(L)[None, :], combos]  # [B, M, L]
        csum = top_score[:, np.arange(L)[None, :], combos].sum(-1)  # [B, M]
        if csum.shape[1] > COMBOS_PER_POSE:  # check only the cheapest combinations per pose
            part = np.argpartition(csum, COMBOS_PER_POSE - 1, axis=1)[:, :COMBOS_PER_POSE]
            chosen = np.take_along_axis(chosen, part[..., None], axis=1)
            csum = np.take_along_axis(csum, part, axis=1)
        bi, mi = np.nonzero(np.isfinite(csum) & stance_ok[:, None])
        if len(bi) == 0:
            return []
        feet = feet0[bi].copy()
        picked = chosen[bi, mi]  # [N, L] column indices into each leg's window
        legs = np.arange(L)[None, :]
        feet[:, S] = pts[legs, picked]
        costs = cost0[bi].copy()
        costs[:, S] = pcost[legs, picked]
        # Spacing and crossing.
        i, j = self.iu
        spacing = np.sqrt(
            (feet[:, i, 0] - feet[:, j, 0]) ** 2 + (feet[:, i, 1] - feet[:, j, 1]) ** 2
        ).min(axis=1)
        geo_ok = spacing >= opt.min_foot_distance
        if len(self.front):
            flocal = self._local(feet, body[bi])
            gap = flocal[:, self.front, 0] - flocal[:, self.back, 0]
            geo_ok &= (gap >= 0.5 * opt.min_foot_distance).all(axis=1)
        geo_any = np.bincount(bi, weights=geo_ok, minlength=B) > 0
        stats.last_layer[REASONS[2]] += int((stance_ok & ~no_foot & ~geo_any).sum())
        # Static stability now (stance feet of this phase) and next (with the new footholds).
        com = self._com(body[bi], feet)  # the CoM moves with the legs
        m_now = stability_margins(feet0[bi][:, T], True, com)
        m_next = stability_margins(feet[:, stance_next], True, com)
        margin = np.minimum(m_now, m_next)
        stable = margin >= opt.stability_margin
        both_any = np.bincount(bi, weights=geo_ok & stable, minlength=B) > 0
        stats.last_layer[REASONS[3]] += int((geo_any & ~both_any).sum())
        keep = np.flatnonzero(geo_ok & stable)
        if len(keep) == 0:
            return []
        sm = opt.stability_margin
        kb = bi[keep]
        dist = np.hypot(goal.x - body[kb, 0], goal.y - body[kb, 1])
        parents = [beam[k] for k in parent[kb]]
        g = (
            np.array([n.g for n in beam])[parent[kb]]
            + opt.w_phase
            + csum[kb, mi[keep]]
            + opt.w_stability * np.maximum(0.0, 2 * sm - margin[keep]) / sm
            + opt.w_turn
            * np.abs(_wrap(body[kb, 3] - np.array([n.body[3] for n in beam])[parent[kb]]))
            + opt.w_lateral * lateral[kb]
        )
        f = g + self._heuristic(dist, goal)
        stats.children_generated += len(keep)
        order = np.argsort(f, kind="stable")[:limit]
        return [
            SearchNode(
                phase + 1,
                feet[keep[o]],
                costs[keep[o]],
                body[kb[o]].copy(),
                float(g[o]),
                float(f[o]),
                float(margin[keep[o]]),
                float(dist[o]),
                parents[o],
            )  # fmt: skip
            for o in order
        ]

    def _swing_clears(
        self, lift: NDArray[np.float64], land: NDArray[np.float64]
    ) -> NDArray[np.bool_]:
        """Whether a swing from ``lift [B, L, 3]`` to each ``land [B, L, K, 3]`` clears the terrain.

        The foot is taken along the arc the plan promises: the straight line between the two
        footholds raised by a parabola whose apex is ``step_height`` above the higher one.
        The terrain, max-filtered over 3 × 3 cells, is sampled (nearest grid point) under the
        arc at most one cell apart, which bounds the bilinear surface everywhere between the
        samples; it must stay below the arc by ``swing_clearance`` at mid-swing (scaled by the
        same parabola towards the ends).
        """
        s = self.swing_samples
        p0 = lift[:, :, None, None, :]
        p1 = land[..., None, :]
        line = p0 + s[:, None] * (p1 - p0)  # [B, L, K, S, 3]
        apex = np.maximum(p0[..., 2], p1[..., 2]) + self.gait.step_height
        bump = 4.0 * s * (1.0 - s)
        z = line[..., 2] + (apex - 0.5 * (p0[..., 2] + p1[..., 2])) * bump
        t = self.terrain
        ix = np.clip(np.rint((line[..., 0] - t.origin[0]) / t.resolution), 0, t.nx - 1)
        iy = np.clip(np.rint((line[..., 1] - t.origin[1]) / t.resolution), 0, t.ny - 1)
        ground = self.tall[iy.astype(np.int64), ix.astype(np.int64)]
        return (ground <= z - self.opt.swing_clearance * bump).all(axis=-1)

    @staticmethod
    def _choices(
        score: NDArray[np.float64], ahead: NDArray[np.float64], k: int
    ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Per pose and leg, the ``k - 1`` best-scoring candidates and the one furthest ahead.

        The furthest-ahead choice keeps long steps (over a gap) in play when nearer cheap
        footholds would fill every slot. Returns ``[B, L, K]`` indices and their scores.
        """
        n = score.shape[2]
        best = min(max(k - 1, 1), n)
        top = np.argpartition(score, best - 1, axis=2)[..., :best]
        if k >= 2 and n > best:
            far = np.argmax(np.where(np.isfinite(score), ahead, -np.inf), axis=2)[..., None]
            top = np.concatenate([top, far], axis=2)
        return top, np.take_along_axis(score, top, axis=2)

    def _all_stance_children(
        self, node: SearchNode, goal: Goal, stats: SearchStats
    ) -> list[SearchNode]:
        """Children of a phase with every foot down: only the body moves."""
        body, lateral = self._body_lattice(node, goal)
        if len(body) == 0:
            return []
        self._attitude(body, node.feet)
        local = self._local(np.broadcast_to(node.feet, (len(body), *node.feet.shape)), body)
        ok = self.geom.reach.contains(self.legs[None], local).all(axis=1)
        stats.last_layer[REASONS[0]] += int((~ok).sum())
        feet = np.broadcast_to(node.feet, (len(body), *node.feet.shape))
        com = self._com(body, feet)
        margin = np.minimum(
            stability_margins(feet, np.ones(self.geom.n_legs, bool), com),
            stability_margins(feet, ~self.gait.swing_mask(node.phase + 1), com),
        )
        stable = margin >= self.opt.stability_margin
        stats.last_layer[REASONS[3]] += int((ok & ~stable).sum())
        keep = np.flatnonzero(ok & stable)
        dist = np.hypot(goal.x - body[keep, 0], goal.y - body[keep, 1])
        g = node.g + self.opt.w_phase + self.opt.w_lateral * lateral[keep]
        g = g + self.opt.w_turn * np.abs(_wrap(body[keep, 3] - node.body[3]))
        f = g + self._heuristic(dist, goal)
        order = np.argsort(f, kind="stable")[: self.opt.beam_width]
        stats.children_generated += len(keep)
        return [
            SearchNode(
                node.phase + 1,
                node.feet.copy(),
                node.feet_cost.copy(),
                body[keep[o]].copy(),
                float(g[o]),
                float(f[o]),
                float(margin[keep[o]]),
                float(dist[o]),
                node,
            )  # fmt: skip
            for o in order
        ]

    # --- the beam ------------------------------------------------------------------------------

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
        raise PlanningError(_failure_message(failure, goal), furthest=failure, hint=_hint(stats))

    def _layer(
        self, beam: list[SearchNode], goal: Goal, stats: SearchStats, seen: set[tuple[Any, ...]]
    ) -> list[SearchNode]:
        """Expand every node of the beam; return the new distinct children, best first.

        Children equal (to 5 mm, 0.01 rad) to a state generated before are dropped, so
        backtracking never explores a state twice.
        """
        stats.last_layer = dict.fromkeys(REASONS, 0)
        wanted = self.opt.beam_width * (1 + self.opt.reserve)
        children: dict[tuple[Any, ...], SearchNode] = {}
        for child in self.expand(beam, goal, stats, limit=4 * wanted):  # best first
            key = (
                *np.round(child.body[[0, 1]] / 0.005).astype(int),
                int(np.round(child.body[3] / 0.01)),
                *np.round(child.feet[:, :2].ravel() / 0.005).astype(int),
            )
            if key in seen or key in children:
                continue
            children[key] = child
            if len(children) >= wanted:
                break
        seen.update(children)
        for key, count in stats.last_layer.items():
            stats.rejections[key] += count
        stats.layers += 1
        return sorted(children.values(), key=lambda c: c.f)


def _failure_message(failure: SearchFailure, goal: Goal) -> str:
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


def _hint(stats: SearchStats) -> str:
    worst = max(stats.dead_ends, key=lambda r: stats.dead_ends[r])
    if stats.dead_ends[worst] == 0:
        return "the goal may be too far or the beam too narrow: raise planner.beam_width"
    return {
        REASONS[0]: "a foot was left behind: no safe foothold within planner.stride ahead "
        "(a gap or unsafe patch too wide?), or the body cannot follow the terrain height",
        REASONS[1]: "no safe cell within reach: the gap or rough patch is wider than a stride",
        REASONS[2]: "lower planner.min_foot_distance or raise candidates_per_leg",
        REASONS[3]: "lower planner.stability_margin or use a gait with more feet down",
    }[worst]
