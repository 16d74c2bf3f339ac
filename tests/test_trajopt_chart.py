import casadi as ca
import numpy as np
import pinocchio as pin
from hypothesis import given
from hypothesis import strategies as st

from hexopt.robot import load_robot
from hexopt.trajopt.chart import chart_functions

ROBOT = load_robot("snake_monster")
FROM, TO = chart_functions(ROBOT.nq)
vectors = st.lists(st.floats(-0.8, 0.8), min_size=ROBOT.nv, max_size=ROBOT.nv)


def _reference(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    quat = rng.standard_normal(4)
    joints = rng.uniform(ROBOT.q_lower, ROBOT.q_upper)
    return np.r_[rng.uniform(-1.0, 1.0, 3), quat / np.linalg.norm(quat), joints]


@given(vectors, st.integers(0, 1000))
def test_chart_round_trip_and_unit_quaternion(delta, seed):
    """to_chart(q_ref, from_chart(q_ref, δ)) = δ and the quaternion stays unit for |δθ| < π."""
    q_ref = _reference(seed)
    q = np.asarray(FROM(q_ref, delta)).ravel()
    assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12
    np.testing.assert_allclose(np.asarray(TO(q_ref, q)).ravel(), delta, atol=1e-10)


def test_chart_is_first_order_pinocchio_integrate():
    """Near δ = 0 the chart agrees with pinocchio.integrate to first order (same tangent)."""
    q_ref = _reference(3)
    delta = 1e-6 * np.linspace(-1.0, 1.0, ROBOT.nv)
    q_chart = np.asarray(FROM(q_ref, delta)).ravel()
    # the base translation is world-frame in the chart, base-frame in pinocchio: compare rotations
    # and joints through pinocchio's difference, whose angular part must match δθ
    dv = pin.difference(ROBOT.model, q_ref, q_chart)
    np.testing.assert_allclose(dv[3:], delta[3:], atol=1e-11)


def test_chart_derivative_is_finite_at_zero():
    """The chart's Jacobian and Hessian are finite at δ = 0 (no singularity at the guess)."""
    q_ref = ca.DM(_reference(5))
    delta = ca.SX.sym("d", ROBOT.nv)
    q = FROM(q_ref, delta)
    jac = ca.Function("j", [delta], [ca.jacobian(q, delta), ca.hessian(ca.sumsqr(q), delta)[0]])
    j, h = (np.asarray(x) for x in jac(np.zeros(ROBOT.nv)))
    assert np.all(np.isfinite(j)) and np.all(np.isfinite(h))
