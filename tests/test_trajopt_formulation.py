"""The walking NLP's formulation: every constraint, cost and bound is one class owning its rows,
parameters, bounds, names and scale; the formulation only assembles them."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from hexopt.robot import SymbolicTwin, load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.chart import chart_functions
from hexopt.trajopt.formulation import Constraint, ProblemData, RowBound, WalkingFormulation
from hexopt.trajopt.formulation.quantities import KnotQuantities
from hexopt.trajopt.ground import InterpolantGround
from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.transcription import build_nlp


@pytest.fixture(scope="module")
def setup():
    robot = load_robot("snake_monster")
    terrain = make_terrain("fractal", length=2.0, seed=4, flat_start=0.1)
    plan = tripod_walk_plan(robot, terrain, 2, 0.08)
    sched = knot_schedule(plan, 3).in_leg_order(plan.leg_names, robot.leg_names)
    guess = initial_guess(robot, sched)
    options = TrajoptOptions(kernels="sx")
    data = ProblemData(robot, terrain, sched, guess, options, 0.9)
    return robot, SymbolicTwin(robot), terrain, data, WalkingFormulation(robot, options)


def _knot_values(setup, k, w):
    """Every knot constraint's rows at knot k and point w, by constraint name."""
    robot, twin, terrain, data, form = setup
    ground = InterpolantGround(terrain.casadi_interpolant("bspline"))
    rows = form.knot_function(twin, ground)(w, form.knot_parameter_values(data)[:, k], [])[0]
    rows = np.asarray(rows).ravel()
    out, start = {}, 0
    for c in form.knot_constraints:
        out[c.name] = rows[start : start + c.size(form.dims)]
        start += c.size(form.dims)
    return out


def test_each_constraint_names_its_applied_rows_inside_its_own_rows(setup):
    """At every knot and interval, a constraint's applied rows lie inside its own rows, carry its
    name, unit, scale and relaxation, and no row is applied twice."""
    _, _, _, data, form = setup
    n = data.schedule.n
    for k in range(n):
        groups = [(form.knot_constraints, form.knot_rows(data, k))]
        if k < n - 1:
            gap, path = form.interval_rows(data, k)
            groups.append((form.interval_constraints, gap + path))
        for constraints, rows in groups:
            starts, start = {}, 0
            for c in constraints:
                starts[c.name, id(c)] = (start, start + c.size(form.dims), c)
                start += c.size(form.dims)
            assert len({r[0] for r in rows}) == len(rows)
            for j, lo, up, info in rows:
                owner = [c for a, b, c in starts.values() if a <= j < b]
                assert len(owner) == 1
                c = owner[0]
                assert (info.block, info.unit, info.scale, info.relaxation) == (
                    c.name, c.unit, c.scale, c.relaxation)  # fmt: skip
                assert lo <= up and info.scale > 0 and info.knot == k


def test_physics_never_relaxes_and_limits_do(setup):
    """The diagnosis may relax limits (torque, friction, clearance, ...), never the physics
    (dynamics, integration, stance contact)."""
    form = setup[4]
    relax = {c.name: c.relaxation for c in (*form.knot_constraints, *form.interval_constraints)}
    for hard in ("dynamics_base", "integration_q", "integration_v", "stance_position"):
        assert relax[hard] is None
    for soft in ("torque_limits", "friction_cone", "swing_clearance", "support_polygon"):
        assert relax[soft] is not None and relax[soft] > 0


def test_parameters_are_laid_out_once_with_their_declared_sizes(setup):
    """Each named parameter appears once in a stage's layout; its value has its declared size,
    and the chart reference comes first (the terrain-point kernels read it there)."""
    _, _, _, data, form = setup
    for params, n in ((form.knot_parameters, data.schedule.n),
                      (form.interval_parameters, data.schedule.n - 1)):  # fmt: skip
        names = [p.name for p in params]
        assert len(set(names)) == len(names)
        for p in params:
            for k in (0, n - 1):
                assert p.value(data, k).shape == (p.size(form.dims),)
    assert form.knot_parameters[0].name == "q_ref"
    assert form.interval_parameters[0].name == "q_ref_0"


def test_dynamics_and_torque_rows_equal_pinocchio(setup):
    """Oracle: at a random point, the base rows are Pinocchio's RNEA − Σ Jᵀf over m·g and the
    torque rows its joint rows over the effort limits."""
    robot, _, _, data, form = setup
    rng = np.random.default_rng(0)
    w = 0.1 * rng.standard_normal(form.dims.nw)
    values = _knot_values(setup, 2, w)
    nv, nf = robot.nv, form.dims.nf
    q = np.asarray(chart_functions(robot.nq)[0](data.guess.q[2], w[:nv])).ravel()
    v, a = w[nv : 2 * nv], w[2 * nv : 3 * nv]
    forces = w[3 * nv : 3 * nv + 3 * nf].reshape(nf, 3) * data.weight
    pdata = robot.model.createData()
    tau = pin.rnea(robot.model, pdata, q, v, a).copy()
    pin.computeJointJacobians(robot.model, pdata, q)
    pin.updateFramePlacements(robot.model, pdata)
    for i, fid in enumerate(robot.foot_frame_ids):
        jac = pin.getFrameJacobian(robot.model, pdata, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        tau -= jac.T @ forces[i]
    np.testing.assert_allclose(values["dynamics_base"], tau[:6] / data.weight, atol=1e-10)
    np.testing.assert_allclose(values["torque_limits"], tau[6:] / robot.tau_max, atol=1e-10)


def test_velocity_bounds_at_the_ends_are_rest_and_elsewhere_limits(setup):
    """Variable bounds apply in order: rest at the ends overrides the joint velocity limits there
    (and is named so); in between the joint rates are bounded by the URDF limits."""
    robot, _, _, data, form = setup
    lbw, ubw, w0, names = form.variables(data)
    nw, nv = form.dims.nw, robot.nv
    v = slice(nv, 2 * nv)
    first, middle = np.arange(nw)[v], nw * 2 + np.arange(nw)[v]
    assert {names[j].block for j in first} == {"rest_at_ends"}
    np.testing.assert_array_equal(ubw[first], 0.0)
    assert {names[j].block for j in middle[6:]} == {"joint_velocity_limits"}
    np.testing.assert_allclose(ubw[middle[6:]], robot.v_max)
    assert np.all((lbw <= w0) & (w0 <= ubw))


class BodyAbove(Constraint):
    """Test constraint: the base at least 0.1 m high at every knot."""

    name = "body_above"
    unit = "m"

    def size(self, dims):
        return 1

    def rows(self, x: KnotQuantities):
        return x.q[2]

    def bounds(self, data, k):
        return [RowBound(0, 0.1, np.inf, "base z")]


def test_a_new_constraint_is_one_class(setup):
    """Adding a constraint is writing one class and listing it: the transcription places its
    rows at every knot with its bounds and name, and g evaluates its expression."""
    robot, twin, terrain, data, _ = setup
    form = WalkingFormulation(robot, data.options)
    form.knot_constraints = (*form.knot_constraints, BodyAbove())
    nlp = build_nlp(robot, twin, terrain, data.schedule, data.guess, data.options, 0.9,
                    formulation=form)  # fmt: skip
    mine = [j for j, r in enumerate(nlp.rows) if r.block == "body_above"]
    assert len(mine) == data.schedule.n
    np.testing.assert_array_equal(nlp.lbg[mine], 0.1)
    g = np.asarray(ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])(nlp.w0)).ravel()
    np.testing.assert_allclose(g[mine], data.guess.q[:, 2], atol=1e-12)


def test_rows_are_in_stage_order(setup):
    """Stage-wise order for structure-exploiting solvers: each knot's rows start with the gap
    (integration) rows of its interval; path_rows counts the rest."""
    robot, twin, terrain, data, _ = setup
    nlp = build_nlp(robot, twin, terrain, data.schedule, data.guess, data.options, 0.9)
    nv, start = robot.nv, 0
    for k, path in enumerate(nlp.path_rows):
        gap = 2 * nv if k < data.schedule.n - 1 else 0
        blocks = [r.block for r in nlp.rows[start : start + gap + path]]
        assert blocks[:gap] == (["integration_q"] * nv + ["integration_v"] * nv)[:gap]
        assert "integration_q" not in blocks[gap:]
        assert {r.knot for r in nlp.rows[start : start + gap + path]} == {k}
        start += gap + path
    assert start == len(nlp.rows)
