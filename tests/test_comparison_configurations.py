"""Tests of hexopt.comparison.configurations: names, overrides, unavailable configurations."""

from __future__ import annotations

import pytest

from hexopt.comparison.configurations import (
    DEFAULT_CONFIGURATIONS,
    SolverConfiguration,
    all_configurations,
    select_configurations,
)
from hexopt.comparison.results_csv import read_results
from hexopt.errors import ConfigError
from hexopt.paths import REPO_ROOT
from hexopt.trajopt.options import TrajoptOptions


def test_default_list_is_the_documented_default_and_includes_a_peer():
    """No --solvers gives the default configurations, among them a peer outside CasADi."""
    chosen = select_configurations(None)
    assert tuple(c.name for c in chosen) == DEFAULT_CONFIGURATIONS
    assert any(c.kind == "peer" for c in chosen)
    assert {"ipopt-amd", "ipopt-auto", "fatrop", "sqpmethod-qpoases", "mim-csqp"} <= set(
        DEFAULT_CONFIGURATIONS
    )


def test_configurations_known_not_to_converge_carry_a_cpu_limit_of_their_own():
    """sqpmethod (qpOASES, OSQP, HPIPM), L-BFGS and CSQP are capped; IPOPT (exact Hessian) and
    Box-FDDP are limited only by the sweep."""
    known = all_configurations()
    for name in ("sqpmethod-qpoases", "sqpmethod-osqp", "sqpmethod-hpipm", "ipopt-lbfgs"):
        assert known[name].cpu_limit_s is not None and known[name].cpu_limit_s > 0
    assert known["mim-csqp"].cpu_limit_s is not None and known["mim-csqp"].cpu_limit_s > 0
    for name in ("ipopt-amd", "ipopt-auto", "crocoddyl-boxfddp"):
        assert known[name].cpu_limit_s is None


def test_fatrop_cap_is_a_backstop_above_its_published_solves():
    """fatrop converges on the shipped problems: its own CPU cap (what stops a hang, as it
    reports no iterations) is at least twice the longest solve CPU time of the converged fatrop
    runs in the published comparison (docs/data/solver_comparison_results.csv)."""
    runs = read_results(REPO_ROOT / "docs" / "data" / "solver_comparison_results.csv")
    solves = [r.solve_cpu_s for r in runs if r.solver == "fatrop" and r.converged]
    assert solves, "the published comparison has no converged fatrop run"
    cap = all_configurations()["fatrop"].cpu_limit_s
    assert cap is not None and cap >= 2 * max(solves)


def test_unknown_name_is_one_clear_error_listing_the_known_ones():
    """An unknown configuration is a ConfigError whose hint lists every known name."""
    with pytest.raises(ConfigError) as info:
        select_configurations("ipopt-amd,nosuch")
    assert "nosuch" in str(info.value)
    assert "ipopt-auto" in info.value.hint


def test_duplicates_are_run_once_in_the_given_order():
    """A name given twice is one configuration; the order is the user's."""
    chosen = select_configurations("fatrop, ipopt-amd,fatrop")
    assert [c.name for c in chosen] == ["fatrop", "ipopt-amd"]


def test_overrides_apply_on_the_problem_options_and_diagnosis_is_off():
    """A CasADi configuration keeps the problem's options and sets only its own fields."""
    base = TrajoptOptions(knots_per_phase=4, clearance=0.03)
    options = all_configurations()["ipopt-auto"].trajopt_options(base)
    assert options.linear_solver_ordering == "auto"
    assert (options.knots_per_phase, options.clearance) == (4, 0.03)
    assert options.diagnose is False
    sqp = all_configurations()["sqpmethod-osqp"].trajopt_options(base)
    assert (sqp.solver, sqp.qp_solver) == ("sqpmethod", "osqp")


def test_every_known_casadi_configuration_builds_valid_options():
    """Every available CasADi configuration's overrides pass TrajoptOptions' validation."""
    for config in all_configurations().values():
        if config.kind == "casadi" and not config.unavailable:
            config.trajopt_options(TrajoptOptions())


def test_a_configuration_hexopt_cannot_run_says_why():
    """sqpmethod with HPIPM is listed, and (while trajopt has no HPIPM adapter) says why."""
    config = all_configurations()["sqpmethod-hpipm"]
    from hexopt.trajopt.options import QP_SOLVERS

    if "hpipm" in QP_SOLVERS:
        assert config.unavailable == ""
    else:
        assert "hpipm" in config.unavailable and "qp_solver" in config.unavailable


def test_bad_configurations_are_rejected_at_construction():
    """Unknown kinds, names with commas and peers without a peer name are ConfigErrors."""
    with pytest.raises(ConfigError):
        SolverConfiguration("x", "matlab")
    with pytest.raises(ConfigError):
        SolverConfiguration("a,b", "casadi")
    with pytest.raises(ConfigError):
        SolverConfiguration("p", "peer", {})
