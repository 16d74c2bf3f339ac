"""One phase of the footstep search: from the states of a layer to their children.

**Per phase** ``k`` (gait swing group ``G_k``): the body moves to a lattice pose
(:mod:`hexopt.footsteps.lattice`: advances toward the goal up to the stride level's, sideways
offsets, a yaw step toward the goal heading; parallel to the plane of the feet, at the nominal
height above it, lowered for a foot below it); the stance feet must stay reachable from the new
pose; each swing leg takes its ``candidates_per_leg`` best reachable candidates (cost-map value +
distance from its nominal foothold + stretch cost; within the leg's longest step of its old
foothold, :mod:`hexopt.footsteps.step_length`; step height ≤ ``max_step_height``; the swing arc
clears the terrain; the foot stays on its own side); every combination is checked for foot spacing ≥
``min_foot_distance``, no crossing of neighbouring legs, and static stability: the centre of mass at
the new pose is inside the support polygon of phase ``k``'s stance feet *and* of phase ``k+1``'s
(with the new footholds) by ``stability_margin`` — the body moves in a straight line inside phase
``k+1``'s polygon, which is convex, so the robot may freeze at any instant without tipping.

**Cost** of a phase: ``w_phase`` (effort/time) + ``w_foothold`` · Σ new foothold costs +
``w_nominal`` · Σ squared distance from the nominal footholds / (stride/2)² + ``w_stability``
· max(0, 2m − margin)/m + ``w_turn`` · |Δyaw| + ``w_lateral`` · |sideways offset| / nominal
advance + ``w_heading`` · |yaw − heading to the goal| + ``w_stretch`` · (Σ step lengths
beyond the stride / stride + advance beyond nominal / nominal advance); the ranking adds
``w_phase`` × the phases still needed at the nominal stride.
"""

from __future__ import annotations

from itertools import product
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import PlanningError
from hexopt.footsteps.candidates import FootholdCandidates
from hexopt.footsteps.frames import planar_rotations, pose_rotations, wrap_angle
from hexopt.footsteps.lattice import Lattice, body_lattice
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.state import REASONS, Goal, SearchNode, SearchStats
from hexopt.footsteps.step_length import StepLengths
from hexopt.footsteps.support import stability_margins
from hexopt.footsteps.swing import SwingClearance
from hexopt.footsteps.walker import REACH_HALF_EXTENT, LegGeometry
from hexopt.gait.schedule import Gait
from hexopt.terrain.heightmap import HeightMap

#: Largest body roll and pitch the search tries [rad] (the body is parallel to the footholds).
MAX_TILT = 0.35

#: Foothold combinations per body pose checked for spacing and stability (the cheapest ones).
COMBOS_PER_POSE = 16


class Expansion:
    """The expansion step of the footstep search for one robot, gait and cost map.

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
        self.steps = StepLengths.build(
            self.stride, geom.reach_lengths(), gait.n_phases, options.max_stride,
            options.stretch_levels,
        )  # fmt: skip
        self.dmax = self.steps.advance
        n = geom.n_legs
        self.legs = np.arange(n)
        self.front = np.array([a for a, _ in geom.neighbours], dtype=np.int64)
        self.back = np.array([b for _, b in geom.neighbours], dtype=np.int64)
        self.iu = np.triu_indices(n, 1)
        self.window = max(REACH_HALF_EXTENT[0], REACH_HALF_EXTENT[1]) + 0.01
        longest = self.steps.longest_step
        self.swing = SwingClearance(terrain, longest, gait.step_height, options.swing_clearance)

    # --- geometry helpers ----------------------------------------------------------------------

    def _local(
        self,
        feet: NDArray[np.float64],
        body: NDArray[np.float64],
        rotations: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Points ``[B, ..., 3]`` [m] in the base frames of body poses ``[B, 6]``."""
        d = feet - body.reshape(len(body), *([1] * (feet.ndim - 2)), 6)[..., :3]
        R = pose_rotations(body) if rotations is None else rotations
        flat = d.reshape(len(body), -1, 3) @ R  # row vectors: (Rᵀ d)ᵀ = dᵀ R
        return flat.reshape(d.shape)

    def _com(
        self,
        body: NDArray[np.float64],
        feet: NDArray[np.float64],
        rotations: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Ground projection ``[B, 2]`` [m] of the CoM: poses ``[B, 6]``, feet ``[B, n, 3]``."""
        R = pose_rotations(body) if rotations is None else rotations
        local = self.geom.com_in_base(self._local(feet, body, R))
        return body[:, :2] + (R @ local[..., None])[:, :2, 0]

    def _windows(
        self, old_xy: NDArray[np.float64], nominal_xy: NDArray[np.float64], limits: NDArray
    ) -> NDArray[np.int64]:
        """Per swing leg, candidates within its step limit of its foot and near its nominal one.

        Args:
            old_xy: ``[B, L, 2]`` the swing feet before the step, per pose.
            nominal_xy: ``[B, L, 2]`` their nominal footholds at each pose.
            limits: ``[L]`` longest step of each swing leg [m].

        Returns:
            ``[L, C]`` candidate indices, padded with -1.
        """
        r = np.asarray(limits)[:, None]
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

    def _misalignment(
        self, body: NDArray[np.float64], dist: NDArray[np.float64], goal: Goal
    ) -> NDArray[np.float64]:
        """How far ``[B]`` [rad] the poses face away from the goal (or its yaw once close).

        Far from the goal the body should face the way it walks; the term fades out over the
        last stride, where the goal's own yaw (if any) takes over.
        """
        heading = np.arctan2(goal.y - body[:, 1], goal.x - body[:, 0])
        fade = np.clip(dist / self.stride, 0.0, 1.0)
        cost = np.abs(wrap_angle(body[:, 3] - heading)) * fade
        if goal.yaw is not None:
            cost = cost + np.abs(wrap_angle(body[:, 3] - goal.yaw)) * (1.0 - fade)
        return cost

    def _heuristic(self, dist: float | NDArray[np.float64], goal: Goal) -> Any:
        return self.opt.w_phase * np.maximum(0.0, dist - goal.tolerance) / self.dmax

    def _at_goal(self, dist: NDArray[np.float64], yaw: NDArray[np.float64], goal: Goal) -> Any:
        ok = dist <= goal.tolerance
        if goal.yaw is not None:
            ok &= np.abs(wrap_angle(yaw - goal.yaw)) <= max(self.opt.max_turn, 0.05)
        return ok

    # --- expansion -----------------------------------------------------------------------------

    def _lattice(self, node: SearchNode, goal: Goal, stride: float, detour: bool) -> Lattice:
        return body_lattice(node.body, goal, None, self.opt, self.steps, stride, detour)

    def expand(
        self,
        beam: list[SearchNode],
        goal: Goal,
        stats: SearchStats,
        limit: int,
        stride: float | None = None,
        detour: bool = False,
    ) -> list[SearchNode]:
        """Children of the nodes of ``beam`` (all at the same phase), best first.

        All poses of all nodes are evaluated in one vectorised pass; at most ``limit`` children
        (the lowest ranking values) are returned, duplicates included (see :meth:`_layer`).
        ``stride`` is the stride level [m] (default nominal); ``detour`` adds the lattice's
        turns and sideways steps around an obstacle.
        """
        stride = self.stride if stride is None else stride
        opt, geom, gait = self.opt, self.geom, self.gait
        stats.nodes_expanded += len(beam)
        phase = beam[0].phase
        swing = gait.swing_mask(phase)
        stance_next = ~gait.swing_mask(phase + 1)
        S = np.flatnonzero(swing)
        T = np.flatnonzero(~swing)
        if len(S) == 0:
            children = [
                c for n in beam for c in self._all_stance_children(n, goal, stats, stride, detour)
            ]
            return sorted(children, key=lambda c: c.f)[:limit]
        lattices = [self._lattice(node, goal, stride, detour) for node in beam]
        parent = np.concatenate([np.full(len(lat), k) for k, lat in enumerate(lattices)])
        if len(parent) == 0:
            return []
        body = np.concatenate([lat.body for lat in lattices])
        lateral = np.concatenate([lat.lateral for lat in lattices])
        stretch = self.steps.advance_cost(np.concatenate([lat.advance for lat in lattices]))
        for k, node in enumerate(beam):
            rows = parent == k
            sub = body[rows]
            self._attitude(sub, node.feet)
            body[rows] = sub
        feet0 = np.stack([n.feet for n in beam])[parent]  # [B, n, 3]
        cost0 = np.stack([n.feet_cost for n in beam])[parent]
        B, L = len(body), len(S)
        nominal_xy = body[:, None, :2] + np.einsum(
            "bij,lj->bli", planar_rotations(body[:, 3]), geom.nominal_feet[S, :2]
        )
        # Stance feet must stay reachable.
        R = pose_rotations(body)
        stance_ok = geom.reach.contains(T[None, :], self._local(feet0[:, T], body, R)).all(axis=1)
        stats.last_layer[REASONS[0]] += int((~stance_ok).sum())
        # Candidate footholds of each swing leg at each pose.
        old = feet0[:, S]  # [B, L, 3]
        limits = self.steps.longest[S]  # [L]
        idx = self._windows(old[..., :2], nominal_xy, limits)  # [L, C]
        if idx.shape[1] == 0 or not stance_ok.any():
            stats.last_layer[REASONS[1]] += int(stance_ok.sum())
            return []
        pts = self.cands.points[idx]  # [L, C, 3]
        pcost = np.where(idx >= 0, self.cands.cost[idx], np.inf)  # [L, C]
        local = self._local(np.broadcast_to(pts, (B, *pts.shape)), body, R)  # [B, L, C, 3]
        ok = geom.reach.contains(S[None, :, None], local) & (idx >= 0)[None]
        ok &= np.abs(pts[None, ..., 2] - old[:, :, None, 2]) <= opt.max_step_height
        step = (pts[None, ..., 0] - old[:, :, None, 0]) ** 2
        step += (pts[None, ..., 1] - old[:, :, None, 1]) ** 2
        ok &= step <= limits[None, :, None] ** 2
        # The swing arc depends on the old and new footholds only: once per beam node.
        lifts = np.stack([n.feet[S] for n in beam])  # [nodes, L, 3]
        clear = self.swing.clears(lifts, np.broadcast_to(pts, (len(beam), *pts.shape)))
        ok &= clear[parent]
        ok &= local[..., 1] * geom.side[S][None, :, None] >= 0.5 * opt.min_foot_distance
        nom = geom.nominal_feet[S]
        dev = (local[..., 0] - nom[None, :, None, 0]) ** 2
        dev += (local[..., 1] - nom[None, :, None, 1]) ** 2
        score = opt.w_foothold * pcost[None] + opt.w_nominal * dev / (self.stride / 2) ** 2
        score += opt.w_stretch * self.steps.step_cost(np.sqrt(step))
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
        bi, mi = np.nonzero(np.isfinite(csum) & np.asarray(stance_ok)[:, None])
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
            flocal = self._local(feet, body[bi], R[bi])
            gap = flocal[:, self.front, 0] - flocal[:, self.back, 0]
            geo_ok &= (gap >= 0.5 * opt.min_foot_distance).all(axis=1)
        geo_any = np.bincount(bi, weights=geo_ok, minlength=B) > 0
        stats.last_layer[REASONS[2]] += int((stance_ok & ~no_foot & ~geo_any).sum())
        # Static stability now (stance feet of this phase) and next (with the new footholds).
        com = self._com(body[bi], feet, R[bi])  # the CoM moves with the legs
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
            * np.abs(wrap_angle(body[kb, 3] - np.array([n.body[3] for n in beam])[parent[kb]]))
            + opt.w_lateral * lateral[kb]
            + opt.w_stretch * stretch[kb]
            + opt.w_heading * self._misalignment(body[kb], dist, goal)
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
        self, node: SearchNode, goal: Goal, stats: SearchStats, stride: float, detour: bool
    ) -> list[SearchNode]:
        """Children of a phase with every foot down: only the body moves."""
        lattice = self._lattice(node, goal, stride, detour)
        if len(lattice) == 0:
            return []
        body, lateral = lattice.body, lattice.lateral
        stretch = self.steps.advance_cost(lattice.advance)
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
        g = g + self.opt.w_stretch * stretch[keep]
        g = g + self.opt.w_turn * np.abs(wrap_angle(body[keep, 3] - node.body[3]))
        g = g + self.opt.w_heading * self._misalignment(body[keep], dist, goal)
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
