"""Robot description files (``robots/<name>/robot.toml``) and where their URDF/SRDF live.

A description names the URDF (and optionally an SRDF with a reference posture), the friction
coefficient, the foot radius and how the URDF foot frames relate to the ground contact point,
and optionally the legs (name, foot frame, nominal joint angles) and limit overrides. Paths are
relative to the description's folder, or ``example-robot-data:<path>`` inside the installed
example-robot-data package. A bare URDF gets a default description whose legs are discovered.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError, InputFileError, UnknownRobotError
from hexopt.paths import robots_dir

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ERD_PREFIX = "example-robot-data:"
FOOT_FRAME_KINDS = ("contact", "sphere_center")
DEFAULT_MU = 0.7
_ROBOT_KEYS = {"name", "urdf", "srdf", "posture", "mu", "foot_radius", "foot_frame"}
_LEG_KEYS = {"name", "foot", "nominal"}
_LIMIT_KEYS = {"effort", "velocity"}


@dataclass(frozen=True)
class LegSpec:
    """One leg as named by a description.

    Args:
        name: Leg name, e.g. ``"left_front"``.
        foot: Name of the URDF frame (link) at the end of the leg.
        nominal: Nominal standing joint angles hip → foot [rad], or None (SRDF posture or zeros).

    """

    name: str
    foot: str
    nominal: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.foot:
            raise ConfigError("legs", self, "a leg needs a non-empty name and foot frame")
        if self.nominal is not None and not all(math.isfinite(x) for x in self.nominal):
            raise ConfigError(f"legs.{self.name}.nominal", self.nominal, "must be finite [rad]")


@dataclass(frozen=True)
class RobotDescription:
    """What hexopt needs beyond the URDF.

    Args:
        name: Robot name.
        urdf: URDF file.
        srdf: SRDF file holding reference postures, or None.
        posture: Name of the SRDF reference posture used as nominal standing posture.
        mu: Friction coefficient of the feet on the ground [-].
        foot_radius: Foot sphere radius [m]; None → from the foot's collision sphere (or 0).
        foot_frame: ``"contact"`` if the URDF foot frame is the ground contact point,
            ``"sphere_center"`` if it is the centre of the foot sphere.
        legs: The legs; empty → discovered from the foot frame names (``*_foot``, ``*_FOOT``).
        effort: Effort limit for every actuated joint overriding the URDF [N m], or None.
        velocity: Velocity limit for every actuated joint overriding the URDF [rad/s], or None.
        source: The description file, or None for a bare URDF.

    """

    name: str
    urdf: Path
    srdf: Path | None = None
    posture: str | None = None
    mu: float = DEFAULT_MU
    foot_radius: float | None = None
    foot_frame: str = "contact"
    legs: tuple[LegSpec, ...] = ()
    effort: float | None = None
    velocity: float | None = None
    source: Path | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mu) and self.mu > 0):
            raise ConfigError("mu", self.mu, "friction coefficient must be positive")
        if self.foot_radius is not None and not (0 <= self.foot_radius < 1):
            raise ConfigError("foot_radius", self.foot_radius, "must be in [0, 1) m")
        if self.foot_frame not in FOOT_FRAME_KINDS:
            raise ConfigError(
                "foot_frame", self.foot_frame, f"must be one of {', '.join(FOOT_FRAME_KINDS)}"
            )
        for key in ("effort", "velocity"):
            value = getattr(self, key)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ConfigError(f"limits.{key}", value, "must be positive")
        if self.posture is not None and self.srdf is None:
            raise ConfigError("posture", self.posture, "a posture needs an srdf file")
        names = [leg.name for leg in self.legs]
        if len(set(names)) != len(names):
            raise ConfigError("legs", names, "leg names must be unique")
        if not self.urdf.is_file():
            raise InputFileError(self.urdf, "URDF file not found", hint="check the path")
        if self.srdf is not None and not self.srdf.is_file():
            raise InputFileError(self.srdf, "SRDF file not found", hint="check the path")


def example_robot_data_dir() -> Path:
    """Locate the ``robots/`` folder of the installed example-robot-data package.

    Raises:
        InputFileError: example-robot-data is not installed.

    """
    override = os.environ.get("HEXOPT_EXAMPLE_ROBOT_DATA")
    candidates = [Path(override)] if override else []
    try:
        dist = metadata.distribution("example-robot-data")
        candidates.append(
            Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
        )
    except metadata.PackageNotFoundError:
        pass
    for folder in candidates:
        if folder.is_dir():
            return folder
    raise InputFileError(
        "example-robot-data",
        "the example-robot-data robots folder was not found",
        hint="pip install example-robot-data, or set HEXOPT_EXAMPLE_ROBOT_DATA to its robots/",
    )


def resolve_data_path(value: str, folder: Path) -> Path:
    """Resolve a description path: relative to ``folder``, or ``example-robot-data:<path>``."""
    if value.startswith(ERD_PREFIX):
        return example_robot_data_dir() / value[len(ERD_PREFIX) :]
    path = Path(value).expanduser()
    return path if path.is_absolute() else folder / path


def shipped_robots() -> dict[str, Path]:
    """Shipped robot names → their ``robot.toml``."""
    return {p.parent.name: p for p in sorted(robots_dir().glob("*/robot.toml"))}


def _check_keys(path: Path, table: dict[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise InputFileError(
            path,
            f"unknown key(s) {', '.join(unknown)} in [{where}]",
            hint=f"allowed keys: {', '.join(sorted(allowed))}",
        )


def _parse_leg(path: Path, entry: Any) -> LegSpec:
    if not isinstance(entry, dict):
        raise InputFileError(path, "each [[legs]] entry must be a table")
    _check_keys(path, entry, _LEG_KEYS, "legs")
    try:
        nominal = entry.get("nominal")
        return LegSpec(
            name=str(entry["name"]),
            foot=str(entry["foot"]),
            nominal=None if nominal is None else tuple(float(x) for x in nominal),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(path, f"bad [[legs]] entry {entry!r}: {exc}") from exc


def load_description(path: str | Path) -> RobotDescription:
    """Parse a ``robot.toml`` description.

    Raises:
        InputFileError: missing or malformed file, unknown keys, missing URDF/SRDF.
        ConfigError: a value out of range.

    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "robot description not found")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputFileError(path, f"not valid TOML: {exc}") from exc
    _check_keys(path, data, {"robot", "legs", "limits"}, "top level")
    robot = data.get("robot")
    if not isinstance(robot, dict) or "urdf" not in robot:
        raise InputFileError(path, "needs a [robot] table with a urdf key")
    _check_keys(path, robot, _ROBOT_KEYS, "robot")
    limits = data.get("limits", {})
    _check_keys(path, limits, _LIMIT_KEYS, "limits")
    folder = path.parent
    srdf = robot.get("srdf")
    return RobotDescription(
        name=str(robot.get("name", folder.name)),
        urdf=resolve_data_path(str(robot["urdf"]), folder),
        srdf=None if srdf is None else resolve_data_path(str(srdf), folder),
        posture=robot.get("posture"),
        mu=float(robot.get("mu", DEFAULT_MU)),
        foot_radius=None if "foot_radius" not in robot else float(robot["foot_radius"]),
        foot_frame=str(robot.get("foot_frame", "contact")),
        legs=tuple(_parse_leg(path, entry) for entry in data.get("legs", [])),
        effort=None if "effort" not in limits else float(limits["effort"]),
        velocity=None if "velocity" not in limits else float(limits["velocity"]),
        source=path,
    )


def find_description(name_or_path: str | Path) -> RobotDescription:
    """Find the description of a shipped robot name, a ``robot.toml`` (or its folder) or a URDF.

    A URDF with a ``robot.toml`` next to it that names it uses that description.

    Raises:
        UnknownRobotError: not a shipped name nor an existing file.
        InputFileError: the file is not a URDF/TOML or is malformed.

    """
    text = str(name_or_path)
    shipped = shipped_robots()
    if text in shipped:
        return load_description(shipped[text])
    path = Path(text).expanduser()
    if path.is_dir() and (path / "robot.toml").is_file():
        return load_description(path / "robot.toml")
    if path.suffix.lower() == ".toml":
        return load_description(path)
    if path.suffix.lower() != ".urdf":
        if path.exists():
            raise InputFileError(path, "not a .urdf or robot.toml file")
        raise UnknownRobotError(text, sorted(shipped))
    if not path.is_file():
        raise InputFileError(path, "URDF file not found", hint="check the path")
    sidecar = path.parent / "robot.toml"
    if sidecar.is_file():
        description = load_description(sidecar)
        if description.urdf.resolve() == path.resolve():
            return description
    return RobotDescription(name=path.stem, urdf=path)
