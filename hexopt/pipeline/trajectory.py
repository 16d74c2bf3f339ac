"""Optimise → verify → write: the one path from a footstep plan to a trusted trajectory file.

``hexopt optimize`` and ``hexopt plan`` (and :func:`hexopt.plan`) all take it:

1. :func:`optimize_and_verify` solves the NLP (:func:`hexopt.trajopt.optimize.optimize_plan`),
   stamps the trajectory with its robot's and problem's hashes, encodes it into the exact bytes
   of its ``.npz`` file, reads those bytes back with the file reader's checks and verifies
   THAT (:func:`hexopt.verify.verify_trajectory`) — all in memory, writing nothing;
2. :meth:`TrajectoryOutcome.write` writes those same bytes, atomically, as ``trajectory.npz``
   when the solver converged and every check passed, else as ``trajectory.rejected.npz``
   (never named as a success; kept for diagnosis), removing the other name's stale file.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.io.atomic import (
    check_output_dir,
    ensure_output_dir,
    write_bytes_atomic,
    write_json_atomic,
)
from hexopt.io.trajectory_file import Trajectory, decode_trajectory, encode_trajectory
from hexopt.pipeline.clock import StageClock
from hexopt.pipeline.report import run_report, trajectory_summary
from hexopt.verify.provenance import stamp
from hexopt.verify.verify import verify_trajectory

if TYPE_CHECKING:
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.robot.robot import Robot
    from hexopt.terrain.heightmap import HeightMap
    from hexopt.trajopt.optimize import TrajoptResult
    from hexopt.trajopt.options import TrajoptOptions
    from hexopt.verify.report import VerificationReport

ACCEPTED_NAME = "trajectory.npz"
REJECTED_NAME = "trajectory.rejected.npz"


@dataclass(frozen=True)
class TrajectoryOutcome:
    """A solved and verified trajectory, in memory.

    Attributes:
        result: The optimiser's result (status, iterations, times [s], violations).
        trajectory: The trajectory as its file holds it (stamped, read back from its bytes).
        verification: The checks of :attr:`trajectory`.
        file_bytes: The exact bytes of its ``.npz`` file (what :meth:`write` writes).
        verify_seconds: Wall time of the verification [s].

    """

    result: TrajoptResult
    trajectory: Trajectory
    verification: VerificationReport
    file_bytes: bytes
    verify_seconds: float

    @property
    def converged(self) -> bool:
        """The NLP converged."""
        return bool(self.result.converged)

    @property
    def verified(self) -> bool:
        """Every verification check passed."""
        return bool(self.verification.passed)

    @property
    def passed(self) -> bool:
        """Converged and verified: the only outcome written as ``trajectory.npz``."""
        return self.converged and self.verified

    @property
    def file_name(self) -> str:
        """``trajectory.npz`` when :attr:`passed`, else ``trajectory.rejected.npz``."""
        return ACCEPTED_NAME if self.passed else REJECTED_NAME

    def write(self, folder: str | Path) -> Path:
        """Write the trajectory file into the existing ``folder``; returns its path.

        The stale file of the other name (from an earlier run) is removed, so a folder never
        holds a success and a rejection side by side.

        Raises:
            OutputError: the folder does not exist or is not writable.

        """
        folder = Path(folder)
        target = write_bytes_atomic(folder / self.file_name, self.file_bytes)
        stale = folder / (REJECTED_NAME if self.passed else ACCEPTED_NAME)
        if stale.is_file():
            stale.unlink()
        return target


def optimize_and_verify(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Robot,
    options: TrajoptOptions,
    *,
    problem_file: str | Path | None = None,
    twin: Any = None,
    on_iteration: Callable[[int], None] | None = None,
    on_window: Callable[[str], None] | None = None,
    stage: Callable[[str], AbstractContextManager[dict[str, str]]] | None = None,
) -> TrajectoryOutcome:
    """Optimise ``plan``, then verify the trajectory from the bytes of its file.

    Args:
        plan: The footstep plan.
        terrain: The height map it was made on.
        robot: The loaded robot of the plan.
        options: The NLP options (also the physical limits the verification uses).
        problem_file: The problem file the run solves (its hash goes into the trajectory).
        twin: The robot's symbolic twin, if already built.
        on_iteration: Called with the iteration count after every solver iteration.
        on_window: With receding-horizon windows (``options.window_phases > 0``), called with
            one line per solved window (its convergence and iterations).
        stage: Times a named stage (``stage("trajectory NLP")``, ``stage("verification")``):
            a context manager yielding a dict whose ``"note"`` it fills (a run's clock);
            default: untimed.

    Raises:
        ConfigError, SolverNotFoundError: see :func:`hexopt.trajopt.optimize.optimize_plan`.

    """
    # Imported here: CasADi, which the pipeline's other users (hexopt footsteps) never need.
    from hexopt.trajopt.optimize import optimize_plan
    from hexopt.trajopt.receding import optimize_receding

    timed = stage or (lambda name: nullcontext({}))
    with timed("trajectory NLP") as note:
        if options.receding is None:
            result = optimize_plan(
                plan, terrain, robot, options, twin=twin, on_iteration=on_iteration
            )
        else:  # windows, stitched into one trajectory (verified as one below)
            show = on_window or (lambda line: None)
            result = optimize_receding(
                plan, terrain, robot, options, twin=twin, on_iteration=on_iteration,
                on_window=lambda report, n: show(report.line(n)),
            )  # fmt: skip
        note["note"] = f"{result.solver} {result.status}, {result.iterations} iterations"
        if options.receding is not None:
            note["note"] += f" in {len(getattr(result, 'windows', ()))} windows"
    with timed("verification") as note:
        outcome = verify_result(result, robot, options, problem_file=problem_file)
        failed = [check.name for check in outcome.verification.failed]
        note["note"] = f"FAILED: {', '.join(failed)}" if failed else "all checks passed"
    return outcome


def verify_result(
    result: TrajoptResult,
    robot: Robot,
    options: TrajoptOptions,
    *,
    problem_file: str | Path | None = None,
) -> TrajectoryOutcome:
    """Stamp, encode, read back and verify the trajectory of an optimiser's ``result``."""
    stamped = stamp(result.trajectory, robot, problem_file)  # robot and problem hashes
    data = encode_trajectory(stamped)
    trajectory = decode_trajectory(data, "<trajectory in memory>")
    start = time.perf_counter()
    verification = verify_trajectory(trajectory, robot=robot, settings=options)
    seconds = time.perf_counter() - start
    return TrajectoryOutcome(result, trajectory, verification, data, seconds)


@dataclass(frozen=True)
class WrittenTrajectory:
    """What :func:`optimize_to_folder` produced: the outcome and the two files written.

    Attributes:
        outcome: The trajectory and its verification.
        trajectory_path: ``trajectory.npz`` (passed) or ``trajectory.rejected.npz``.
        report_path: ``report.json`` (the format of ``hexopt plan``'s, without a problem).

    """

    outcome: TrajectoryOutcome
    trajectory_path: Path
    report_path: Path


def optimize_to_folder(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Robot,
    options: TrajoptOptions,
    out_dir: str | Path,
    *,
    twin: Any = None,
) -> WrittenTrajectory:
    """``hexopt optimize``: :func:`optimize_and_verify`, then write the file and ``report.json``.

    Raises:
        OutputError: ``out_dir`` cannot be written (checked before the solve, creating
            nothing, so an interrupted solve leaves no folder).

    """
    check_output_dir(out_dir)
    clock = StageClock(lambda line: None, total=2)
    outcome = optimize_and_verify(plan, terrain, robot, options, twin=twin, stage=clock.stage)
    folder = ensure_output_dir(out_dir)
    trajectory_path = outcome.write(folder)
    report = run_report(None, trajectory_summary(outcome), clock.stages, outcome)
    return WrittenTrajectory(
        outcome, trajectory_path, write_json_atomic(folder / "report.json", report)
    )
