"""What ties a trajectory file to its robot and its problem: content hashes, checked on reading.

A trajectory records (``Trajectory.provenance``) the SHA-256 of its robot description (URDF,
``robot.toml``, SRDF) and the path and SHA-256 of the problem file it was made for.
:func:`trusted_limits` decides which physical parameters a verification uses:

1. limits given by the caller (the run that just solved the problem, with its options);
2. else a problem file given by the caller;
3. else the problem file the trajectory names, if it exists and its hash matches;
4. else the robot's own values and hexopt's defaults, saying that the file is not tied to a
   problem.

The file's own claims are then reconciled with them (:func:`hexopt.verify.physics.reconcile`).
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.io.problem_file import read_problem_toml
from hexopt.io.trajectory_file import Trajectory
from hexopt.verify.physics import PhysicsLimits

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def file_sha256(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def robot_sha256(robot: Robot) -> str:
    """SHA-256 (hex) over the robot's description files: URDF, ``robot.toml``, SRDF."""
    description = robot.description
    digest = hashlib.sha256()
    for path in (description.urdf, description.source, description.srdf):
        digest.update(b"\0" if path is None else Path(path).read_bytes())
    return digest.hexdigest()


def stamp(trajectory: Trajectory, robot: Robot, problem_file: str | Path | None) -> Trajectory:
    """Return ``trajectory`` with the hashes of its robot and problem file recorded."""
    provenance = {"robot_sha256": robot_sha256(robot)}
    if problem_file is not None and Path(problem_file).is_file():
        provenance |= {
            "problem": str(Path(problem_file).resolve()),
            "problem_sha256": file_sha256(problem_file),
        }
    return replace(trajectory, provenance=provenance)


def problem_settings(path: str | Path) -> dict[str, Any]:
    """The ``[trajopt]`` table of a problem file (read as TOML, not through the optimiser).

    Raises:
        ProblemFileError: the file is missing or not valid TOML.

    """
    table = read_problem_toml(path).get("trajopt", {})
    return table if isinstance(table, dict) else {}


def robot_notes(trajectory: Trajectory, robot: Robot) -> list[str]:
    """Whether the robot's description is the one the file was made with."""
    recorded = trajectory.provenance.get("robot_sha256")
    if not recorded:
        return ["the file records no robot hash: verified with the robot's current description"]
    if recorded != robot_sha256(robot):
        return [
            "the robot description changed since the file was written (hash differs): "
            "verified with the current description's values"
        ]
    return []


def trusted_limits(
    trajectory: Trajectory,
    robot: Robot,
    *,
    settings: Any = None,
    problem: str | Path | None = None,
) -> tuple[PhysicsLimits, str]:
    """The physical parameters from the robot and the problem, and where they came from.

    Args:
        trajectory: The trajectory (only its recorded provenance is read).
        robot: The loaded robot (friction coefficient).
        settings: The ``[trajopt]`` settings of the run that made the trajectory (an options
            object or a dict), given by the caller.
        problem: A problem file whose ``[trajopt]`` table gives the settings.

    Returns:
        ``(limits, source)``: ``source`` says in words where the limits came from.

    Raises:
        ProblemFileError: ``problem`` is missing or not TOML.
        ConfigError: a setting is out of range.

    """
    if settings is not None:
        return PhysicsLimits.from_settings(robot.mu, settings), "the run's own settings"
    if problem is not None:
        table = problem_settings(problem)
        return PhysicsLimits.from_settings(robot.mu, table), f"problem file {problem}"
    recorded = trajectory.provenance.get("problem")
    if recorded:
        path = Path(recorded)
        if path.is_file() and file_sha256(path) == trajectory.provenance.get("problem_sha256"):
            table = problem_settings(path)
            return (
                PhysicsLimits.from_settings(robot.mu, table),
                f"problem file {path} (content hash matches the file's record)",
            )
        why = "is missing" if not path.is_file() else "has changed (hash differs)"
        return (
            PhysicsLimits.from_settings(robot.mu),
            f"the robot's own values and hexopt's defaults: the file's problem {path} {why}",
        )
    return (
        PhysicsLimits.from_settings(robot.mu),
        "the robot's own values and hexopt's defaults: the file is not tied to a problem "
        "(pass --problem to verify against one)",
    )
