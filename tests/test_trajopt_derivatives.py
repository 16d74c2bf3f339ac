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
def problem():
    robot = load_robot("snake_monster")
    terrain = make_terrain("fractal", length=2.0, seed=4, flat_start=0.1)
    plan = tripod_walk_plan(robot, terrain, 1, 0.08)
    sched = knot_schedule(plan, 3).in_leg_order(plan.leg_names, robot.leg_names)
    return robot, SymbolicTwin(robot), terrain, sched, initial_guess(robot, sched)


def _build(problem, **options):
    return build_nlp(*problem[:4], problem[4], TrajoptOptions(**options), 0.9)


@pytest.fixture(scope="module", params=["sx", "compiled"])
def nlp(request, problem):
    return _build(problem, kernels=request.param, hessian="exact")


@pytest.fixture(scope="module")
def reference(problem):
    """The NLP with the terrain inline (the SX path): CasADi's AD of it is the reference."""
    return _build(problem, kernels="sx", structured_derivatives=False)


def _point(nlp, seed):
    rng = np.random.default_rng(seed)
    w = nlp.w0 + 0.05 * rng.standard_normal(nlp.w0.size)
    return w, rng.standard_normal(nlp.lbg.size), 0.7


def _dense(value):
    return np.asarray(ca.densify(value))


def test_values_do_not_depend_on_how_the_terrain_enters(nlp, reference):
    """f and g (the NLP's graph, and as the derivative kernels return them) equal those with the
    terrain's B-spline inline: the terrain as data changes nothing."""
    w, _, _ = _point(nlp, 0)
    ref = ca.Function("ref", [reference.nlp["x"]], [reference.nlp["f"], reference.nlp["g"]])(w)
    got = ca.Function("got", [nlp.nlp["x"]], [nlp.nlp["f"], nlp.nlp["g"]])(w)
    f_kernels = nlp.derivatives["grad_f"](w, [])[0]
    g_kernels = nlp.derivatives["jac_g"](w, [])[0]
    for f, g in ((got[0], got[1]), (f_kernels, g_kernels)):
        np.testing.assert_allclose(_dense(f), _dense(ref[0]), rtol=1e-12)
        np.testing.assert_allclose(_dense(g), _dense(ref[1]), atol=1e-12)


def test_structured_jacobian_equals_automatic_differentiation(nlp, reference):
    """jac_g assembled from one differentiated knot equals CasADi's AD of the whole g."""
    w, _, _ = _point(nlp, 0)
    x = reference.nlp["x"]
    g = reference.nlp["g"]
    g_ref, j_ref = (_dense(v) for v in ca.Function("ref", [x], [g, ca.jacobian(g, x)])(w))
    g_s, j_s = (_dense(v) for v in nlp.derivatives["jac_g"](w, []))
    np.testing.assert_allclose(g_s, g_ref, atol=1e-12)
    np.testing.assert_allclose(j_s, j_ref, atol=1e-9, rtol=1e-9)


def test_structured_gradient_and_hessian_equal_automatic_differentiation(nlp, reference):
    """grad_f and the upper triangle of the Lagrangian Hessian match CasADi's AD."""
    w, lam, sigma = _point(nlp, 1)
    x, f, g = reference.nlp["x"], reference.nlp["f"], reference.nlp["g"]
    lam_sym, sig_sym = ca.MX.sym("l", g.shape[0]), ca.MX.sym("s")
    lagrangian = sig_sym * f + ca.dot(lam_sym, g)
    ref = ca.Function(
        "ref", [x, sig_sym, lam_sym], [f, ca.gradient(f, x), ca.triu(ca.hessian(lagrangian, x)[0])]
    )
    f_ref, grad_ref, h_ref = (_dense(v) for v in ref(w, sigma, lam))
    f_s, grad_s = (_dense(v) for v in nlp.derivatives["grad_f"](w, []))
    h_s = _dense(nlp.derivatives["hess_lag"](w, [], sigma, lam))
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


def test_gauss_newton_hessian_is_the_cost_residuals_jtj(problem):
    """hessian="gauss_newton" gives 2σ·JᵣᵀJᵣ of the cost residuals: positive semi-definite, free
    of the multipliers, and equal to the exact Hessian of the cost wherever the cost is linear
    least squares (the force-rate and acceleration terms)."""
    nlp = _build(problem, kernels="sx", hessian="gauss_newton")
    w, lam, sigma = _point(nlp, 4)
    h1 = _dense(nlp.derivatives["hess_lag"](w, [], sigma, lam))
    h2 = _dense(nlp.derivatives["hess_lag"](w, [], sigma, 3.0 * lam))
    np.testing.assert_array_equal(h1, h2)
    full = np.triu(h1) + np.triu(h1, 1).T
    assert np.linalg.eigvalsh(full).min() > -1e-8 * np.abs(full).max()
    nv = nlp.nv
    exact_nlp = _build(problem, kernels="sx", hessian="exact")
    exact = _dense(exact_nlp.derivatives["hess_lag"](w, [], sigma, 0 * lam))
    a = slice(2 * nv, 3 * nv)  # acceleration of knot 0: cost sqrt(w)·a only
    np.testing.assert_allclose(h1[a, a], exact[a, a], rtol=1e-9, atol=1e-12)


def test_limited_memory_gives_no_hessian(problem):
    """hessian="limited_memory" hands IPOPT no hess_lag (it builds its own L-BFGS model)."""
    nlp = _build(problem, kernels="sx", hessian="limited_memory")
    assert nlp.derivatives is not None and "hess_lag" not in nlp.derivatives


@pytest.mark.parametrize("kernels", ["sx", "compiled"])
def test_switched_hessian_is_gauss_newton_first_then_exact(problem, kernels):
    """hessian="gauss_newton_then_exact": the first gauss_newton_iterations evaluations give
    the Gauss–Newton Hessian, every later one the exact Hessian; reset() starts again."""
    switched = _build(problem, kernels=kernels, gauss_newton_iterations=2)
    gauss_newton = _build(problem, kernels=kernels, hessian="gauss_newton")
    exact = _build(problem, kernels=kernels, hessian="exact")
    w, lam, sigma = _point(switched, 5)
    h_gn = _dense(gauss_newton.derivatives["hess_lag"](w, [], sigma, lam))
    h_exact = _dense(exact.derivatives["hess_lag"](w, [], sigma, lam))
    assert np.abs(h_gn - h_exact).max() > 1e-3 * np.abs(h_exact).max()  # they differ here
    hess = switched.derivatives["hess_lag"]
    for expected in (h_gn, h_gn, h_exact, h_exact):  # gauss_newton_iterations = 2
        np.testing.assert_array_equal(_dense(hess(w, [], sigma, lam)), expected)
    switched.hessian_switch.reset()
    np.testing.assert_array_equal(_dense(hess(w, [], sigma, lam)), h_gn)
    assert exact.hessian_switch is None and gauss_newton.hessian_switch is None
