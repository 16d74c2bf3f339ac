"""Tests of hexopt.comparison.profiles: Dolan–Moré profiles counting verified runs only."""

from __future__ import annotations

import numpy as np
import pytest

from hexopt.comparison.profiles import cost_table, performance_ratios, plot_profiles, profile
from hexopt.comparison.records import RunRecord


def run(problem, solver, solve_cpu_s, verified=True, repeat=0, iterations=10):
    return RunRecord(
        problem, solver, repeat, "converged", converged=True, verified=verified,
        solve_cpu_s=solve_cpu_s, solve_s=10 * solve_cpu_s, iterations=iterations,
    )  # fmt: skip


RECORDS = [
    run("p1", "a", 1.0), run("p1", "b", 2.0),
    run("p2", "a", 4.0), run("p2", "b", 1.0),
    run("p3", "a", 3.0), run("p3", "b", 0.5, verified=False),
]  # fmt: skip


def test_profile_matches_a_hand_computed_one():
    """rho_s(tau) is the fraction of problems solved within tau of the best (by hand)."""
    problems, solvers, table = cost_table(RECORDS, "solve_cpu_s")
    assert problems == ["p1", "p2", "p3"] and solvers == ["a", "b"]
    ratios = performance_ratios(table)
    np.testing.assert_allclose(ratios[:, 0], [1.0, 4.0, 1.0])
    np.testing.assert_allclose(ratios[:2, 1], [2.0, 1.0])
    rho = profile(ratios, np.array([1.0, 2.0, 4.0, 1e9]))
    np.testing.assert_allclose(rho[0], [2 / 3, 2 / 3, 1.0, 1.0])
    np.testing.assert_allclose(rho[1], [1 / 3, 2 / 3, 2 / 3, 2 / 3])


def test_an_unverified_run_never_counts_as_solved_even_when_fastest():
    """b's 0.5 s on p3 was not verified: p3 is unsolved by b and a is best there."""
    _, _, table = cost_table(RECORDS, "solve_cpu_s")
    assert table[2, 1] == np.inf
    assert performance_ratios(table)[2, 0] == 1.0


def test_a_verified_trajectory_of_a_solver_that_did_not_converge_is_not_solved():
    """A run stopped at its iteration limit whose trajectory happens to pass the verifier is not
    a solve: the solver did not claim one."""
    stopped = RunRecord("p", "a", 0, "Maximum_Iterations_Exceeded", converged=False,
                        verified=True, solve_cpu_s=1.0, iterations=300)  # fmt: skip
    _, _, table = cost_table([stopped, run("p", "b", 5.0)], "solve_cpu_s")
    assert table[0, 0] == np.inf and table[0, 1] == 5.0


def test_repeats_use_the_median_and_need_every_repeat_verified():
    """Three repeats give the median time; one unverified repeat makes the pair unsolved."""
    records = [run("p", "a", t, repeat=i) for i, t in enumerate((3.0, 1.0, 2.0))]
    records += [run("p", "b", 1.0, repeat=0), run("p", "b", 1.0, verified=False, repeat=1)]
    _, _, table = cost_table(records, "solve_cpu_s")
    assert table[0, 0] == 2.0 and table[0, 1] == np.inf


def test_a_problem_nobody_solves_counts_against_everyone():
    """A problem with no verified run has ratio inf for every solver."""
    _, _, table = cost_table([run("p", "a", 1.0, verified=False)], "iterations")
    assert performance_ratios(table)[0, 0] == np.inf


def test_unknown_metric_is_refused():
    """Only solve time and iterations are profiled."""
    with pytest.raises(ValueError):
        cost_table(RECORDS, "objective")


def test_plot_writes_a_png(tmp_path):
    """profiles.png is written (headless) and is a PNG."""
    path = plot_profiles(RECORDS, tmp_path / "profiles.png", machine="test machine")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
