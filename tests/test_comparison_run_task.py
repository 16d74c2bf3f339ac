"""Tests of hexopt.comparison.run_task and peer_environment: one run, its limits, its verdict."""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import pytest
from comparison_problems import short_flat_problem

from hexopt.comparison import peer_environment
from hexopt.comparison.configurations import SolverConfiguration, all_configurations
from hexopt.comparison.run_task import SolverTask, run_task


def task(
    path, name: str, timeout_s: float = 300.0, repeat: int = 0, cpu_limit_s: float = 600.0
) -> SolverTask:
    config = all_configurations()[name]
    return SolverTask(
        path.stem, str(path), path.read_text(), config, repeat, timeout_s, cpu_limit_s
    )


def test_a_run_over_its_wall_time_is_killed_and_recorded_as_timeout(tmp_path):
    """A 2 s limit stops the solver process (and its group) quickly; the record says timeout."""
    path = short_flat_problem(tmp_path)
    started = time.perf_counter()
    outcome = run_task(task(path, "ipopt-amd", timeout_s=2.0))
    assert time.perf_counter() - started < 30.0
    assert outcome.record.status == "timeout" and "2 s" in outcome.record.note
    assert not outcome.record.verified and outcome.trajectory is None


def test_a_run_over_its_cpu_time_is_stopped_and_says_how_far_it_got(tmp_path):
    """A 1 s CPU limit for the solve stops IPOPT with an L-BFGS Hessian on the short walk (about
    6 s of solve CPU for its 300 iterations): status cpu_limit, the CPU time used, the stage it
    was in (solving), the iterations done and the plan it was solving are recorded; no
    trajectory."""
    path = short_flat_problem(tmp_path)
    limited = replace(all_configurations()["ipopt-lbfgs"], cpu_limit_s=1.0)
    outcome = run_task(SolverTask(path.stem, str(path), path.read_text(), limited, 0, 300.0))
    r = outcome.record
    assert r.status == "cpu_limit" and "CPU-time limit of 1 s for the solve" in r.note, r
    assert r.cpu_s > 1.0 and r.plan_id and "while solving, after at least" in r.note
    assert 0 < r.iterations < 300
    assert not r.verified and outcome.trajectory is None


def test_the_sweep_cpu_limit_covers_the_whole_solver_process(tmp_path):
    """A 1 s CPU limit on the whole process stops it before or while it plans or builds."""
    path = short_flat_problem(tmp_path)
    r = run_task(task(path, "ipopt-amd", cpu_limit_s=1.0)).record
    assert r.status == "cpu_limit" and "the CPU-time limit of 1 s" in r.note, r
    assert 0.5 <= r.cpu_s < 10.0  # rusage's user + system time lags the kernel's limit check


def test_a_configuration_hexopt_cannot_run_is_recorded_with_its_reason(tmp_path):
    """An unavailable configuration is a record with status unavailable and the reason."""
    path = short_flat_problem(tmp_path)
    config = SolverConfiguration("nope", "casadi", {}, "", "no such back-end here")
    outcome = run_task(SolverTask("p", str(path), "", config, 0, 10.0))
    assert (outcome.record.status, outcome.record.note) == ("unavailable", "no such back-end here")


def test_a_missing_peer_environment_names_what_was_tried(monkeypatch, tmp_path):
    """With no interpreter that runs Crocoddyl, the reason lists the candidates and the fix."""
    bad = tmp_path / "python"
    bad.write_text("#!/bin/sh\necho 'no crocoddyl here' >&2\nexit 1\n")
    bad.chmod(0o755)
    monkeypatch.setattr(peer_environment, "candidates", lambda: [str(bad)])
    peer_environment.find_peer_environment.cache_clear()
    try:
        found = peer_environment.find_peer_environment()
        assert found.python is None
        assert str(bad) in found.reason and "no crocoddyl here" in found.reason
        assert "[peers]" in found.reason or "'.[peers]'" in found.reason
        path = short_flat_problem(tmp_path)
        outcome = run_task(task(path, "crocoddyl-boxfddp"))
        assert outcome.record.status == "unavailable" and str(bad) in outcome.record.note
    finally:
        peer_environment.find_peer_environment.cache_clear()


def test_the_peers_variable_is_tried_first(monkeypatch):
    """$HEXOPT_PEERS_PYTHON comes before the repository's .venv-peers and this interpreter."""
    monkeypatch.setenv(peer_environment.PEERS_PYTHON_VARIABLE, sys.executable)
    assert peer_environment.candidates()[0] == sys.executable


@pytest.mark.slow
def test_an_ipopt_run_converges_and_its_written_file_verifies(tmp_path):
    """IPOPT on the short flat walk: converged, verified, timings split, the file's bytes back."""
    path = short_flat_problem(tmp_path)
    outcome = run_task(task(path, "ipopt-amd"))
    r = outcome.record
    assert (r.status, r.converged, r.verified) == ("converged", True, True), r
    assert (
        r.iterations > 0
        and r.solve_s > 0
        and r.function_s + r.solver_s == pytest.approx(r.solve_s, rel=1e-6)
    )
    assert 0.0 < r.solve_cpu_s < r.cpu_s  # the solve is part of the process's CPU time
    assert r.plan_id and r.trajectory.endswith("__r0.npz")
    assert outcome.trajectory[:2] == b"PK"  # an .npz (zip) file
