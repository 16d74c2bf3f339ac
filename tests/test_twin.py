"""The CasADi symbolic twin agrees with Pinocchio to 1e-9 on random states, for every robot."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
from test_robot_errors import leg_urdf

from hexopt.robot import load_robot
from hexopt.robot.statics import static_stance
from hexopt.robot.twin import SymbolicTwin
from hexopt.robot.twin_check import max_errors, random_states

TOL = 1e-9
SAMPLES = 100
ROBOTS = ("snake_monster", "solo12", "anymal", "hyq", "synthetic")


@pytest.fixture(scope="module")
def synthetic_urdf(tmp_path_factory):
    """Legs with unaligned revolute, aligned and unaligned prismatic joints and tilted mounts."""
    joints = [
        ("revolute", "0.3 0.5 -0.8"),
        ("prismatic", "0 0 1"),
        ("revolute", "1 0 0"),
        ("prismatic", "0.6 0 0.8"),
    ]
    return leg_urdf(tmp_path_factory.mktemp("synthetic") / "synthetic.urdf", joints)


@pytest.fixture(scope="module")
def robots(synthetic_urdf):
    loaded = {name: load_robot(name) for name in ROBOTS[:-1]}
    loaded["synthetic"] = load_robot(synthetic_urdf)
    return loaded


@pytest.mark.parametrize("name", ROBOTS)
def test_twin_matches_pinocchio(robots, name):
    """Feet, Jacobians, velocities, CoM, centroidal momentum, RNEA with contact forces,
    integrate and difference all agree with Pinocchio to 1e-9 on 100 random states."""
    worst = max_errors(robots[name])
    assert max(worst.values()) <= TOL, worst


def test_twin_shapes(robots):
    """Outputs have the documented shapes: P [3, nf], J [3 nf, nv], tau [nv], h [6]."""
    robot = robots["snake_monster"]
    twin = SymbolicTwin(robot)
    q, v, a, forces = next(random_states(robot, 1))
    nf = twin.n_feet
    assert twin.foot_positions(q).shape == (3, nf)
    assert twin.foot_jacobians(q).shape == (3 * nf, robot.nv)
    assert twin.foot_velocities(q, v).shape == (3, nf)
    assert twin.com(q).shape == (3, 1)
    assert twin.centroidal_momentum(q, v).shape == (6, 1)
    assert twin.rnea(q, v, a, forces).shape == (robot.nv, 1)


def test_twin_is_built_once_per_robot(robots):
    """Two twins of the same robot share their CasADi functions."""
    robot = robots["solo12"]
    assert SymbolicTwin(robot).rnea is SymbolicTwin(robot).rnea


def test_twin_accepts_mx(robots):
    """Calling the functions on MX symbols gives an MX graph that evaluates to the same values."""
    robot = robots["anymal"]
    twin = SymbolicTwin(robot)
    q, v, a, forces = next(random_states(robot, 1, seed=3))
    sq, sv, sa = (ca.MX.sym(n, robot.nv + (k == 0)) for k, n in enumerate("qva"))
    sf = ca.MX.sym("F", 3, twin.n_feet)
    outputs = [twin.rnea(sq, sv, sa, sf), twin.foot_positions(sq), twin.com(sq)]
    assert all(isinstance(o, ca.MX) for o in outputs)
    wrapped = ca.Function("wrapped", [sq, sv, sa, sf], outputs)
    for got, want in zip(
        wrapped(q, v, a, forces), [twin.rnea(q, v, a, forces), twin.foot_positions(q), twin.com(q)]
    ):
        assert np.allclose(got.full(), want.full(), atol=1e-12)


def test_static_stance_balances_base_rows(robots):
    """With the static stance forces, the twin's RNEA base rows vanish and the joint rows are
    the static torques (twin and statics agree)."""
    robot = robots["snake_monster"]
    q = robot.standing_configuration()
    stance = static_stance(robot, q, robot.leg_names)
    forces = np.zeros((3, len(robot.leg_names)))
    forces[2] = stance.forces
    zero = np.zeros(robot.nv)
    tau = np.array(SymbolicTwin(robot).rnea(q, zero, zero, forces)).ravel()
    assert np.abs(tau[:6]).max() < 1e-9 * robot.mass * 9.81
    assert np.allclose(tau[6:], stance.torques, atol=1e-9)


def test_integrate_keeps_unit_quaternion_and_inverts_difference(robots):
    """integrate gives a unit quaternion, and integrate(q0, difference(q0, q1)) = q1."""
    robot = robots["hyq"]
    twin = SymbolicTwin(robot)
    rng = np.random.default_rng(5)
    for q0, *_ in random_states(robot, 20, seed=5):
        q1 = np.array(twin.integrate(q0, rng.normal(scale=2.0, size=robot.nv))).ravel()
        assert np.linalg.norm(q1[3:7]) == pytest.approx(1.0, abs=1e-14)
        back = np.array(twin.integrate(q0, twin.difference(q0, q1))).ravel()
        assert np.allclose(pin.difference(robot.model, back, q1), 0, atol=1e-10)


def test_lie_group_derivatives_finite_at_zero(robots):
    """At dv = 0 and q0 = q1 the derivatives used by an NLP are finite and match finite
    differences (the small-angle branches are smooth)."""
    robot = robots["snake_monster"]
    twin = SymbolicTwin(robot)
    q = robot.standing_configuration()
    dv = ca.SX.sym("dv", robot.nv)
    jac = ca.Function("j", [dv], [ca.jacobian(twin.integrate(q, dv), dv)])
    analytic = np.array(jac(np.zeros(robot.nv)))
    eps = 1e-7
    numeric = np.column_stack(
        [
            (np.array(twin.integrate(q, eps * e)) - np.array(twin.integrate(q, -eps * e))).ravel()
            / (2 * eps)
            for e in np.eye(robot.nv)
        ]
    )
    assert np.all(np.isfinite(analytic)) and np.allclose(analytic, numeric, atol=1e-7)
    q1 = ca.SX.sym("q1", robot.nq)
    djac = ca.Function("d", [q1], [ca.jacobian(twin.difference(q, q1), q1)])
    assert np.all(np.isfinite(np.array(djac(q))))


def test_foot_jacobian_matches_finite_differences(robots):
    """J v is the derivative of the foot positions along integrate(q, t v) at t = 0."""
    robot = robots["solo12"]
    twin = SymbolicTwin(robot)
    q, v, *_ = next(random_states(robot, 1, seed=7))
    eps = 1e-6
    ahead = twin.foot_positions(twin.integrate(q, eps * v))
    behind = twin.foot_positions(twin.integrate(q, -eps * v))
    numeric = (np.array(ahead) - np.array(behind)) / (2 * eps)
    analytic = (np.array(twin.foot_jacobians(q)) @ v).reshape(-1, 3).T
    assert np.allclose(numeric, analytic, atol=1e-7)


def test_twin_accepts_sx(robots):
    """Calling the functions on SX symbols gives SX expressions (inlined into an SX graph)."""
    robot = robots["snake_monster"]
    twin = SymbolicTwin(robot)
    q = ca.SX.sym("q", robot.nq)
    com = twin.com(q)
    assert isinstance(com, ca.SX) and ca.depends_on(com, q)


@pytest.mark.benchmark
def test_bench_twin_reports_both_timings():
    """`hexopt bench twin` times twin and Pinocchio (>= 1000 calls) and finds them in agreement."""
    import argparse
    import importlib.util

    from hexopt.paths import benchmarks_dir

    spec = importlib.util.spec_from_file_location("bench_twin", benchmarks_dir() / "bench_twin.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    result = bench.run(argparse.Namespace(robots=["solo12"], calls=1000, samples=10))
    solo = result["robots"]["solo12"]
    assert solo["twin_s"] > 0 and solo["pinocchio_s"] > 0
    assert solo["ratio_twin_over_pinocchio"] == pytest.approx(solo["twin_s"] / solo["pinocchio_s"])
    assert max(solo["max_abs_error_vs_pinocchio"].values()) <= TOL


@pytest.mark.parametrize("name", ["snake_monster", "anymal", "synthetic"])
def test_rnea_derivatives_match_pinocchio(robots, name):
    """CasADi's derivatives of the twin's RNEA equal pin.computeRNEADerivatives: d tau / d q
    (along integrate, in the tangent space), d tau / d v, and d tau / d a = M(q)."""
    robot = robots[name]
    twin = SymbolicTwin(robot)
    model, data = robot.model, robot.data()
    dq, sv, sa = (ca.SX.sym(n, robot.nv) for n in ("dq", "v", "a"))
    sq = ca.SX.sym("q", robot.nq)
    zero_forces = np.zeros((3, twin.n_feet))
    tau = twin.rnea(twin.integrate(sq, dq), sv, sa, zero_forces)
    derivatives = ca.Function(
        "d", [sq, dq, sv, sa], [ca.jacobian(tau, dq), ca.jacobian(tau, sv), ca.jacobian(tau, sa)]
    )
    for q, v, a, _ in random_states(robot, 10, seed=9):
        want = pin.computeRNEADerivatives(model, data, q, v, a)
        got = derivatives(q, np.zeros(robot.nv), v, a)
        for g, w in zip(got, want):
            assert np.abs(g.full() - w).max() <= 1e-8
