import casadi as ca
import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.robot import SymbolicTwin, load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.optimize import optimize_plan
from hexopt.trajopt.options import TrajoptOptions, VariableScales
from hexopt.trajopt.scaling import scale_vector, scaled_nlp
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.transcription import build_nlp
from hexopt.verify import verify_trajectory


@pytest.fixture(scope="module")
def nlp():
    robot = load_robot("snake_monster")
    terrain = make_terrain("fractal", length=2.0, seed=4, flat_start=0.1)
    plan = tripod_walk_plan(robot, terrain, 1, 0.08)
    sched = knot_schedule(plan, 3).in_leg_order(plan.leg_names, robot.leg_names)
    guess = initial_guess(robot, sched)
    return build_nlp(robot, SymbolicTwin(robot), terrain, sched, guess, TrajoptOptions(), 0.9)


def _dense(value):
    return np.asarray(ca.densify(value))


def test_scale_vector_follows_the_stage_layout():
    """Each knot's variables get the configuration, velocity, acceleration and force scales in
    the order [δ (nv), v (nv), a (nv), f (rest)]."""
    scales = VariableScales(configuration=0.1, velocity=2.0, acceleration=30.0, force=0.5)
    s = scale_vector(scales, nv=2, stage_size=9, knots=2)
    stage = [0.1, 0.1, 2.0, 2.0, 30.0, 30.0, 0.5, 0.5, 0.5]
    np.testing.assert_array_equal(s, stage + stage)


@pytest.mark.parametrize("value", [0.0, -1.0, float("inf"), True])
def test_scales_must_be_positive_numbers(value):
    """A zero, negative, infinite or boolean scale is refused with the field named."""
    with pytest.raises(ConfigError) as info:
        VariableScales(force=value)
    assert info.value.field == "variable_scales.force"


def test_scaled_problem_is_the_same_problem_in_new_variables(nlp):
    """With w = s·y: f and g at y are those at w; the structured gradient is s·∇f, the Jacobian
    J·diag(s), the Hessian diag(s)·H·diag(s); guess and bounds are divided by s."""
    rng = np.random.default_rng(0)
    s = np.exp(rng.uniform(-2.0, 2.0, nlp.w0.size))
    scaled = scaled_nlp(nlp, s)
    w = nlp.w0 + 0.05 * rng.standard_normal(nlp.w0.size)
    y = w / s
    lam = rng.standard_normal(nlp.lbg.size)
    values = ca.Function("v", [nlp.nlp["x"]], [nlp.nlp["f"], nlp.nlp["g"]])(w)
    values_y = ca.Function("v", [scaled.nlp["x"]], [scaled.nlp["f"], scaled.nlp["g"]])(y)
    for a, b in zip(values, values_y, strict=True):
        np.testing.assert_allclose(_dense(b), _dense(a), rtol=1e-12, atol=1e-12)
    d, dy = nlp.derivatives, scaled.derivatives
    np.testing.assert_allclose(
        _dense(dy["grad_f"](y, [])[1]).ravel(), s * _dense(d["grad_f"](w, [])[1]).ravel()
    )
    np.testing.assert_allclose(
        _dense(dy["jac_g"](y, [])[1]), _dense(d["jac_g"](w, [])[1]) * s[None, :], atol=1e-12
    )
    hess = _dense(d["hess_lag"](w, [], 0.7, lam))
    np.testing.assert_allclose(
        _dense(dy["hess_lag"](y, [], 0.7, lam)), s[:, None] * hess * s[None, :], atol=1e-9
    )
    np.testing.assert_allclose(scaled.w0 * s, nlp.w0)
    np.testing.assert_allclose(scaled.lbw * s, nlp.lbw)
    np.testing.assert_allclose(scaled.ubw * s, nlp.ubw)


def test_scaled_solve_returns_the_walk_in_the_original_variables():
    """IPOPT on the scaled variables converges on a flat step and the trajectory (decoded from
    the solution multiplied back by the scales) passes every verification check."""
    robot = load_robot("snake_monster")
    flat = make_terrain("flat", length=1.5, width=1.2)
    plan = tripod_walk_plan(robot, flat, n_steps=1, step_length=0.06)
    options = TrajoptOptions(knots_per_phase=4, variable_scaling=True, diagnose=False)
    result = optimize_plan(plan, flat, robot, options)
    assert result.converged, result.summary()
    assert verify_trajectory(result.trajectory, robot=robot).passed
