"""Footstep search on generated terrains with a known answer, checked independently."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from hexopt.cli import exit_code
from hexopt.errors import PlanningError
from hexopt.footsteps.body_qp import feet_in_base, rotation_zyx
from hexopt.footsteps.crossings import bridged_trench, family_crossing, random_crossing, truth_cost
from hexopt.footsteps.geometric_cost import geometric_cost
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.plan import FootstepPlan
from hexopt.footsteps.planner import plan_footsteps
from hexopt.footsteps.search import Goal, SearchFailure
from hexopt.footsteps.step_length import StepLengths
from hexopt.footsteps.walker import LegGeometry
from hexopt.gait import GaitOptions, make_gait
from hexopt.paths import problems_dir
from hexopt.terrain import make_terrain

MARGIN = 0.02


@pytest.fixture(scope="module")
def geom(robot):
    return LegGeometry.from_robot(robot)


def plan_on(robot, geom, hm, goal, gait="tripod", cost=None, **options):
    gait = make_gait(GaitOptions(type=gait), robot.leg_names, robot.hip_positions)
    cost = geometric_cost(hm, floor=-0.05) if cost is None else cost
    opts = PlannerOptions(stability_margin=MARGIN, **options)
    return plan_footsteps(hm, cost, None, geom, gait, (0.0, 0.0, 0.0), goal, opts)


def new_footholds(plan):
    """[m, 3] footholds placed by swing legs, over the whole plan."""
    idx = {leg: k for k, leg in enumerate(plan.leg_names)}
    return np.array([p.footholds[idx[leg]] for p in plan.phases for leg in p.swing_legs])


def true_com_xy(robot, feet, body):
    """Ground projection of the robot's own CoM (Pinocchio) with every leg on its foothold."""
    position, rpy = np.asarray(body.position), np.asarray(body.rpy)
    local = feet_in_base(feet, position, rpy)
    q = np.array(robot.standing_configuration(), dtype=float)
    for leg, target in zip(robot.leg_names, local):
        q[robot.leg_q_indices(leg)] = robot.leg_ik(leg, target).q
    q[:3] = position
    q[3:7] = Rotation.from_matrix(rotation_zyx(*rpy)).as_quat()  # x, y, z, w
    return np.asarray(robot.com(q))[:2]


def hull_margin(points, p):
    hull = ConvexHull(points[:, :2])
    return float(np.min(-(hull.equations[:, :2] @ p + hull.equations[:, 2])))


def check_plan(plan, robot, geom, hm, goal):
    """Independent checks of the plan contract: the robot's IK, scipy hulls, dense arcs."""
    legs = list(plan.leg_names)
    bodies = [plan.initial_body] + [p.body for p in plan.phases]
    for k, phase in enumerate(plan.phases):
        before = plan.footholds_before(k)
        stance = np.array([leg not in phase.swing_legs for leg in legs])
        assert np.array_equal(phase.footholds[stance], before[stance]), "a stance foot moved"
        assert phase.footholds[:, 2] == pytest.approx(hm.height(*phase.footholds[:, :2].T))
        for body, feet in ((bodies[k], before), (phase.body, phase.footholds)):
            local = feet_in_base(feet, np.asarray(body.position), np.asarray(body.rpy))
            for j, leg in enumerate(legs):
                assert robot.leg_ik(leg, local[j]).reachable, f"phase {k}: {leg} unreachable"
            # The search's CoM model is linear in the feet: allow its 2 mm error.
            assert hull_margin(feet[stance], true_com_xy(robot, feet, body)) >= MARGIN - 2e-3
        d = np.linalg.norm(phase.footholds[:, None, :2] - phase.footholds[None, :, :2], axis=-1)
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 0.08 - 1e-9
    end = np.asarray(plan.phases[-1].body.position)
    assert np.hypot(end[0] - goal.x, end[1] - goal.y) <= goal.tolerance + 1e-9
    assert arc_clearance(plan, hm, plan.phases[0].step_height) >= -1e-9


def test_flat_ground_gives_a_regular_tripod(robot, geom):
    """On flat ground the plan alternates the two tripods, walks straight (yaw 0, y ≈ 0) and
    every leg takes the same forward step in the steady state."""
    hm = make_terrain("flat", length=2.5)
    goal = Goal(1.5, 0.0, 0.05)
    plan = plan_on(robot, geom, hm, goal, cost=np.zeros(hm.shape))
    check_plan(plan, robot, geom, hm, goal)
    groups = [frozenset(p.swing_legs) for p in plan.phases]
    assert all(a != b for a, b in zip(groups, groups[1:])) and len(set(groups)) == 2
    assert all(p.body.rpy[2] == 0.0 for p in plan.phases)
    assert max(abs(p.body.position[1]) for p in plan.phases) < 0.03
    steps = []
    for k, p in enumerate(plan.phases[2:-2], start=2):
        moved = p.footholds - plan.footholds_before(k)
        swing = [plan.leg_names.index(leg) for leg in p.swing_legs]
        steps += moved[swing, 0].tolist()
        assert np.abs(moved[swing, 1]).max() < 1e-9
    assert min(steps) > 0 and max(steps) - min(steps) <= 0.031
    assert plan.meta["body_qp"]["refined"] == len(plan.phases)
    # Nothing to step over: no step stretches beyond the stride (1 cm for the candidate grid).
    assert plan.meta["longest_step"] <= plan.meta["stride"] + 0.01


def test_every_foothold_on_a_stone(robot, geom):
    """Where only the stones are safe, every chosen foothold is on a stone top."""
    hm = make_terrain("stepping_stones", length=2.5, stone_size=0.12, spacing=0.16, depth=0.1)
    cost = np.where(geometric_cost(hm) < 1.0, 0.0, 1.0)
    cost[hm.heights < -0.01] = 1.0
    goal = Goal(1.2, 0.0, 0.1)
    plan = plan_on(robot, geom, hm, goal, cost=cost, stride=0.2)
    check_plan(plan, robot, geom, hm, goal)
    feet = new_footholds(plan)
    iy, ix = hm.cell_of(feet[:, 0], feet[:, 1])
    assert (cost[iy, ix] == 0.0).all() and (feet[:, 2] == 0.0).all()
    assert feet[:, 0].max() > 1.2  # the robot really crossed the stone field


def test_gap_is_stepped_over(robot, geom):
    """A trench narrower than a stride is crossed by every leg without a foothold in it."""
    hm = make_terrain("gap", length=2.5, start_x=0.6, gap_width=0.1, depth=0.3)
    goal = Goal(1.4, 0.0, 0.1)
    plan = plan_on(robot, geom, hm, goal, stride=0.2)
    check_plan(plan, robot, geom, hm, goal)
    feet = new_footholds(plan)
    assert not ((feet[:, 0] > 0.6 - 0.02) & (feet[:, 0] < 0.7 + 0.02)).any()
    assert (plan.phases[-1].footholds[:, 0] > 0.7).all()


def test_stairs_feet_on_treads_not_edges(robot, geom):
    """On 4 cm stairs every foothold is on a tread, at least 2 cm from a riser edge."""
    start, tread, n = 0.5, 0.2, 4
    hm = make_terrain("stairs", length=2.8, riser=0.04, tread=tread, start_x=start, n_steps=n)
    goal = Goal(1.6, 0.0, 0.1)
    plan = plan_on(robot, geom, hm, goal, stride=0.2)
    check_plan(plan, robot, geom, hm, goal)
    feet = new_footholds(plan)
    edges = start + tread * np.arange(n)
    assert np.abs(feet[:, 0:1] - edges[None, :]).min() >= 0.02
    assert plan.phases[-1].footholds[:, 2].min() == pytest.approx(0.16)


def test_impossible_goal_is_reported_not_looped(robot, geom):
    """Behind a 0.5 m trench the search stops with a PlanningError saying how far it got."""
    hm = make_terrain("gap", length=2.5, start_x=0.6, gap_width=0.5, depth=0.3)
    with pytest.raises(PlanningError) as info:
        plan_on(robot, geom, hm, Goal(1.5, 0.0, 0.1))
    failure = info.value.furthest
    assert isinstance(failure, SearchFailure) and failure.furthest is not None
    assert failure.furthest.body[0] < 0.6 and failure.stats.nodes_expanded < 400
    assert "furthest state" in info.value.message and info.value.hint
    assert exit_code(info.value) == 3  # hexopt plan's exit status for no plan


def test_goal_off_the_map(robot, geom):
    """A goal off the height map is a PlanningError naming the map extent."""
    hm = make_terrain("flat", length=2.0)
    with pytest.raises(PlanningError, match="off the height map"):
        plan_on(robot, geom, hm, Goal(5.0, 0.0, 0.1))


@pytest.mark.parametrize("gait, duty", [("ripple", 2 / 3), ("wave", 5 / 6)])
def test_other_gaits_plan_and_keep_more_feet_down(robot, geom, gait, duty):
    """Ripple and wave plans reach the goal with 4 and 5 feet down in every phase."""
    hm = make_terrain("flat", length=2.0)
    goal = Goal(0.5, 0.0, 0.05)
    plan = plan_on(robot, geom, hm, goal, gait=gait, cost=np.zeros(hm.shape))
    check_plan(plan, robot, geom, hm, goal)
    down = {6 - len(p.swing_legs) for p in plan.phases}
    assert down == {round(6 * duty)}


def test_plan_json_round_trip(robot, geom, tmp_path):
    """A saved plan loads back with the same phases, footholds and body poses."""
    hm = make_terrain("flat", length=2.0)
    plan = plan_on(robot, geom, hm, Goal(0.4, 0.0, 0.05), cost=np.zeros(hm.shape))
    back = FootstepPlan.load(plan.save(tmp_path / "plan.json"))
    assert back.leg_names == plan.leg_names and len(back.phases) == len(plan.phases)
    for a, b in zip(plan.phases, back.phases):
        assert np.array_equal(a.footholds, b.footholds) and a.body == b.body
    assert back.meta["nodes_expanded"] == plan.meta["nodes_expanded"]


def test_search_is_deterministic(robot, geom):
    """The same problem gives the same plan: identical footholds, body poses equal to the body
    QP's tolerance (the OSQP workspace is reused between solves)."""
    hm = make_terrain("rubble", length=2.0, n_rocks=20, seed=2, flat_start=0.45)
    goal = Goal(0.8, 0.0, 0.1)
    a, b = (plan_on(robot, geom, hm, goal) for _ in range(2))
    assert len(a.phases) == len(b.phases)
    for pa, pb in zip(a.phases, b.phases):
        assert np.array_equal(pa.footholds, pb.footholds)
        assert pa.body.position == pytest.approx(pb.body.position, abs=1e-7)
        assert pa.body.rpy == pytest.approx(pb.body.rpy, abs=1e-7)


def wall_terrain():
    hm = make_terrain("flat", length=2.0)
    heights = hm.heights.copy()
    heights[:, (hm.x_coords >= 0.5) & (hm.x_coords < 0.52)] = 0.07  # a 2 cm thick, 7 cm wall
    return hm.with_heights(heights, name="wall")


def arc_clearance(plan, hm, step_height, samples=200):
    """Smallest height [m] of the promised swing arcs above the bilinear terrain plus the
    required clearance (1 cm at mid-swing, scaled by the arc's parabola)."""
    worst = np.inf
    idx = {leg: k for k, leg in enumerate(plan.leg_names)}
    s = np.linspace(0.0, 1.0, samples)[1:-1, None]
    for k, phase in enumerate(plan.phases):
        for leg in phase.swing_legs:
            p0, p1 = plan.footholds_before(k)[idx[leg]], phase.footholds[idx[leg]]
            line = p0 + s * (p1 - p0)
            apex = max(p0[2], p1[2]) + step_height
            z = line[:, 2] + (apex - 0.5 * (p0[2] + p1[2])) * 4 * s[:, 0] * (1 - s[:, 0])
            gap = z - hm.height(line[:, 0], line[:, 1]) - 0.01 * 4 * s[:, 0] * (1 - s[:, 0])
            worst = min(worst, float(np.min(gap)))
    return worst


def test_swing_arcs_clear_a_wall(robot, geom):
    """A 7 cm wall is crossed with 10 cm steps (every swing arc clears it), not with 4 cm."""
    hm = wall_terrain()
    goal = Goal(1.0, 0.0, 0.1)
    gait = make_gait(GaitOptions(step_height=0.1), robot.leg_names, robot.hip_positions)
    cost = geometric_cost(hm)
    plan = plan_footsteps(hm, cost, None, geom, gait, (0, 0, 0), goal, PlannerOptions(stride=0.22))
    assert (plan.phases[-1].footholds[:, 0] > 0.52).all()
    assert arc_clearance(plan, hm, 0.1) >= -1e-9
    low = make_gait(GaitOptions(step_height=0.04), robot.leg_names, robot.hip_positions)
    with pytest.raises(PlanningError, match="no reachable foothold|left behind"):
        plan_footsteps(hm, cost, None, geom, low, (0, 0, 0), goal, PlannerOptions(stride=0.22))


def plan_problem(path, robot, cost_of):
    from hexopt.pipeline.problem import load_problem

    problem = load_problem(path)
    hm = problem.build_terrain()
    geom = LegGeometry.from_robot(robot, problem.robot.body_height)
    gait = make_gait(problem.gait, robot.leg_names, robot.hip_positions)
    cost, valid = cost_of(hm)
    start = (problem.start.x, problem.start.y, problem.start.yaw)
    plan = plan_footsteps(hm, cost, valid, geom, gait, start, problem.goal, problem.planner)
    return problem, hm, plan


SHIPPED = sorted(problems_dir().glob("*.toml"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_problems_are_plannable(robot, path):
    """Every shipped problem file plans (geometric foothold cost) and passes the checks."""
    problem, hm, plan = plan_problem(
        path, robot, lambda hm: (geometric_cost(hm, floor=-0.05), None)
    )
    check_plan(plan, robot, LegGeometry.from_robot(robot), hm, problem.goal)


TUNED = [p for p in SHIPPED if "stride" in p.read_text()]


@pytest.mark.parametrize("path", TUNED, ids=lambda p: p.stem)
def test_shipped_problems_plan_without_their_tuned_stride(robot, path):
    """The shipped problems that set a longer planner.stride (gap, stairs, stepping stones)
    also plan at the default stride, the search stretching the steps it needs."""
    from dataclasses import replace

    from hexopt.pipeline.problem import load_problem

    assert TUNED, "no shipped problem tunes the stride"
    problem = load_problem(path)
    hm = problem.build_terrain()
    gait = make_gait(problem.gait, robot.leg_names, robot.hip_positions)
    options = replace(problem.planner, stride=None)
    start = (problem.start.x, problem.start.y, problem.start.yaw)
    cost = geometric_cost(hm, floor=-0.05)
    plan = plan_footsteps(hm, cost, None, LegGeometry.from_robot(robot), gait, start,
                          problem.goal, options)  # fmt: skip
    check_plan(plan, robot, LegGeometry.from_robot(robot), hm, problem.goal)
    assert plan.meta["stride"] < problem.planner.stride
    assert plan.meta["longest_step"] > plan.meta["stride"]


@pytest.mark.slow
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_problems_plan_with_the_learned_cost_map(robot, path):
    """Every shipped problem plans with the cost map its file asks for, checks included."""
    from hexopt.learning import compute_costmap
    from hexopt.pipeline.problem import load_problem

    model = load_problem(path).costmap_model

    def learned(hm):
        costmap = compute_costmap(hm, model=model)
        return costmap.cost, costmap.valid

    problem, hm, plan = plan_problem(path, robot, learned)
    check_plan(plan, robot, LegGeometry.from_robot(robot), hm, problem.goal)


def test_body_turns_towards_the_walking_direction(robot, geom):
    """Starting 0.6 rad off the heading to the goal, the body ends facing closer to it."""
    hm = make_terrain("flat", length=2.5, width=2.0)
    gait = make_gait(GaitOptions(), robot.leg_names, robot.hip_positions)
    goal = Goal(1.2, 0.0, 0.1)
    opts = PlannerOptions()
    plan = plan_footsteps(hm, np.zeros(hm.shape), None, geom, gait, (0, 0, 0.6), goal, opts)
    check_plan(plan, robot, geom, hm, goal)
    assert plan.phases[-1].body.rpy[2] <= 0.6 - 0.1


def fixed_stride(geom):
    """Planner options of the search before adaptive steps and routes: every step within the
    stride, straight to the goal."""
    stride = geom.default_stride()
    return {"stride": stride, "max_stride": stride, "stretch_levels": 0, "route": False}


def swing_steps(plan):
    """``[(p0, p1)]`` lift-off and touch-down of every swing step of the plan."""
    out, before = [], plan.initial_footholds
    for phase in plan.phases:
        moved = np.flatnonzero(np.linalg.norm(phase.footholds - before, axis=1) > 0)
        out += [(before[i], phase.footholds[i]) for i in moved]
        before = phase.footholds
    return out


def test_stone_field_is_crossed_without_tuning_the_stride(robot, geom):
    """On 9–10 cm stones with 22 % missing (exact cost map) the default options plan to the
    goal with every foothold safe, taking some steps longer than the stride; the fixed-stride
    search fails on the same field."""
    crossing = random_crossing("stones", 0)
    hm, goal = crossing.terrain, crossing.goal
    plan = plan_on(robot, geom, hm, goal, cost=crossing.cost)
    check_plan(plan, robot, geom, hm, goal)
    feet = new_footholds(plan)
    iy, ix = hm.cell_of(feet[:, 0], feet[:, 1])
    assert (crossing.cost[iy, ix] == 0.0).all()
    assert plan.meta["longest_step"] > plan.meta["stride"] + 0.02
    with pytest.raises(PlanningError):
        plan_on(robot, geom, hm, goal, cost=crossing.cost, **fixed_stride(geom))


def test_trench_is_crossed_with_long_steps_only_over_it(robot, geom):
    """Over a 12 cm trench (18 cm of unsafe ground with the 3 cm margins) every leg steps
    across once; only steps that cross the trench are longer than the stride (+1 cm), and some
    are; the fixed-stride search fails."""
    truth = family_crossing("trench", gap_width=0.12, depth=0.25, start_x=0.6)
    hm, cost = truth.heightmap, truth_cost(truth)
    goal = Goal(1.4, 0.0, 0.1)
    plan = plan_on(robot, geom, hm, goal, cost=cost)
    check_plan(plan, robot, geom, hm, goal)
    feet = new_footholds(plan)
    assert not ((feet[:, 0] > 0.6 - 0.03) & (feet[:, 0] < 0.72 + 0.03)).any()
    stride = plan.meta["stride"]
    long = [(p0, p1) for p0, p1 in swing_steps(plan) if np.hypot(*(p1 - p0)[:2]) > stride + 0.01]
    assert long and all(p0[0] < 0.6 and p1[0] > 0.72 for p0, p1 in long)
    with pytest.raises(PlanningError):
        plan_on(robot, geom, hm, goal, cost=cost, **fixed_stride(geom))


def test_trench_wider_than_the_longest_step_is_reported(robot, geom):
    """A trench whose unsafe band is wider than any leg's longest step stops the search with
    the clear PlanningError (how far it got, why, a hint) before the trench, quickly."""
    opts = PlannerOptions()
    longest = StepLengths.build(geom.default_stride(), geom.reach_lengths(), 2).longest_step
    truth = family_crossing("trench", gap_width=longest, depth=0.25, start_x=0.6)
    hm, cost = truth.heightmap, truth_cost(truth)
    with pytest.raises(PlanningError) as info:
        plan_on(robot, geom, hm, Goal(1.5, 0.0, 0.1), cost=cost)
    failure = info.value.furthest
    assert failure.furthest.feet[:, 0].max() < 0.6
    assert failure.stats.nodes_expanded <= opts.max_expansions
    assert "furthest state" in info.value.message and info.value.hint


def test_blocked_straight_way_is_walked_around(robot, geom):
    """A 50 cm trench across the straight way, solid ground beyond y = 0.2 m: the search follows
    the route over the solid side, turning towards it and back, with every foothold safe."""
    hm, cost = bridged_trench(bridge_y=0.2)
    goal = Goal(1.6, 0.0, 0.1)
    plan = plan_on(robot, geom, hm, goal, cost=cost)
    check_plan(plan, robot, geom, hm, goal)
    assert plan.meta["route"] is not None
    feet = new_footholds(plan)
    iy, ix = hm.cell_of(feet[:, 0], feet[:, 1])
    assert (cost[iy, ix] == 0.0).all()
    yaws = [p.body.rpy[2] for p in plan.phases]
    assert max(yaws) > 0.2 and min(yaws) < -0.2


@pytest.mark.slow
def test_without_the_route_the_blocked_way_fails(robot, geom):
    """Without the route (planner.route = false) the same blocked trench stops the search."""
    hm, cost = bridged_trench(bridge_y=0.2)
    with pytest.raises(PlanningError):
        plan_on(robot, geom, hm, Goal(1.6, 0.0, 0.1), cost=cost, route=False)
