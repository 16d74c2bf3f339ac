import casadi as ca
import numpy as np
import pytest

from hexopt.robot import SymbolicTwin, load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.transcription import build_nlp


@pytest.fixture(scope="module")
def nlp():
    robot = load_robot("snake_monster")
    terrain = make_terrain("fractal", length=2.0, seed=4, flat_start=0.1)
    plan = tripod_walk_plan(robot, terrain, 1, 0.08)
    sched = knot_schedule(plan, 3).in_leg_order(plan.leg_names, robot.leg_names)
    guess = initial_guess(robot, sched)
    return build_nlp(robot, SymbolicTwin(robot), terrain, sched, guess, TrajoptOptions(), 0.9)


def _point(nlp, seed):
    rng = np.random.default_rng(seed)
    w = nlp.w0 + 0.05 * rng.standard_normal(nlp.w0.size)
    return w, rng.standard_normal(nlp.lbg.size), 0.7


def test_structured_jacobian_equals_automatic_differentiation(nlp):
    """jac_g assembled from one differentiated knot equals CasADi's AD of the whole g."""
    w, _, _ = _point(nlp, 0)
    x = nlp.nlp["x"]
    reference = ca.Function("ref", [x], [nlp.nlp["g"], ca.jacobian(nlp.nlp["g"], x)])
    g_ref, j_ref = (np.asarray(ca.densify(v)) for v in reference(w))
    g, j = (np.asarray(ca.densify(v)) for v in nlp.derivatives["jac_g"](w, []))
    np.testing.assert_allclose(g, g_ref, atol=1e-12)
    np.testing.assert_allclose(j, j_ref, atol=1e-9, rtol=1e-9)


def test_structured_gradient_and_hessian_equal_automatic_differentiation(nlp):
    """grad_f and the upper triangle of the Lagrangian Hessian match CasADi's AD."""
    w, lam, sigma = _point(nlp, 1)
    x, f, g = nlp.nlp["x"], nlp.nlp["f"], nlp.nlp["g"]
    lam_sym, sig_sym = ca.MX.sym("l", g.shape[0]), ca.MX.sym("s")
    lagrangian = sig_sym * f + ca.dot(lam_sym, g)
    reference = ca.Function(
        "ref", [x, sig_sym, lam_sym], [f, ca.gradient(f, x), ca.triu(ca.hessian(lagrangian, x)[0])]
    )
    f_ref, grad_ref, h_ref = (np.asarray(ca.densify(v)) for v in reference(w, sigma, lam))
    f_s, grad_s = (np.asarray(ca.densify(v)) for v in nlp.derivatives["grad_f"](w, []))
    h_s = np.asarray(ca.densify(nlp.derivatives["hess_lag"](w, [], sigma, lam)))
    np.testing.assert_allclose(f_s, f_ref, rtol=1e-12)
    np.testing.assert_allclose(grad_s, grad_ref, atol=1e-9, rtol=1e-9)
    np.testing.assert_allclose(h_s, h_ref, atol=1e-7, rtol=1e-7)


def test_jacobian_matches_finite_differences(nlp):
    """A random directional derivative of g matches central finite differences."""
    w, _, _ = _point(nlp, 2)
    d = np.random.default_rng(3).standard_normal(w.size) * 1e-6
    g_fun = ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])
    fd = (np.asarray(g_fun(w + d)) - np.asarray(g_fun(w - d))).ravel() / 2.0
    _, j = nlp.derivatives["jac_g"](w, [])
    np.testing.assert_allclose(np.asarray(ca.mtimes(j, d)).ravel(), fd, atol=1e-9)
