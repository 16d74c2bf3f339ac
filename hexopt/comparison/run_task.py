"""Run one comparison task on a (Dask) worker: solver process, wall-time limit, verification.

:func:`run_task` starts :mod:`hexopt.comparison.solver_process` in a new process group (the
peers' interpreter for peer configurations), kills the whole group at the wall-time limit, then
verifies the trajectory file the process wrote with :func:`hexopt.verify.verify_trajectory` —
in this process, with this environment's Pinocchio, whatever environment solved. It returns
the record and the trajectory file's bytes: the worker writes nothing the client keeps (its
scratch folder is deleted), the client writes every result file.
"""

from __future__ import annotations

import json
import os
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

STDERR_TAIL = 400  # characters of a crashed solver's stderr kept in the record's note


@dataclass(frozen=True)
class SolverTask:
    """One run to do.

    Attributes:
        problem: Problem name; problem_path: its file; problem_text: its content (used when
            the worker does not see ``problem_path``).
        configuration: The solver configuration; repeat: repeat index.
        timeout_s: Wall-time limit of the solver process [s].
    """

    problem: str
    problem_path: str
    problem_text: str
    configuration: SolverConfiguration
    repeat: int
    timeout_s: float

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


def _run_process(command: list[str], folder: Path, timeout_s: float) -> tuple[int | None, str]:
    """Run ``command`` in its own process group; kill the group at ``timeout_s``."""
    with (folder / "stderr.txt").open("w") as err, (folder / "stdout.txt").open("w") as out:
        process = subprocess.Popen(command, stdout=out, stderr=err, start_new_session=True)
        try:
            code: int | None = process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            code = None
        except BaseException:
            os.killpg(process.pid, signal.SIGKILL)
            raise
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
    return code, (folder / "stderr.txt").read_text()[-STDERR_TAIL:]


def _verify(task: SolverTask, facts: dict, path: Path, started: float) -> TaskOutcome:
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
        build_s=float(facts["build_s"]),
        wall_s=time.perf_counter() - started,
        iterations=int(facts["iterations"]),
        objective=float(facts["objective"]),
        max_violation=float(facts["max_violation"]),
        function_s=float("nan") if function_s is None else float(function_s),
        solver_s=float("nan") if function_s is None else solve_s - float(function_s),
        failed_checks=";".join(c.name for c in report.failed),
        plan_id=str(facts["plan_id"]),
        trajectory=name,
        note="" if converged else f"solver status: {facts['status']}",
    )
    return TaskOutcome(record, path.read_bytes())


def run_task(task: SolverTask) -> TaskOutcome:
    """Run ``task`` to its record (never raises for a solver's failure, crash or timeout)."""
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
        code, stderr = _run_process(command, folder, task.timeout_s)
        wall = time.perf_counter() - started
        if code is None:
            note = f"killed at the wall-time limit of {task.timeout_s:g} s"
            return TaskOutcome(task.record("timeout", wall_s=wall, note=note, worker=worker), None)
        facts_path = folder / "facts.json"
        if code != 0 or not facts_path.is_file():
            last = " | ".join(stderr.strip().splitlines()[-3:])
            note = f"solver process exited with status {code}: {last}"
            return TaskOutcome(task.record("crashed", wall_s=wall, note=note, worker=worker), None)
        facts = json.loads(facts_path.read_text())
        outcome = _verify(task, facts, folder / "trajectory.npz", started)
    return replace(outcome, record=replace(outcome.record, worker=worker))
