import numpy as np
import pytest

from hexopt.trajopt.backends import BACKENDS, backend_for
from hexopt.trajopt.options import SOLVERS, TrajoptOptions
from hexopt.trajopt.solvers import available_solvers


def test_every_solver_option_has_one_backend_module():
    """Each name TrajoptOptions accepts maps to a back-end of that name, in its own module."""
    assert set(BACKENDS) == set(SOLVERS)
    modules = {type(b).__module__ for b in BACKENDS.values()}
    assert len(modules) == len(SOLVERS)
    for name in SOLVERS:
        assert backend_for(TrajoptOptions(solver=name)).name == name


def test_available_solvers_agree_with_the_backends():
    """available_solvers lists exactly the back-ends (and QP solvers) whose plugins load."""
    found = available_solvers()
    for name, backend in BACKENDS.items():
        assert (name in found) == backend.available(TrajoptOptions(solver=name))
    for qp in ("qpoases", "osqp", "hpipm"):
        options = TrajoptOptions(solver="sqpmethod", qp_solver=qp)
        assert (f"sqpmethod/{qp}" in found) == backend_for(options).available(options)


def test_ipopt_takes_the_structured_derivatives_and_fatrop_does_not():
    """Only back-ends declaring custom_derivatives get grad_f/jac_g/hess_lag in their settings."""
    from types import SimpleNamespace

    marker = {"grad_f": object(), "jac_g": object(), "hess_lag": object()}
    nlp = SimpleNamespace(derivatives=marker, path_rows=(1, 1), nv=1, stage_size=3,
                          equality=[True])  # fmt: skip
    for name, backend in BACKENDS.items():
        settings = backend.settings(nlp, TrajoptOptions(solver=name))
        assert ("hess_lag" in settings) == backend.capabilities.custom_derivatives, name


def test_limited_memory_reaches_ipopt():
    """hessian="limited_memory" switches IPOPT's hessian_approximation."""
    from types import SimpleNamespace

    options = TrajoptOptions(hessian="limited_memory")
    settings = backend_for(options).settings(SimpleNamespace(derivatives=None), options)
    assert settings["ipopt"]["hessian_approximation"] == "limited-memory"


def test_stagewise_backend_gets_no_cost_coupling_knots():
    """For a back-end needing a stage-wise Hessian the force-rate cost (coupling knots) is 0."""
    from hexopt.robot import SymbolicTwin, load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.guess import initial_guess
    from hexopt.trajopt.schedule import knot_schedule
    from hexopt.trajopt.standard_plans import tripod_walk_plan
    from hexopt.trajopt.transcription import build_nlp

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.5, width=1.0)
    plan = tripod_walk_plan(robot, terrain, 1, 0.06)
    sched = knot_schedule(plan, 2).in_leg_order(plan.leg_names, robot.leg_names)
    guess = initial_guess(robot, sched)
    options = TrajoptOptions(kernels="sx", structured_derivatives=False)
    w = None
    rates = []
    for stagewise in (False, True):
        nlp = build_nlp(robot, SymbolicTwin(robot), terrain, sched, guess, options, 0.9,
                        stagewise_hessian=stagewise)  # fmt: skip
        if w is None:
            w = nlp.w0 + 0.1 * np.random.default_rng(0).standard_normal(nlp.w0.size)
        rates.append(float(np.asarray(nlp.outputs(w)[-1])[-1, 0]))
    assert rates[0] > 0.0 and rates[1] == 0.0


@pytest.mark.solvers
def test_hpipm_refusal_is_one_clear_error():
    """sqpmethod/hpipm gets the stage structure, but CasADi's HPIPM wants a terminal stage
    without controls: make_solver raises SolverSetupError naming the failed check (no crash)."""
    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.optimize import prepare_problem
    from hexopt.trajopt.solvers import SolverSetupError, make_solver
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.5, width=1.0)
    plan = tripod_walk_plan(robot, terrain, 1, 0.06)
    options = TrajoptOptions(solver="sqpmethod", qp_solver="hpipm", knots_per_phase=2)
    prepared = prepare_problem(plan, terrain, robot, options)
    with pytest.raises(SolverSetupError, match="sqpmethod/hpipm cannot take this NLP"):
        make_solver(prepared.nlp, options)
