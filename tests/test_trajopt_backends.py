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


def _one_step_problem(options: TrajoptOptions):
    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.optimize import prepare_problem
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.5, width=1.0)
    plan = tripod_walk_plan(robot, terrain, 1, 0.06)
    return prepare_problem(plan, terrain, robot, options)


def test_stance_positions_are_equalities_except_for_a_backend_needing_a_band():
    """IPOPT gets stance positions as equalities (the NLP before this option); fatrop, which
    declares a stance band, gets ±band inequality rows about the same footholds."""
    from hexopt.trajopt.backends.fatrop_ import STANCE_BAND

    widths = {}
    for solver in ("ipopt", "fatrop"):
        nlp = _one_step_problem(TrajoptOptions(solver=solver, knots_per_phase=2)).nlp
        stance = [i for i, r in enumerate(nlp.rows) if r.block == "stance_position"]
        assert stance
        widths[solver] = nlp.ubg[stance] - nlp.lbg[stance]
        centres = (nlp.ubg[stance] + nlp.lbg[stance]) / 2
        widths[f"{solver} centres"] = centres
    assert np.all(widths["ipopt"] == 0.0)
    np.testing.assert_allclose(widths["fatrop"], 2 * STANCE_BAND, rtol=1e-9)
    np.testing.assert_allclose(widths["fatrop centres"], widths["ipopt centres"], atol=1e-12)


def test_fatrop_gets_at_least_the_dynamics_samples_it_declares():
    """IPOPT gets the asked one sample per interval; fatrop, which declares two (with one it
    does not converge), gets two: twice the interval torque rows of IPOPT's NLP."""
    counts = {}
    for solver in ("ipopt", "fatrop"):
        options = TrajoptOptions(solver=solver, knots_per_phase=2, dynamics_samples=1)
        nlp = _one_step_problem(options).nlp
        counts[solver] = sum(r.block == "interval_torque_limits" for r in nlp.rows)
    assert counts["ipopt"] > 0
    assert counts["fatrop"] == 2 * counts["ipopt"]


@pytest.mark.solvers
def test_hpipm_layout_keeps_the_last_knots_controls():
    """sqpmethod/hpipm's stage layout covers every variable and row once, with an empty
    terminal stage after the last knot (CasADi's HPIPM lays out nu[N] = 0), and CasADi's
    HPIPM interface accepts it."""
    from hexopt.trajopt.backends.sqpmethod_ import hpipm_structure
    from hexopt.trajopt.solvers import make_solver

    options = TrajoptOptions(solver="sqpmethod", qp_solver="hpipm", knots_per_phase=2)
    nlp = _one_step_problem(options).nlp
    layout = hpipm_structure(nlp)
    n = len(nlp.path_rows)
    assert layout["N"] == n and layout["nx"][-1] == layout["nu"][-1] == layout["ng"][-1] == 0
    assert layout["nu"][n - 1] == nlp.stage_size - 2 * nlp.nv > 0
    assert sum(layout["nx"]) + sum(layout["nu"]) == nlp.w0.size
    assert sum(layout["nx"][1:]) + sum(layout["ng"]) == nlp.lbg.size
    solver, _ = make_solver(nlp, options)
    assert solver.hexopt_name == "sqpmethod/hpipm"


@pytest.mark.slow
@pytest.mark.solvers
def test_hpipm_sqp_stays_at_ipopts_optimum():
    """Started at IPOPT's optimum of the same (stage-wise) one-step NLP, sqpmethod/hpipm's QP
    steps keep the point feasible and near it: HPIPM gets the right blocks (a wrong stage
    layout or multiplier map would move it off)."""
    from dataclasses import replace

    from hexopt.trajopt.solvers import make_solver, run_solver

    options = TrajoptOptions(solver="sqpmethod", qp_solver="hpipm", knots_per_phase=4,
                             max_iter=5)  # fmt: skip
    nlp = _one_step_problem(options).nlp
    ipopt = options.with_(solver="ipopt", max_iter=300)
    out = run_solver(make_solver(nlp, ipopt)[0], nlp, ipopt)
    assert out.success, out.status
    at_optimum = replace(nlp, w0=out.w)
    sqp = run_solver(make_solver(at_optimum, options)[0], at_optimum, options)
    import casadi as ca

    g = np.asarray(ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])(sqp.w)).ravel()
    assert np.maximum(np.maximum(nlp.lbg - g, g - nlp.ubg), 0.0).max() < 1e-8
    assert np.abs(sqp.w - out.w).max() < 1e-3
    assert abs(sqp.objective - out.objective) < 1e-6 * max(1.0, abs(out.objective))


def test_capabilities_adjust_raises_options_to_what_a_back_end_needs_and_no_further():
    """A back-end's declared needs lift the options (band, samples) but never lower them, and a
    back-end without custom derivatives gets no structured derivatives; no needs, no change."""
    from hexopt.trajopt.backends.backend import Capabilities

    base = TrajoptOptions(dynamics_samples=1, stance_position_tolerance=0.0)
    plain = Capabilities(custom_derivatives=True, iteration_callback=True, stagewise_hessian=False)
    assert plain.adjust(base) is base
    needy = Capabilities(
        custom_derivatives=False,
        iteration_callback=False,
        stagewise_hessian=True,
        stance_band=1e-4,
        min_dynamics_samples=2,
    )
    adjusted = needy.adjust(base)
    assert adjusted.stance_position_tolerance == 1e-4
    assert adjusted.dynamics_samples == 2
    assert adjusted.structured_derivatives is False
    wider = base.with_(stance_position_tolerance=1e-3, dynamics_samples=3)
    assert needy.adjust(wider).stance_position_tolerance == 1e-3
    assert needy.adjust(wider).dynamics_samples == 3
