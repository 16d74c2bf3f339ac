"""hessian = "gauss_newton_then_exact": the switch, its restart rule, and real solves with it."""

import casadi as ca
import numpy as np
import pytest

from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.hessian_switch import SwitchedHessian, switched_hessian_function
from hexopt.trajopt.optimize import optimize_plan
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.standard_plans import tripod_walk_plan


def _tiny_switch(calls: int, violation: float) -> SwitchedHessian:
    """A switch between two 2 × 2 'Hessians' (x, p, lam_f, lam_g) -> triu H."""
    x, p, lf, lg = ca.MX.sym("x", 2), ca.MX.sym("p", 0), ca.MX.sym("lam_f"), ca.MX.sym("lam_g", 1)
    gn = ca.Function("gn", [x, p, lf, lg], [ca.MX(ca.DM([[1.0, 0.0], [0.0, 1.0]]))])
    ex = ca.Function("ex", [x, p, lf, lg], [ca.triu(ca.MX(ca.DM([[2.0, 3.0], [3.0, 4.0]])))])
    return SwitchedHessian(gn, ex, calls, violation)


def test_switch_counts_evaluations_and_restarts_exact_only():
    """The first calls give the Gauss–Newton matrix, later ones the exact one; a reset starts
    counting again, a reset with exact_only gives the exact one from the first call."""
    switch = _tiny_switch(2, 0.1)
    hess = switched_hessian_function(switch)
    args = (np.zeros(2), [], 1.0, np.zeros(1))
    first = [float(ca.DM(hess(*args))[0, 0]) for _ in range(4)]
    assert first == [1.0, 1.0, 2.0, 2.0]
    switch.reset()
    assert float(ca.DM(hess(*args))[0, 0]) == 1.0
    switch.reset(exact_only=True)
    assert float(ca.DM(hess(*args))[0, 0]) == 2.0
    assert float(ca.DM(hess(*args))[0, 1]) == 3.0  # the union sparsity holds the exact entries


def test_restart_rule_reads_the_primal_infeasibility_at_the_switch():
    """Only at the iteration of the switch, and only above the threshold, is a stop asked."""
    switch = _tiny_switch(3, 0.05)
    history = {"iterations": {"inf_pr": [1.0, 0.5, 0.2, 0.3]}}
    switch.solver_stats = lambda: history
    assert not switch.stop_after_iteration(2)  # not the switch's iteration
    assert switch.stop_after_iteration(3) and switch.restart_requested
    assert switch.violation_at_switch == 0.3
    switch.reset(exact_only=True)
    assert switch.violation_at_switch == 0.3  # the restart reports the switch it replaced
    switch.reset()
    assert switch.violation_at_switch is None  # a new solve does not inherit it
    history["iterations"]["inf_pr"][-1] = 0.01
    assert not switch.stop_after_iteration(3) and not switch.restart_requested
    switch.reset(exact_only=True)
    history["iterations"]["inf_pr"][-1] = 0.3
    assert not switch.stop_after_iteration(3)  # the restarted solve is never stopped


@pytest.fixture(scope="module")
def walk(robot):
    terrain = make_terrain("fractal", length=1.5, width=1.2, seed=2, flat_start=0.1)
    return tripod_walk_plan(robot, terrain, 2, 0.08), terrain


@pytest.mark.slow
def test_switched_solve_converges_to_the_exact_hessians_point(robot, walk):
    """Gauss–Newton steps first, exact after: the solve converges where the exact Hessian's
    does (same KKT conditions), in fewer iterations on this walk."""
    plan, terrain = walk
    exact = optimize_plan(plan, terrain, robot, TrajoptOptions(hessian="exact"))
    switched = optimize_plan(plan, terrain, robot, TrajoptOptions())
    assert exact.converged and switched.converged
    assert switched.stats["gauss_newton_restarted_after"] == 0
    assert switched.iterations < exact.iterations
    np.testing.assert_allclose(switched.objective, exact.objective, rtol=1e-3)


@pytest.mark.slow
def test_a_failed_gauss_newton_phase_restarts_from_the_guess(robot, walk):
    """With a threshold no iterate meets, the solver stops at the switch and solves again from
    the guess with the exact Hessian: the exact solve's iterates, plus the wasted ones."""
    plan, terrain = walk
    exact = optimize_plan(plan, terrain, robot, TrajoptOptions(hessian="exact"))
    options = TrajoptOptions(gauss_newton_iterations=4, gauss_newton_violation=1e-300)
    restarted = optimize_plan(plan, terrain, robot, options)
    assert restarted.converged
    assert restarted.stats["gauss_newton_restarted_after"] == 4
    assert restarted.stats["gauss_newton_violation_at_switch"] > 1e-300
    assert restarted.iterations == exact.iterations + 4
    assert restarted.objective == pytest.approx(exact.objective, rel=1e-9)
