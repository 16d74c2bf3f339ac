"""From a cost map to a :class:`FootstepPlan`: candidates, beam search, body QP, the plan."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hexopt.footsteps.body_qp import refine_body_pose
from hexopt.footsteps.candidates import foothold_candidates
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase
from hexopt.footsteps.search import FootstepSearch, Goal, SearchNode, SearchResult
from hexopt.footsteps.walker import LegGeometry
from hexopt.gait.schedule import Gait
from hexopt.terrain.heightmap import HeightMap


def plan_footsteps(
    terrain: HeightMap,
    cost: ArrayLike,
    valid: ArrayLike | None,
    geom: LegGeometry,
    gait: Gait,
    start: tuple[float, float, float],
    goal: Goal,
    options: PlannerOptions | None = None,
    *,
    robot: str | None = None,
    terrain_file: str = "terrain.npz",
    progress: Any = None,
) -> FootstepPlan:
    """Plan footsteps from ``start`` to ``goal`` over a cost map.

    Args:
        terrain: Height map.
        cost: ``[ny, nx]`` foothold cost in [0, 1] (e.g. ``CostMap.cost``).
        valid: ``[ny, nx]`` where the cost is known (e.g. ``CostMap.valid``); None: everywhere.
        geom: The robot's search geometry (:meth:`LegGeometry.from_robot`).
        gait: Contact schedule (:func:`hexopt.gait.make_gait`).
        start: ``(x [m], y [m], yaw [rad])``.
        goal: Goal region.
        options: Planner options (defaults if None).
        robot: Robot name or URDF path recorded in the plan (default ``geom.robot``).
        terrain_file: The terrain path recorded in the plan.
        progress: Optional tqdm-like bar, one tick per phase searched.

    Raises:
        PlanningError: no plan (``error.furthest`` says where the search got and why).
        ConfigError: the cost arrays do not match the height map.

    """
    opt = options or PlannerOptions()
    t0 = time.perf_counter()
    cands = foothold_candidates(
        terrain, cost, valid, max_cost=opt.max_foothold_cost, nms_radius=opt.nms_radius,
        edge_margin=opt.edge_margin, map_margin=opt.map_margin,
    )  # fmt: skip
    cost_a = np.asarray(cost, dtype=float)
    valid_a = np.ones(terrain.shape, bool) if valid is None else np.asarray(valid, dtype=bool)
    search = FootstepSearch(terrain, cost_a, valid_a, cands, geom, gait, opt)
    t1 = time.perf_counter()
    result = search.run(start, goal, progress=progress)
    t2 = time.perf_counter()
    plan = plan_from_search(result, geom, gait, opt, robot or geom.robot, terrain_file)
    t3 = time.perf_counter()
    plan.meta.update(
        longest_steps=[round(float(v), 4) for v in search.steps.longest],
        stride_levels=[round(v, 4) for v in search.steps.levels],
        candidates=len(cands),
        time_candidates=t1 - t0,
        time_search=t2 - t1,
        time_body_qp=t3 - t2,
        time_total=t3 - t0,
    )
    return plan


def plan_from_search(
    result: SearchResult,
    geom: LegGeometry,
    gait: Gait,
    opt: PlannerOptions,
    robot: str,
    terrain_file: str,
) -> FootstepPlan:
    """Turn the search's states into plan phases, refining every body pose with the body QP."""
    path = result.path
    n = geom.n_legs
    phases, margins, refined = [], [], 0
    statuses: dict[str, int] = {}
    for k, node in enumerate(path[1:]):
        stance_now = ~gait.swing_mask(k)
        stance_next = ~gait.swing_mask(k + 1) if k + 1 < len(path) - 1 else np.ones(n, bool)
        last = k == len(path) - 2
        pose, margin = _pose(node, geom, stance_now, stance_next, opt, fix_xy=last)
        if pose[2] is not None:
            refined += int(pose[2] > 0)
            statuses[pose[3]] = statuses.get(pose[3], 0) + 1
        margins.append(margin)
        phases.append(
            Phase(
                duration=gait.phase_durations[k % gait.n_phases],
                swing_legs=gait.swing_groups[k % gait.n_phases],
                footholds=node.feet.copy(),
                foothold_costs=node.feet_cost.copy(),
                body=BodyPose(tuple(map(float, pose[0])), tuple(map(float, pose[1]))),  # type: ignore[arg-type]
                step_height=gait.step_height,
            )
        )
    start = path[0]
    stats = result.stats
    steps = _step_lengths(start.feet, phases)
    meta = {
        "algorithm": "beam search over body-pose lattice x foothold combinations",
        "beam_width": opt.beam_width,
        "gait": gait.name,
        "n_phases": len(phases),
        "stride": result.stride,
        "longest_step": float(steps.max()) if len(steps) else 0.0,
        "steps_beyond_stride": int((steps > result.stride + 1e-6).sum()),
        "nodes_expanded": stats.nodes_expanded,
        "children_generated": stats.children_generated,
        "backtracks": stats.backtracks,
        "rejections": dict(stats.rejections),
        "stability_margins": margins,
        "min_stability_margin": float(min(margins)) if margins else None,
        "body_qp": {"refined": refined, "phases": len(phases), "osqp_status": statuses},
        "reached_goal": True,
        "search_cost": path[-1].g,
        "time_search_only": result.time,
    }
    return FootstepPlan(
        robot=robot,
        leg_names=geom.leg_names,
        initial_footholds=start.feet.copy(),
        initial_body=BodyPose(
            (float(start.body[0]), float(start.body[1]), float(start.body[2])),
            (float(start.body[4]), float(start.body[5]), float(start.body[3])),
        ),
        phases=tuple(phases),
        terrain=terrain_file,
        mu=geom.mu,
        meta=meta,
    )


def _step_lengths(initial: np.ndarray, phases: list[Phase]) -> np.ndarray:
    """Horizontal length [m] of every swing step of the phases, in order."""
    lengths, before = [], initial
    for phase in phases:
        moved = np.linalg.norm(phase.footholds[:, :2] - before[:, :2], axis=1)
        lengths += moved[moved > 0].tolist()
        before = phase.footholds
    return np.array(lengths)


def _pose(
    node: SearchNode,
    geom: LegGeometry,
    stance_now: np.ndarray,
    stance_next: np.ndarray,
    opt: PlannerOptions,
    fix_xy: bool = False,
) -> tuple[tuple[Any, Any, Any, Any], float]:
    level = (node.body[:3].copy(), node.body[[4, 5, 3]].copy(), None, "")
    if not opt.refine_body:
        return level, node.margin
    pose = refine_body_pose(
        geom, node.feet, stance_now, stance_next, node.body[:3], float(node.body[3]),
        opt.stability_margin, fix_xy=fix_xy, tilt=(float(node.body[4]), float(node.body[5])),
    )  # fmt: skip
    return (pose.position, pose.rpy, pose.scale, pose.status), pose.margin
