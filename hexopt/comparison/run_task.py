"""Run one comparison task on a (Dask) worker: solver process, CPU and wall limits, verdict.

:func:`run_task` starts :mod:`hexopt.comparison.solver_process` in a new process group (the
peers' interpreter for peer configurations) with a CPU-time limit (``RLIMIT_CPU``: the kernel
stops the process once it has used that much CPU, however long a shared machine makes it wait)
and a wall-time limit (the whole group is killed when it passes, for a process that hangs
without computing). It measures the process's own CPU time (``wait4``), then verifies the
trajectory file the process wrote with :func:`hexopt.verify.verify_trajectory` — in this
process, with this environment's Pinocchio, whatever environment solved. It returns the record
and the trajectory file's bytes: the worker writes nothing the client keeps (its scratch
folder is deleted), the client writes every result file.

The solver process runs its numerical libraries single-threaded (``OMP_NUM_THREADS=1`` and the
BLAS equivalents), as the worker it runs on has one thread: its CPU time is its work.
"""

from __future__ import annotations

import json
import math
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from hexopt.comparison.configurations import SolverConfiguration
from hexopt.comparison.records import RunRecord
from hexopt.comparison.solver_progress import read_progress

STDERR_TAIL = 400  # characters of a crashed solver's stderr kept in the record's note
POLL_S = 0.2  # how often the solver process is checked
CPU_GRACE_S = 5.0  # hard CPU limit (SIGKILL) this long after the soft one (SIGXCPU)
SINGLE_THREADED = {
    name: "1"
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                 "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")
}  # fmt: skip


@dataclass(frozen=True)
class SolverTask:
    """One run to do.

    Attributes:
        problem: Problem name; problem_path: its file; problem_text: its content (used when
            the worker does not see ``problem_path``).
        configuration: The solver configuration; repeat: repeat index.
        timeout_s: Wall-time limit of the solver process [s].
        cpu_limit_s: CPU-time limit of the whole solver process [s] (a configuration's own
            :attr:`~SolverConfiguration.cpu_limit_s` limits its solve further).
    """

    problem: str
    problem_path: str
    problem_text: str
    configuration: SolverConfiguration
    repeat: int
    timeout_s: float
    cpu_limit_s: float = math.inf

    @property
    def key(self) -> tuple[str, str, int]:
        """``(problem, solver, repeat)``."""
        return (self.problem, self.configuration.name, self.repeat)

    def record(self, status: str, **facts: object) -> RunRecord:
        """A record of this task with ``status`` and ``facts``."""
        return RunRecord(self.problem, self.configuration.name, self.repeat, status, **facts)  # type: ignore[arg-type]


@dataclass(frozen=True)
class TaskOutcome:
    """A finished task: its record and the trajectory file's bytes (None if none)."""

    record: RunRecord
    trajectory: bytes | None


def _interpreter(configuration: SolverConfiguration) -> tuple[str | None, str]:
    if configuration.kind != "peer":
        return sys.executable, ""
    from hexopt.comparison.peer_environment import find_peer_environment

    found = find_peer_environment()
    return found.python, found.reason


@dataclass(frozen=True)
class ProcessEnd:
    """How a solver process ended.

    Attributes:
        code: Exit status (negative: killed by that signal; None: killed at the wall limit).
        cpu_s: Its CPU time, user + system [s] (NaN if unknown).
        wall_s: Its wall time [s].
        stderr: The end of its standard error.
    """

    code: int | None
    cpu_s: float
    wall_s: float
    stderr: str

    def over_cpu_limit(self, stop_s: float) -> bool:
        """Whether the kernel stopped it at its CPU-time limit (``stop_s`` of CPU time)."""
        if self.code == -signal.SIGXCPU:
            return True
        return self.code == -signal.SIGKILL and self.cpu_s >= stop_s - 0.5


def _limit_cpu(limit_s: float) -> None:
    """In the child, before exec: stop at ``limit_s`` of CPU time; no core file.

    The kernel sends SIGXCPU at ``limit_s``, SIGKILL :data:`CPU_GRACE_S` later.
    """
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    if math.isfinite(limit_s):
        soft = max(1, math.ceil(limit_s))
        resource.setrlimit(resource.RLIMIT_CPU, (soft, soft + math.ceil(CPU_GRACE_S)))


def _run_process(
    command: list[str], folder: Path, timeout_s: float, cpu_limit_s: float
) -> ProcessEnd:
    """Run ``command`` in its own process group under both limits.

    The group is killed at the wall-time limit; the process is reaped with ``wait4`` for its
    CPU time.
    """
    started = time.perf_counter()
    environment = os.environ | SINGLE_THREADED
    code: int | None = None
    cpu_s = math.nan
    with (folder / "stderr.txt").open("w") as err, (folder / "stdout.txt").open("w") as out:
        process = subprocess.Popen(
            command, stdout=out, stderr=err, start_new_session=True, env=environment,
            preexec_fn=lambda: _limit_cpu(cpu_limit_s),
        )  # fmt: skip
        try:
            while True:
                pid, status, usage = os.wait4(process.pid, os.WNOHANG)
                if pid:
                    process.returncode = code = os.waitstatus_to_exitcode(status)
                    cpu_s = usage.ru_utime + usage.ru_stime
                    break
                if time.perf_counter() - started > timeout_s:
                    break
                time.sleep(POLL_S)
        finally:
            if code is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
    wall_s = time.perf_counter() - started
    return ProcessEnd(code, cpu_s, wall_s, (folder / "stderr.txt").read_text()[-STDERR_TAIL:])


def _verify(task: SolverTask, facts: dict, path: Path, end: ProcessEnd) -> TaskOutcome:
    from hexopt.robot import load_robot
    from hexopt.verify import verify_trajectory

    report = verify_trajectory(path, robot=load_robot(facts["robot"]))
    converged = bool(facts["converged"])
    function_s = facts.get("function_s")
    solve_s = float(facts["solve_s"])
    verified = report.passed
    name = f"{task.problem}__{task.configuration.name}__r{task.repeat}"
    name += ".npz" if converged and verified else ".rejected.npz"
    record = task.record(
        "converged" if converged else str(facts["status"]),
        converged=converged,
        verified=verified,
        solve_s=solve_s,
        solve_cpu_s=float(facts["solve_cpu_s"]),
        cpu_s=end.cpu_s,
        build_s=float(facts["build_s"]),
        iterations=int(facts["iterations"]),
        objective=float(facts["objective"]),
        max_violation=float(facts["max_violation"]),
        function_s=math.nan if function_s is None else float(function_s),
        solver_s=math.nan if function_s is None else solve_s - float(function_s),
        failed_checks=";".join(c.name for c in report.failed),
        plan_id=str(facts["plan_id"]),
        trajectory=name,
        note="" if converged else f"solver status: {facts['status']}",
    )
    return TaskOutcome(record, path.read_bytes())


def _stopped(task: SolverTask, end: ProcessEnd, folder: Path) -> TaskOutcome:
    """The record of a solver process stopped at a limit or crashed (no trajectory)."""
    progress = read_progress(folder)
    reached = f"while {progress.get('stage', 'starting')}"
    done = progress.get("iterations")
    if done == 0:
        reached += ", before its first iteration ended"
    elif done is not None:
        reached += f", after at least {done} iterations"
    facts: dict[str, object] = {"cpu_s": end.cpu_s, "plan_id": str(progress.get("plan_id", ""))}
    facts["iterations"] = int(progress.get("iterations", -1))
    stop_s = progress.get("cpu_stop_s") or task.cpu_limit_s
    own = task.configuration.cpu_limit_s
    if end.code is None:
        status = "timeout"
        note = f"killed at the wall-time limit of {task.timeout_s:g} s {reached}"
    elif end.over_cpu_limit(stop_s):
        status = "cpu_limit"
        which = (
            f"its CPU-time limit of {own:g} s for the solve"
            if own is not None and own < task.cpu_limit_s
            else f"the CPU-time limit of {task.cpu_limit_s:g} s"
        )
        note = f"stopped at {which} ({end.cpu_s:.0f} s CPU, {end.wall_s:.0f} s wall) {reached}"
    else:
        status = "crashed"
        last = " | ".join(end.stderr.strip().splitlines()[-3:])
        note = f"solver process exited with status {end.code} {reached}: {last}"
    return TaskOutcome(task.record(status, note=note, **facts), None)  # type: ignore[arg-type]


def run_task(task: SolverTask) -> TaskOutcome:
    """Run ``task`` to its record (never raises for a solver's failure, crash or limit)."""
    started = time.perf_counter()
    worker = socket.gethostname()
    try:
        from distributed import get_worker

        worker = get_worker().address
    except (ImportError, ValueError):
        pass
    if task.configuration.unavailable:
        outcome = TaskOutcome(task.record("unavailable", note=task.configuration.unavailable), None)
        return replace(outcome, record=replace(outcome.record, worker=worker))
    python, reason = _interpreter(task.configuration)
    if python is None:
        return TaskOutcome(task.record("unavailable", note=reason, worker=worker), None)
    with tempfile.TemporaryDirectory(prefix="hexopt-run-") as scratch:
        folder = Path(scratch)
        problem_path = Path(task.problem_path)
        if not problem_path.is_file():
            problem_path = folder / f"{task.problem}.toml"
            problem_path.write_text(task.problem_text)
        spec = {"problem": str(problem_path), "configuration": asdict(task.configuration)}
        (folder / "spec.json").write_text(json.dumps(spec))
        command = [python, "-m", "hexopt.comparison.solver_process", str(folder / "spec.json"),
                   str(folder)]  # fmt: skip
        end = _run_process(command, folder, task.timeout_s, task.cpu_limit_s)
        facts_path = folder / "facts.json"
        if end.code != 0 or not facts_path.is_file():
            outcome = _stopped(task, end, folder)
        elif "refused" in (facts := json.loads(facts_path.read_text())):
            record = task.record("refused", note=facts["refused"][:STDERR_TAIL], cpu_s=end.cpu_s,
                                 plan_id=str(facts["plan_id"]))  # fmt: skip
            outcome = TaskOutcome(record, None)
        else:
            outcome = _verify(task, facts, folder / "trajectory.npz", end)
    record = replace(outcome.record, worker=worker, wall_s=time.perf_counter() - started)
    return replace(outcome, record=record)
