"""hexopt: whole-body reference trajectories for legged robots on rough terrain.

The front door (:mod:`hexopt.api`)::

    import hexopt

    result = hexopt.plan("problems/flat.toml")        # in memory: writes nothing
    result.write("out/flat")                           # what `hexopt plan` writes
    report = hexopt.verify_trajectory(hexopt.load_trajectory("out/flat/trajectory.npz"))

The pipeline, one package per stage: :mod:`hexopt.terrain` (height maps), :mod:`hexopt.features`
(terrain templates), :mod:`hexopt.learning` (foothold cost models), :mod:`hexopt.robot` (URDF →
Pinocchio → CasADi twin), :mod:`hexopt.gait`, :mod:`hexopt.footsteps` (discrete search),
:mod:`hexopt.trajopt` (the NLP), :mod:`hexopt.verify` (independent Pinocchio/OSQP checks),
:mod:`hexopt.sim` (MuJoCo replay), :mod:`hexopt.pipeline` (the stages in sequence),
:mod:`hexopt.io` (file formats) and :mod:`hexopt.viz` (plots).

The API's names are imported on first use (:pep:`562`): ``import hexopt`` stays light, so the
``hexopt`` command starts without loading Pinocchio and CasADi.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from hexopt.errors import (
    ConfigError,
    HexoptError,
    InputFileError,
    ModelMismatchError,
    NotConvergedError,
    OutOfMapError,
    OutputError,
    PlanningError,
    ProblemFileError,
    RobotModelError,
    SimulationFailedError,
    SolverNotFoundError,
    TerrainError,
    UnknownRobotError,
    UnknownTerrainError,
    VerificationError,
)

if TYPE_CHECKING:  # the names below, for type checkers and IDEs
    from hexopt.api import HeightMap as HeightMap
    from hexopt.api import PlanResult as PlanResult
    from hexopt.api import Problem as Problem
    from hexopt.api import Robot as Robot
    from hexopt.api import Trajectory as Trajectory
    from hexopt.api import TrajectoryOutcome as TrajectoryOutcome
    from hexopt.api import VerificationReport as VerificationReport
    from hexopt.api import WrittenRun as WrittenRun
    from hexopt.api import load_problem as load_problem
    from hexopt.api import load_robot as load_robot
    from hexopt.api import load_terrain as load_terrain
    from hexopt.api import load_trajectory as load_trajectory
    from hexopt.api import optimize_and_verify as optimize_and_verify
    from hexopt.api import plan as plan
    from hexopt.api import verify_trajectory as verify_trajectory

__version__ = "0.1.0"

#: The names :mod:`hexopt.api` exports, loaded on first use.
_API = (
    "HeightMap",
    "PlanResult",
    "Problem",
    "Robot",
    "Trajectory",
    "TrajectoryOutcome",
    "VerificationReport",
    "WrittenRun",
    "load_problem",
    "load_robot",
    "load_terrain",
    "load_trajectory",
    "optimize_and_verify",
    "plan",
    "verify_trajectory",
)

__all__ = [
    *_API,
    "ConfigError",
    "HexoptError",
    "InputFileError",
    "ModelMismatchError",
    "NotConvergedError",
    "OutOfMapError",
    "OutputError",
    "PlanningError",
    "ProblemFileError",
    "RobotModelError",
    "SimulationFailedError",
    "SolverNotFoundError",
    "TerrainError",
    "UnknownRobotError",
    "UnknownTerrainError",
    "VerificationError",
    "__version__",
]


def __getattr__(name: str) -> Any:
    """Import the API's names on first use (``hexopt.plan`` loads :mod:`hexopt.api`)."""
    if name in _API:
        value = getattr(importlib.import_module("hexopt.api"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'hexopt' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
