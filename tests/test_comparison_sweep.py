"""Tests of hexopt.comparison.sweep on a real Dask LocalCluster with real solver processes.

All slow: each starts a cluster and solves (short walks, seconds each on an idle machine).
"""

from __future__ import annotations

import csv
import os
import signal
import threading
import time

import cloudpickle
import dask
import psutil
import pytest
from comparison_problems import short_flat_problem
from distributed import Client, LocalCluster

from hexopt.comparison.configurations import select_configurations
from hexopt.comparison.peer_environment import find_peer_environment
from hexopt.comparison.results_csv import read_results
from hexopt.comparison.run_task import SolverTask, run_task
from hexopt.comparison.sweep import LOCAL_CLUSTER_CONFIG, SweepOptions, run_sweep

pytestmark = pytest.mark.slow


def kill_own_worker(task: SolverTask) -> None:
    """A task that kills the worker process running it (SIGKILL, as a crash would)."""
    os.kill(os.getpid(), signal.SIGKILL)


cloudpickle.register_pickle_by_value(__import__(__name__))


def rows(path) -> list[dict]:
    with open(path) as handle:
        return list(csv.DictReader(handle))


def test_a_sweep_writes_every_file_and_a_rerun_resumes(tmp_path):
    """IPOPT, the Crocoddyl peer and sqpmethod/HPIPM on a 2-worker local cluster:
    every run is recorded with its CPU time, IPOPT's verified trajectory is under runs/, the peer
    either verifies or says why it could not run, HPIPM converges or says why not, and a second
    call with the same folder runs nothing again."""
    path = short_flat_problem(tmp_path)
    options = SweepOptions(
        problems=(path,),
        configurations=select_configurations("ipopt-amd,crocoddyl-boxfddp,sqpmethod-hpipm"),
        out=tmp_path / "out",
        timeout_s=300.0,
    )
    records = {r.solver: r for r in run_sweep(options, progress=False)}
    assert set(records) == {"ipopt-amd", "crocoddyl-boxfddp", "sqpmethod-hpipm"}
    ipopt = records["ipopt-amd"]
    assert ipopt.verified and (tmp_path / "out" / "runs" / ipopt.trajectory).is_file()
    peer = records["crocoddyl-boxfddp"]
    if find_peer_environment().python is None:
        assert peer.status == "unavailable" and "crocoddyl" in peer.note.lower()
    else:
        assert peer.converged and peer.verified, peer
        assert peer.plan_id == ipopt.plan_id  # the same footstep plan
    hpipm = records["sqpmethod-hpipm"]
    assert hpipm.status == "converged" or (hpipm.status != "crashed" and hpipm.note)
    assert ipopt.solve_cpu_s > 0 and ipopt.cpu_s > ipopt.solve_cpu_s
    for name in ("results.csv", "profiles.png", "summary.md"):
        assert (tmp_path / "out" / name).is_file()
    assert "## Every run" in (tmp_path / "out" / "summary.md").read_text()
    before = (tmp_path / "out" / "results.csv").read_text()
    again = run_sweep(options, progress=False)
    assert len(again) == 3 and (tmp_path / "out" / "results.csv").read_text() == before


def _solver_children(pid: int) -> list[psutil.Process]:
    try:
        return [
            c
            for c in psutil.Process(pid).children(recursive=True)
            if "hexopt.comparison.solver_process" in " ".join(c.cmdline())
        ]
    except psutil.NoSuchProcess:
        return []


def test_killing_a_worker_mid_run_loses_no_finished_result(tmp_path):
    """Three IPOPT runs on two workers; once one has finished, the worker process running
    another is SIGKILLed. The finished row is kept as it was, the killed run is retried (not
    lost), every run ends up recorded once, and the killed run's solver process does not
    outlive its worker."""
    path = short_flat_problem(tmp_path)
    out = tmp_path / "out"
    killed: dict = {}

    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, Client(cluster) as client:  # fmt: skip
            pids = client.run(os.getpid)

            def killer() -> None:
                deadline = time.time() + 600
                while time.time() < deadline:
                    done = read_results(out / "results.csv") if out.exists() else []
                    busy = {a: p for a, p in pids.items() if _solver_children(p)}
                    if done and busy:
                        address, pid = next(iter(busy.items()))
                        killed["children"] = _solver_children(pid)
                        killed["first"] = done[0]
                        killed["address"] = address
                        os.kill(pid, signal.SIGKILL)
                        return
                    time.sleep(0.2)

            thread = threading.Thread(target=killer, daemon=True)
            thread.start()
            options = SweepOptions(
                problems=(path,),
                configurations=select_configurations("ipopt-amd"),
                out=out,
                repeats=3,
                timeout_s=300.0,
                scheduler=cluster.scheduler_address,
            )
            records = run_sweep(options, progress=False)
            thread.join(timeout=5)
    assert "first" in killed, "no worker was killed: the test did not exercise a failure"
    assert sorted(r.repeat for r in records) == [0, 1, 2]
    final = read_results(out / "results.csv")
    assert final[0] == killed["first"]  # the row finished before the kill, unchanged
    assert sorted(r.repeat for r in final) == [0, 1, 2]
    assert all(r.status == "converged" and r.verified for r in records), records
    for child in killed["children"]:
        child.wait(timeout=10)  # raises if the orphaned solver process is still running
        assert not child.is_running()


def test_a_task_whose_worker_dies_twice_is_recorded_as_lost(tmp_path):
    """A run that kills every worker it lands on is retried once, then recorded as lost."""
    path = short_flat_problem(tmp_path)
    options = SweepOptions(
        problems=(path,),
        configurations=select_configurations("ipopt-amd"),
        out=tmp_path / "out",
        timeout_s=60.0,
    )
    records = run_sweep(options, progress=False, function=kill_own_worker)
    assert [(r.status, r.verified) for r in records] == [("lost", False)]
    assert "died" in records[0].note
    assert rows(tmp_path / "out" / "results.csv")[0]["status"] == "lost"


def test_run_task_is_the_default_task_function():
    """The sweep's tasks are run_task unless a test says otherwise."""
    assert run_sweep.__kwdefaults__["function"] is run_task
