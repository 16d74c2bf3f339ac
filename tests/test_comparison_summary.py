"""Tests of hexopt.comparison.summary: the machine, the counts and every run are in summary.md."""

from __future__ import annotations

from pathlib import Path

from hexopt.comparison.configurations import select_configurations
from hexopt.comparison.records import RunRecord
from hexopt.comparison.summary import counts_table, plan_consistency, write_summary
from hexopt.comparison.sweep import SweepOptions


def rec(solver, verified, plan_id="p1", status="converged", note=""):
    return RunRecord("flat", solver, 0, status, converged=verified, verified=verified,
                     solve_cpu_s=2.0, solve_s=5.0, iterations=5, plan_id=plan_id,
                     note=note)  # fmt: skip


def test_counts_count_only_verified_runs_as_solved():
    """A converged-but-unverified run is counted as converged, not as a solved problem."""
    records = [rec("a", True), RunRecord("flat", "b", 0, "converged", converged=True)]
    table = counts_table(records)
    assert "| a | 1 | 1 | 1 | 1 / 1 | 2.00 | 0 |" in table
    assert "| b | 1 | 1 | 0 | 0 / 1 |  | 0 |" in table


def test_different_plans_within_a_problem_are_flagged():
    """If two configurations of one problem solved different footstep plans, the summary says so."""
    assert "same footstep plan" in plan_consistency([rec("a", True), rec("b", True)])
    assert "Different" in plan_consistency([rec("a", True), rec("b", True, plan_id="p2")])


def test_summary_names_the_machine_and_lists_every_run(tmp_path):
    """summary.md names the machine (nproc, CPU), the cluster, and has one row per run."""
    options = SweepOptions(
        problems=(Path("flat.toml"),), configurations=select_configurations("ipopt-amd"),
        out=tmp_path, machine="testbox",
    )  # fmt: skip
    records = [rec("ipopt-amd", True), rec("fatrop", False, status="timeout", note="a | b")]
    text = write_summary(records, options, tmp_path / "summary.md").read_text()
    assert "testbox" in text and " × " in text and "local Dask cluster, 2 worker" in text
    assert text.count("| flat | ") == 2 and "a / b" in text
