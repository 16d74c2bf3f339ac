"""A solver-comparison sweep on Dask: problems × configurations × repeats, streamed to files.

Every run is one task (:func:`hexopt.comparison.run_task.run_task`) on a ``dask.distributed``
cluster: a :class:`distributed.LocalCluster` of ``n_workers`` single-threaded worker processes
by default, or the scheduler at ``scheduler`` (``tcp://HOST:PORT``; its workers need only
hexopt installed, and see the problem files or get their text). Results come back to this
client as runs finish; the client alone writes files: ``results.csv`` (a row per finished run,
so a rerun with the same ``out`` resumes, skipping recorded runs), the trajectories under
``runs/``, then ``profiles.png`` and ``summary.md`` over every recorded run.

A worker that dies mid-run costs only that run: the task is submitted once more and, if its
second worker dies too, recorded as ``lost``. On the local cluster Dask's own rescheduling is
switched off (``allowed-failures = 0``) so that this client-side retry is the only one, and
tasks wait on the scheduler rather than queue on workers (``worker-saturation = 1``), so a dead
worker takes no queued runs with it. An existing cluster keeps its own settings (its scheduler
may reschedule a task itself before this client sees the failure).
"""

from __future__ import annotations

import math
import socket
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hexopt.comparison.configurations import SolverConfiguration
from hexopt.comparison.records import RunRecord
from hexopt.comparison.results_csv import ResultsFile
from hexopt.comparison.run_task import SolverTask, TaskOutcome, run_task
from hexopt.errors import ConfigError
from hexopt.io.atomic import ensure_output_dir, write_atomic

RUNS_FOLDER = "runs"
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 0,
    "distributed.scheduler.worker-saturation": 1.0,
}


@dataclass(frozen=True)
class SweepOptions:
    """What to sweep and where.

    Attributes:
        problems: Problem files.
        configurations: Solver configurations.
        out: Output folder.
        repeats: Runs of each problem × configuration (>= 1).
        cpu_limit_s: CPU-time limit of one run's solver process [s] (> 0; a configuration may
            have a lower one): the limit that is fair on a shared machine.
        timeout_s: Wall-time limit of one run's solver process [s] (> 0): a generous backstop
            for a process that waits without computing.
        scheduler: Address of an existing Dask scheduler (None: a local cluster).
        n_workers: Worker processes of the local cluster (>= 1).
    """

    problems: tuple[Path, ...]
    configurations: tuple[SolverConfiguration, ...]
    out: Path
    repeats: int = 1
    cpu_limit_s: float = 600.0
    timeout_s: float = 3600.0
    scheduler: str | None = None
    n_workers: int = 2
    machine: str = field(default_factory=socket.gethostname)

    def __post_init__(self) -> None:
        if not self.problems:
            raise ConfigError("--problems", None, "no problem file to run")
        if not self.configurations:
            raise ConfigError("--solvers", None, "no solver configuration to run")
        if self.repeats < 1:
            raise ConfigError("--repeats", self.repeats, "must be >= 1")
        if not (self.timeout_s > 0 and math.isfinite(self.timeout_s)):
            raise ConfigError("--timeout", self.timeout_s, "must be a positive number of seconds")
        if not (self.cpu_limit_s > 0 and math.isfinite(self.cpu_limit_s)):
            raise ConfigError(
                "--cpu-limit", self.cpu_limit_s, "must be a positive number of seconds"
            )
        if self.n_workers < 1:
            raise ConfigError("--workers", self.n_workers, "must be >= 1")
        names = [p.stem for p in self.problems]
        if len(set(names)) != len(names):
            raise ConfigError("--problems", names, "two problem files have the same name")

    def tasks(self) -> list[SolverTask]:
        """Every run, problem-major."""
        return [
            SolverTask(
                p.stem, str(p.resolve()), p.read_text(), c, r, self.timeout_s, self.cpu_limit_s
            )
            for p in self.problems
            for c in self.configurations
            for r in range(self.repeats)
        ]


@contextmanager
def dask_client(scheduler: str | None, n_workers: int) -> Iterator[Any]:
    """A client of the scheduler at ``scheduler``, or of a new local cluster."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        with LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, Client(cluster) as client:  # fmt: skip
            yield client


@dataclass
class _Stream:
    """The client's side of a sweep: writes each finished run."""

    results: ResultsFile
    runs: Path
    on_record: Callable[[RunRecord], None]

    def keep(self, outcome: TaskOutcome) -> None:
        record = outcome.record
        if outcome.trajectory is not None and record.trajectory:
            data = outcome.trajectory
            write_atomic(self.runs / record.trajectory, lambda path: path.write_bytes(data))
        self.results.append(record)
        self.on_record(record)


def run_tasks(
    client: Any, tasks: list[SolverTask], stream: _Stream, function: Callable[..., Any] = run_task
) -> None:
    """Submit ``tasks``, write each outcome as it arrives, retry a killed worker's task once."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    attempts: dict[Any, tuple[SolverTask, int]] = {}
    for task in tasks:
        attempts[client.submit(function, task, pure=False)] = (task, 0)
    queue = as_completed(list(attempts))
    try:
        for future in queue:
            task, attempt = attempts.pop(future)
            try:
                outcome = future.result()
            except KilledWorker as error:
                if attempt == 0:
                    retry = client.submit(function, task, pure=False)
                    attempts[retry] = (task, 1)
                    queue.add(retry)
                    continue
                outcome = TaskOutcome(task.record("lost", note=f"two workers died: {error}"), None)
            except Exception as error:  # noqa: BLE001 - a task's own error becomes its record
                note = f"{type(error).__name__}: {error}"[:400]
                outcome = TaskOutcome(task.record("error", note=note), None)
            stream.keep(outcome)
    finally:
        client.cancel(list(attempts))


def run_sweep(
    options: SweepOptions,
    *,
    progress: bool = True,
    echo: Callable[[str], None] = print,
    function: Callable[..., Any] = run_task,
) -> list[RunRecord]:
    """Run the sweep, write its files, return every recorded run (earlier ones included).

    ``function`` is the task function (``run_task``; tests pass a wrapper around it).

    Raises:
        OutputError: ``options.out`` cannot be written.
        InputFileError: an existing ``results.csv`` has other columns.
    """
    from hexopt.comparison.profiles import plot_profiles
    from hexopt.comparison.summary import write_summary
    from hexopt.progress import progress_bar

    out = ensure_output_dir(options.out)
    runs = ensure_output_dir(out / RUNS_FOLDER)
    results = ResultsFile(out / "results.csv")
    todo = [t for t in options.tasks() if t.key not in results.done]
    echo(f"{len(todo)} runs to do ({len(results.records)} already in {out / 'results.csv'})")
    if todo:
        with progress_bar(total=len(todo), desc="runs", unit="run", disable=not progress) as bar:

            def on_record(record: RunRecord) -> None:
                bar.update(1)
                verdict = "verified" if record.verified else "NOT verified"
                bar.write(f"{record.problem} / {record.solver}: {record.status}, {verdict}")

            stream = _Stream(results, runs, on_record)
            with dask_client(options.scheduler, options.n_workers) as client:
                run_tasks(client, todo, stream, function)
    names = [c.name for c in options.configurations]
    problems = [p.stem for p in options.problems]
    records = [r for r in results.records if r.solver in names and r.problem in problems]
    from hexopt.benchmarking import machine_facts

    facts = machine_facts()
    machine = f"{options.machine} ({facts['nproc']} × {facts['cpu']})"
    plot_profiles(records, out / "profiles.png", machine=machine)
    write_summary(records, options, out / "summary.md")
    return records
