"""Errors owned by hexopt.

Every error a user can cause derives from :class:`HexoptError`. Each carries the offending data
as attributes and a ``hint`` saying how to fix it. Errors carry no exit codes: the command line
(:mod:`hexopt.cli`) maps each type to one and prints ``message`` and ``hint`` on one line each,
without a traceback.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


class HexoptError(Exception):
    """Base class of all hexopt errors.

    Args:
        message: What went wrong, naming the offending input.
        hint: How to fix it (optional).
    """

    def __init__(self, message: str, *, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return self.message if not self.hint else f"{self.message} ({self.hint})"


# --- input files and options -------------------------------------------------------------------


class InputFileError(HexoptError):
    """A file given by the user is missing, unreadable or of the wrong kind."""

    def __init__(self, path: str | Path, message: str, *, hint: str | None = None) -> None:
        super().__init__(f"{path}: {message}", hint=hint)
        self.path = Path(path)


class ProblemFileError(InputFileError):
    """A problem file has an unknown key, a wrong type or an inconsistent value."""

    def __init__(
        self, path: str | Path, message: str, *, key: str | None = None, hint: str | None = None
    ) -> None:
        super().__init__(path, message, hint=hint)
        self.key = key


class ConfigError(HexoptError, ValueError):
    """A configuration value (dataclass field, CLI option) is out of range or inconsistent."""

    def __init__(self, field: str, value: Any, message: str, *, hint: str | None = None) -> None:
        super().__init__(f"{field}={value!r}: {message}", hint=hint)
        self.field = field
        self.value = value


class OutputError(HexoptError):
    """An output file or folder cannot be written."""

    def __init__(self, path: str | Path, message: str, *, hint: str | None = None) -> None:
        super().__init__(f"{path}: {message}", hint=hint)
        self.path = Path(path)


# --- robot -------------------------------------------------------------------------------------


class RobotModelError(HexoptError):
    """A robot description is malformed or lacks what hexopt needs (feet, legs, limits)."""

    def __init__(self, robot: str, message: str, *, hint: str | None = None) -> None:
        super().__init__(f"robot {robot!r}: {message}", hint=hint)
        self.robot = robot


class UnknownRobotError(RobotModelError):
    """No shipped robot or URDF file has the given name."""

    def __init__(self, robot: str, known: list[str]) -> None:
        super().__init__(
            robot,
            "unknown robot",
            hint=f"known robots: {', '.join(known)}; or pass the path of a URDF file",
        )
        self.known = known


# --- terrain, features, learning ---------------------------------------------------------------


class TerrainError(HexoptError):
    """A height map is invalid (NaN or infinite heights, too small, wrong shape or resolution)."""


class UnknownTerrainError(TerrainError):
    """No terrain generator or shipped terrain has the given name."""

    def __init__(self, name: str, known: list[str]) -> None:
        super().__init__(
            f"unknown terrain {name!r}",
            hint=f"known terrains: {', '.join(known)}; or pass a .npz/.npy/.png file",
        )
        self.name = name
        self.known = known


class OutOfMapError(TerrainError):
    """A query point lies outside the height map."""

    def __init__(self, x: Any, y: Any, extent: tuple[float, float, float, float]) -> None:
        x0, x1, y0, y1 = extent
        super().__init__(
            f"point ({x}, {y}) m is outside the height map "
            f"x in [{x0:.3f}, {x1:.3f}] m, y in [{y0:.3f}, {y1:.3f}] m",
            hint="move the point onto the map or use a larger map",
        )
        self.x = x
        self.y = y
        self.extent = extent


class ModelMismatchError(HexoptError):
    """A foothold model or label file was made with other features, patch size or resolution."""


# --- planning, optimisation, verification ------------------------------------------------------


class PlanningError(HexoptError):
    """The footstep search found no plan (unreachable goal, terrain too rough).

    ``furthest`` is the search's furthest state; ``draw_failure(folder)``, when the pipeline
    sets it, draws that state into ``folder/search_failed.png`` and returns the path.
    """

    def __init__(self, message: str, *, furthest: Any = None, hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.furthest = furthest
        self.draw_failure: Callable[[Path], Path] | None = None


class SolverNotFoundError(HexoptError):
    """A requested solver back-end is not available in this installation."""

    def __init__(self, solver: str, available: list[str]) -> None:
        super().__init__(
            f"solver {solver!r} is not available",
            hint=f"available solvers: {', '.join(available)}",
        )
        self.solver = solver
        self.available = available


class NotConvergedError(HexoptError):
    """The trajectory NLP did not converge; ``result`` holds status and violated constraints."""

    def __init__(self, message: str, *, result: Any = None, hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.result = result


class VerificationError(HexoptError):
    """A trajectory failed an independent verification check; ``report`` holds every check."""

    def __init__(self, message: str, *, report: Any = None, hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.report = report


class SimulationFailedError(HexoptError):
    """A trajectory replayed in MuJoCo fell or left the bounds it must walk within."""

    def __init__(self, message: str, *, metrics: Any = None, hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.metrics = metrics
