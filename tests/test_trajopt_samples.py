"""Limits between knots: the NLP's dynamics samples and the dense copy's forces."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from hexopt.robot import SymbolicTwin, load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.chart import chart_functions
from hexopt.trajopt.dense_forces import ForceDistributor, distribute_forces
from hexopt.trajopt.formulation import ProblemData, WalkingFormulation
from hexopt.trajopt.ground import InterpolantGround
from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.output import dense_samples_per_interval
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan


@pytest.fixture(scope="module")
def daisy():
    robot = load_robot("daisy_like")
    terrain = make_terrain("flat", length=2.0, width=1.2)
    plan = tripod_walk_plan(robot, terrain, 2, 0.1, step_height=0.05)
    sched = knot_schedule(plan, 3).in_leg_order(plan.leg_names, robot.leg_names)
    options = TrajoptOptions(kernels="sx", dynamics_samples=2)
    data = ProblemData(robot, terrain, sched, initial_guess(robot, sched), options, 0.9)
    return robot, SymbolicTwin(robot), terrain, data, WalkingFormulation(robot, options)


def _joint_torques(robot, q, v, a, forces):
    data = robot.model.createData()
    tau = pin.rnea(robot.model, data, q, v, a).copy()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    jac = [pin.getFrameJacobian(robot.model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
           for f in robot.foot_frame_ids]  # fmt: skip
    for i, j in enumerate(jac):
        tau -= j.T @ forces[i]
    return tau, np.array(jac)


def test_sample_rows_are_the_dynamics_at_the_sample_instants(daisy):
    """Oracle: the interval's sample rows are Pinocchio's RNEA − Σ Jᵀg at q(s), v(s) and the
    interval's acceleration, at s = Δt/2 and at the interval's end (s = Δt, before the
    acceleration changes), with the sample's own forces g."""
    robot, twin, terrain, data, form = daisy
    ground = InterpolantGround(terrain.casadi_interpolant("bspline"))
    k, d = 1, form.dims
    rng = np.random.default_rng(1)
    w0, w1 = (0.05 * rng.standard_normal(d.nw) for _ in range(2))
    p = form.interval_parameter_values(data)[:, k]
    rows = np.asarray(form.interval_function(twin, ground)(w0, w1, p, np.zeros(0))[0]).ravel()
    starts, start = {}, 0
    for c in form.interval_constraints:
        starts[c.name] = start
        start += c.size(d)
    nv, nf, dt = robot.nv, d.nf, float(data.schedule.dt[k])
    q0 = np.asarray(chart_functions(robot.nq)[0](data.guess.q[k], w0[:nv])).ravel()
    v0, a0 = w0[nv : 2 * nv], w0[2 * nv : 3 * nv]
    for j in (1, 2):
        s = dt * j / 2
        q = pin.integrate(robot.model, q0, v0 * s + 0.5 * a0 * s * s)
        g = w0[3 * nv + 3 * nf * j : 3 * nv + 3 * nf * (j + 1)].reshape(nf, 3) * data.weight
        tau, _ = _joint_torques(robot, q, v0 + a0 * s, a0, g)
        base = rows[starts["interval_dynamics_base"] + 6 * (j - 1) :][:6]
        torque = rows[starts["interval_torque_limits"] + d.nj * (j - 1) :][: d.nj]
        np.testing.assert_allclose(base, tau[:6] / data.weight, atol=1e-9)
        np.testing.assert_allclose(torque, tau[6:] / robot.tau_max, atol=1e-9)


def test_sample_forces_are_zero_on_feet_not_down_over_the_interval(daisy):
    """A foot lifting off, in the air or touching down during an interval has no sample force
    there (its bounds are zero), and the last knot, which starts no interval, has none."""
    robot, _, _, data, form = daisy
    lbw, ubw, _, names = form.variables(data)
    nw, nv, nf = form.dims.nw, robot.nv, form.dims.nf
    s = data.schedule
    for k in range(s.n):
        g = slice(k * nw + 3 * nv + 3 * nf, (k + 1) * nw)
        free = np.isinf(ubw[g]).reshape(2, nf, 3)
        down = s.loaded[k] if k < s.n - 1 else np.zeros(nf, dtype=bool)
        assert (free == down[None, :, None]).all()
        assert {names[j].block for j in range(g.start, g.stop)} <= {"swing_force_zero", "free"}


def test_guess_sample_forces_carry_the_weight_on_every_interval(daisy):
    """At the initial guess every sample of every interval has the robot's weight on the feet
    loaded over the interval, with no moment about the centre of mass of the configuration the
    sample ends at: also on a phase's last interval, where the next knot already loads the other
    tripod (interpolating towards its forces would leave the weight unsupported)."""
    robot, _, _, data, form = daisy
    _, _, w0, _ = form.variables(data)
    nw, nv, nf, m = form.dims.nw, robot.nv, form.dims.nf, form.dims.force_samples
    s = data.schedule
    phase_ends = 0
    for k in range(s.n - 1):
        g = w0[k * nw + 3 * nv + 3 * nf : (k + 1) * nw].reshape(m, nf, 3) * data.weight
        np.testing.assert_allclose(g.sum(axis=1)[:, 2], data.weight, rtol=1e-9)
        assert not g[:, ~s.loaded[k]].any()
        feet, com = s.footholds[k + 1], robot.com(data.guess.q[k + 1])
        np.testing.assert_allclose(np.cross(feet - com, g[-1]).sum(axis=0), 0.0, atol=1e-9)
        phase_ends += int(not np.array_equal(s.loaded[k], s.loaded[k + 1]))
    assert phase_ends > 0  # the case of the defect is exercised


def test_no_samples_is_the_knot_only_formulation(daisy):
    """dynamics_samples = 0 gives the knot-only NLP: no sample forces, no sample rows."""
    robot, _, _, data, _ = daisy
    form = WalkingFormulation(robot, data.options.with_(dynamics_samples=0))
    assert form.dims.nw == 3 * robot.nv + 3 * form.dims.nf
    gap, path = form.interval_rows(replace(data, options=form.options), 0)
    names = {info.block for _, _, _, info in gap + path}
    assert names == {"integration_q", "integration_v", "swing_clearance"}


def test_dense_copy_puts_a_sample_on_every_nlp_sample():
    """The dense copy's samples per interval are a multiple of the NLP's dynamics samples."""
    for m in range(0, 7):
        per = dense_samples_per_interval(m)
        assert per >= 10 and per % max(m, 1) == 0


def test_torque_aware_dense_forces_keep_torques_inside_the_limits():
    """Among the forces that realise the base wrench, the dense copy picks ones with the joint
    torques inside the limits when they exist (the interpolation-nearest ones may not)."""
    robot = load_robot("daisy_like")
    q = robot.standing_configuration()
    stance = [i for i, leg in enumerate(robot.leg_names)
              if leg in ("left_front", "left_rear", "right_middle")]  # fmt: skip
    nv = robot.nv
    tau0, jac = _joint_torques(robot, q, np.zeros(nv), np.zeros(nv), np.zeros((6, 3)))
    weight = robot.mass * 9.81
    target = np.tile([0.0, 0.0, weight / 3], (3, 1))  # vertical, equal shares: unbalanced knee
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    js = jac[stance]
    plain = distribute_forces(js[:, :, :6], tau0[:6], normals, target, 0.9, 0.0)
    limits = np.asarray(robot.tau_max) * 0.83  # vertical shares need 102 % of these
    aware = distribute_forces(js[:, :, :6], tau0[:6], normals, target, 0.9, 0.0,
                              torques=(js[:, :, 6:], tau0[6:], limits))  # fmt: skip

    def ratio(forces):
        tau = tau0[6:] - sum(js[i][:, 6:].T @ forces[i] for i in range(3))
        return np.abs(tau / limits).max()

    assert ratio(plain) > 1.0
    assert ratio(aware) <= 1.0 + 1e-6
    base = sum(js[i][:, :6].T @ aware[i] for i in range(3))
    np.testing.assert_allclose(base, tau0[:6], atol=1e-6 * weight)


def test_a_distributor_keeps_its_qps_and_finds_what_fresh_qps_find():
    """One distributor over a walk-like sequence of samples (stance sets, torque rows on and
    off, a sample whose torque rows cannot hold) gives the forces a fresh QP gives each sample:
    its solvers take each sample's matrices, not only the first one's."""
    robot = load_robot("daisy_like")
    rng = np.random.default_rng(3)
    weight = robot.mass * 9.81
    tripods = ([0, 3, 4], [1, 2, 5], list(range(6)))
    distributor = ForceDistributor(0.8, 1.0)
    shapes = set()
    for k in range(24):
        q = robot.standing_configuration()
        q[7:] += rng.normal(0.0, 0.05, q.size - 7)
        nv = robot.nv
        tau0, jac = _joint_torques(robot, q, np.zeros(nv), rng.normal(0.0, 0.3, nv),
                                   np.zeros((6, 3)))  # fmt: skip
        stance = tripods[k % 3]
        js = jac[stance]
        normals = rng.normal([0.0, 0.0, 1.0], 0.15, (len(stance), 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        target = np.tile([0.0, 0.0, weight / len(stance)], (len(stance), 1))
        target += rng.normal(0.0, 2.0, target.shape)
        scale = (0.01, 0.9, 5.0)[k % 3]  # 1 % of the limits: no forces keep the torques inside
        limits = np.asarray(robot.tau_max) * scale
        torques = None if k % 4 == 0 else (js[:, :, 6:], tau0[6:], limits)
        args = (js[:, :, :6], tau0[:6], normals, target)
        kept = distributor.distribute(*args, torques=torques)
        fresh = distribute_forces(*args, 0.8, 1.0, torques=torques)
        assert (kept is None) == (fresh is None), k
        if fresh is not None:
            np.testing.assert_allclose(kept, fresh, atol=1e-6, err_msg=f"sample {k}")
            base = sum(js[i][:, :6].T @ kept[i] for i in range(len(stance)))
            np.testing.assert_allclose(base, tau0[:6], atol=1e-6 * weight)
        shapes.add((len(stance), torques is None))
    assert len(shapes) == 4  # 3 or 6 feet, with or without torque rows
