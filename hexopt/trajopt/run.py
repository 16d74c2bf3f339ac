"""Optimise, write, verify the written file, and report: the steps behind ``hexopt optimize``.

The trajectory is first written under a temporary name, verified FROM THAT FILE, then renamed:
``trajectory.npz`` only if the solver converged and every check passed, otherwise
``trajectory.FAILED.npz`` (kept for diagnosis). ``report.json`` always records the solver
status, iterations, stage times, objective, violations and every verification check.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from hexopt.footsteps.plan import FootstepPlan
from hexopt.io.atomic import check_output_dir, ensure_output_dir, write_json_atomic
from hexopt.io.trajectory_file import write_trajectory
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.optimize import TrajoptResult, optimize_plan
from hexopt.trajopt.options import TrajoptOptions
from hexopt.verify import VerificationReport, verify_trajectory
from hexopt.verify.provenance import stamp

SUCCESS_NAME = "trajectory.npz"
FAILED_NAME = "trajectory.FAILED.npz"


@dataclass(frozen=True)
class OptimizeOutcome:
    """What :func:`optimize_to_files` produced.

    Attributes:
        result: The optimiser's result.
        verification: The checks of the written file.
        trajectory_path: ``trajectory.npz`` (success) or ``trajectory.FAILED.npz``.
        report_path: ``report.json``.
        passed: Converged and every check passed.

    """

    result: TrajoptResult
    verification: VerificationReport
    trajectory_path: Path
    report_path: Path
    passed: bool


def build_report(
    result: TrajoptResult, verification: VerificationReport, trajectory_path: Path
) -> dict[str, Any]:
    """Assemble the ``report.json`` content."""
    return {
        "passed": bool(result.converged and verification.passed),
        "trajectory": trajectory_path.name,
        "solver": result.to_dict(),
        "times": {**result.times, **{f"verify_{k}": v for k, v in verification.times.items()}},
        "verification": verification.to_dict(),
    }


def optimize_to_files(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Any,
    options: TrajoptOptions,
    out_dir: str | Path,
    *,
    twin: Any = None,
) -> OptimizeOutcome:
    """Optimise ``plan``, write the trajectory, verify the written file, write ``report.json``.

    Raises:
        OutputError: ``out_dir`` cannot be written.

    """
    check_output_dir(out_dir)  # before the solve, creating nothing (Ctrl-C leaves no folder)
    result = optimize_plan(plan, terrain, robot, options, twin=twin)
    folder = ensure_output_dir(out_dir)
    trajectory = stamp(result.trajectory, robot, None)  # the robot's content hash
    staged = write_trajectory(folder / ".trajectory.unverified.npz", trajectory)
    try:
        start = time.perf_counter()
        verification = verify_trajectory(staged, robot=robot, settings=options)
        result.times["verify"] = time.perf_counter() - start
        passed = result.converged and verification.passed
        target = folder / (SUCCESS_NAME if passed else FAILED_NAME)
        stale = folder / (FAILED_NAME if passed else SUCCESS_NAME)
        if stale.exists():
            stale.unlink()
        os.replace(staged, target)
    finally:
        if staged.exists():
            staged.unlink()
    verification = replace(verification, source=str(target))
    report = build_report(result, verification, target)
    report_path = write_json_atomic(folder / "report.json", report)
    return OptimizeOutcome(result, verification, target, report_path, passed)
