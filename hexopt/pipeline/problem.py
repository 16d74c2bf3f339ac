"""Problem files: one TOML file describes a whole job (robot, terrain, start, goal, options).

.. code-block:: toml

    name = "rough"                        # description = "..." (optional)
    [robot]    name = "snake_monster"     # or urdf = "path"; body_height = 0.18 (optional) [m]
    [terrain]  generator = "fractal"      # + its parameters, or file = "map.npz" (+ resolution,
                                          #   height_range, origin), relative to this file
    [costmap]  model = "default"          # "default" | "oracle" | "rl" | path of a model file
    [start]    x = 0.0  y = 0.0  yaw = 0.0
    [goal]     x = 1.5  y = 0.0  tolerance = 0.1   # yaw = ... (optional) [rad]
    [gait]     type = "tripod"            # GaitOptions
    [planner]  beam_width = 4             # PlannerOptions
    [trajopt]  ...                        # TrajoptOptions
    [output]   dir = "out/rough"

Every unknown key, wrong type or value out of range is a
:class:`~hexopt.errors.ProblemFileError` naming the file, the key and what is accepted. Paths
inside the file are relative to the file's folder; ``output.dir`` is relative to the working
directory (where the command runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.errors import ConfigError, HexoptError, ProblemFileError
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.search import Goal
from hexopt.gait.options import GaitOptions
from hexopt.io.problem_file import read_problem_toml
from hexopt.pipeline.terrain_spec import TerrainSpec

if TYPE_CHECKING:
    from hexopt.terrain.heightmap import HeightMap
    from hexopt.trajopt.options import TrajoptOptions

SECTIONS = ("robot", "terrain", "costmap", "start", "goal", "gait", "planner", "trajopt", "output")
TOP_KEYS = ("name", "description", *SECTIONS)
REQUIRED = ("robot", "terrain", "start", "goal")


@dataclass(frozen=True)
class RobotSpec:
    """``[robot]``: a shipped robot ``name`` or a ``urdf`` path, optional body height [m]."""

    name: str | None = None
    urdf: Path | None = None
    body_height: float | None = None

    @property
    def spec(self) -> str:
        """What :func:`hexopt.robot.load_robot` takes: the name or the URDF path."""
        return self.name if self.name is not None else str(self.urdf)


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: ``x``, ``y`` [m], ``yaw`` [rad]."""

    x: float
    y: float
    yaw: float = 0.0


#: The ``[goal]`` section: the footstep search's goal region (one class for both).
GoalRegion = Goal


@dataclass(frozen=True)
class Problem:
    """A parsed, validated problem file (see the module doc).

    Attributes:
        name: Problem name.
        description: Free text.
        path: The file it was read from.
        robot, terrain, start, goal: The scenario.
        costmap_model: ``"default"``, ``"oracle"``, ``"rl"`` (the shipped RL model) or the
            path of a model file.
        gait, planner: Options of the gait and the footstep search.
        trajopt: :class:`hexopt.trajopt.options.TrajoptOptions` of the ``[trajopt]`` table.
        output_dir: Where outputs go (relative to the working directory unless absolute).

    """

    name: str
    description: str
    path: Path
    robot: RobotSpec
    terrain: TerrainSpec
    start: Pose2D
    goal: GoalRegion
    costmap_model: str = "default"
    gait: GaitOptions = field(default_factory=GaitOptions)
    planner: PlannerOptions = field(default_factory=PlannerOptions)
    trajopt: TrajoptOptions = field(default_factory=lambda: _trajopt({}, Path("<defaults>")))
    output_dir: Path = Path("out")

    def build_terrain(self) -> HeightMap:
        """Build the :class:`~hexopt.terrain.HeightMap` of ``[terrain]``.

        Raises:
            ProblemFileError: a terrain parameter is invalid (ConfigError naming the option
                when the terrain came from the command line).
            InputFileError: a terrain file cannot be read.

        """
        try:
            return self.terrain.build()
        except ConfigError as error:
            raise _terrain_error(error, self.path, self.terrain.from_command_line) from error

    def with_terrain_file(self, path: str | Path) -> Problem:
        """Return the same problem on the terrain file ``path`` (relative to the working dir)."""
        table = {"file": str(Path(path).resolve())}
        return replace(self, terrain=TerrainSpec(table, Path("."), from_command_line=True))


def load_problem(path: str | Path) -> Problem:
    """Read and validate a problem file.

    Raises:
        ProblemFileError: not TOML, a missing section, an unknown key, a wrong type or a value
            out of range (the message names the key and what is accepted).
        InputFileError: the file does not exist.

    """
    path = Path(path)
    return problem_from_dict(read_problem_toml(path), path)


def problem_from_dict(data: dict[str, Any], path: str | Path) -> Problem:
    """Validate the parsed TOML ``data`` of the problem file ``path``.

    Raises:
        ProblemFileError: see :func:`load_problem`.

    """
    path = Path(path)
    _check_keys(data, TOP_KEYS, path, "")
    for section in REQUIRED:
        if section not in data:
            raise ProblemFileError(
                path, f"missing section [{section}]", key=section, hint=f"sections: {SECTIONS}"
            )
    for section in SECTIONS:
        if section in data and not isinstance(data[section], dict):
            raise ProblemFileError(path, f"[{section}] must be a table", key=section)
    name = _string(data, "name", path, "", default=path.stem)
    base_dir = path.parent
    return Problem(
        name=name,
        description=_string(data, "description", path, "", default=""),
        path=path,
        robot=_robot(data["robot"], path, base_dir),
        terrain=_terrain(data["terrain"], path, base_dir),
        start=_start(data["start"], path),
        goal=_goal(data["goal"], path),
        costmap_model=_costmap(data.get("costmap", {}), path, base_dir),
        gait=GaitOptions.from_dict(data.get("gait", {}), path),
        planner=PlannerOptions.from_dict(data.get("planner", {}), path),
        trajopt=_trajopt(data.get("trajopt", {}), path),
        output_dir=Path(_output(data.get("output", {}), path, name)),
    )


def customise_problem(
    problem: Problem,
    *,
    terrain_file: str | Path | None = None,
    terrain_options: dict[str, Any] | None = None,
    goal: tuple[float, float] | None = None,
    out_dir: str | Path | None = None,
) -> Problem:
    """Apply the command line's overrides to a problem.

    Args:
        problem: The problem file's content.
        terrain_file: A terrain file (``.npz``, ``.npy``, grayscale image) replacing
            ``[terrain]``; relative to the working directory.
        terrain_options: ``resolution`` [m/cell], ``height_range`` [m] and ``origin`` [m] for
            files that do not carry them (``.npy``, images).
        goal: New goal centre (x, y) [m]; the tolerance of the file is kept.
        out_dir: New output folder.

    Raises:
        ConfigError: ``goal`` is not two finite numbers.

    """
    if terrain_file is not None:
        problem = problem.with_terrain_file(terrain_file)
        if terrain_options:
            table = dict(problem.terrain.table) | {
                k: list(v) if isinstance(v, tuple) else v
                for k, v in terrain_options.items()
                if v is not None
            }
            problem = replace(problem, terrain=replace(problem.terrain, table=table))
    if goal is not None:
        gx, gy = (float(v) for v in goal)
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ConfigError("goal", goal, "must be two finite numbers X Y [m]")
        problem = replace(problem, goal=GoalRegion(gx, gy, problem.goal.tolerance, None))
    if out_dir is not None:
        problem = replace(problem, output_dir=Path(out_dir))
    return problem


# --- sections ----------------------------------------------------------------------------------


def _robot(table: dict[str, Any], path: Path, base_dir: Path) -> RobotSpec:
    _check_keys(table, ("name", "urdf", "body_height"), path, "robot")
    if ("name" in table) == ("urdf" in table):
        raise ProblemFileError(
            path,
            "[robot] needs exactly one of name or urdf",
            key="robot",
            hint="name = 'snake_monster'",
        )
    urdf = None
    if "urdf" in table:
        urdf = Path(_string(table, "urdf", path, "robot"))
        urdf = urdf if urdf.is_absolute() else base_dir / urdf
    body_height = None
    if "body_height" in table:
        body_height = _number(table, "body_height", path, "robot", positive=True)
    name = _string(table, "name", path, "robot") if "name" in table else None
    return RobotSpec(name=name, urdf=urdf, body_height=body_height)


def _terrain(table: dict[str, Any], path: Path, base_dir: Path) -> TerrainSpec:
    try:
        return TerrainSpec(table, base_dir)  # validated here, once
    except ConfigError as error:
        raise _terrain_error(error, path, from_command_line=False) from error


def _terrain_error(error: ConfigError, path: Path, from_command_line: bool) -> HexoptError:
    """A terrain spec's ConfigError as the problem file's error, or the option's."""
    if from_command_line:
        option = "--" + error.field.rsplit(".", 1)[-1].replace("_", "-")
        return ConfigError(option, error.value, error.message.split(": ", 1)[-1], hint=error.hint)
    return ProblemFileError(path, f"[terrain] {error.message}", key=error.field, hint=error.hint)


def _start(table: dict[str, Any], path: Path) -> Pose2D:
    _check_keys(table, ("x", "y", "yaw"), path, "start")
    x, y = (_number(table, k, path, "start") for k in ("x", "y"))
    return Pose2D(x, y, _number(table, "yaw", path, "start", default=0.0))


def _goal(table: dict[str, Any], path: Path) -> GoalRegion:
    _check_keys(table, ("x", "y", "tolerance", "yaw"), path, "goal")
    x, y = (_number(table, k, path, "goal") for k in ("x", "y"))
    tol = _number(table, "tolerance", path, "goal", default=0.1, positive=True)
    yaw = _number(table, "yaw", path, "goal") if "yaw" in table else None
    return GoalRegion(x, y, tol, yaw)


def _costmap(table: dict[str, Any], path: Path, base_dir: Path) -> str:
    _check_keys(table, ("model",), path, "costmap")
    model = _string(table, "model", path, "costmap", default="default")
    if model in ("default", "oracle", "rl"):  # "rl": hexopt.learning.model_io.SHIPPED_MODELS
        return model
    file = Path(model)
    file = file if file.is_absolute() else base_dir / file
    if not file.is_file():
        raise ProblemFileError(
            path,
            f"[costmap] model file {file} not found",
            key="costmap.model",
            hint='train one (hexopt experiments) or set [costmap] model = "default"',
        )
    return str(file)


def _output(table: dict[str, Any], path: Path, name: str) -> str:
    _check_keys(table, ("dir",), path, "output")
    return _string(table, "dir", path, "output", default=f"out/{name}")


def _trajopt(table: dict[str, Any], path: Path) -> TrajoptOptions:
    # Imported here: hexopt.trajopt loads CasADi, which building the command line must not.
    from hexopt.trajopt.options import TrajoptOptions

    try:
        return TrajoptOptions.from_dict(table, source=path)
    except ProblemFileError:
        raise
    except HexoptError as error:
        raise ProblemFileError(path, f"[trajopt] {error.message}", hint=error.hint) from error


# --- typed values ------------------------------------------------------------------------------


def _check_keys(table: dict[str, Any], accepted: tuple[str, ...], path: Path, section: str) -> None:
    unknown = sorted(set(table) - set(accepted))
    if unknown:
        where = f"{section}.{unknown[0]}" if section else unknown[0]
        raise ProblemFileError(
            path,
            f"unknown key {where}",
            key=where,
            hint=f"{f'[{section}]' if section else 'the top level'} accepts: {', '.join(accepted)}",
        )


def _string(
    table: dict[str, Any], key: str, path: Path, section: str, default: str | None = None
) -> str:
    where = f"{section}.{key}" if section else key
    if key not in table:
        if default is None:
            raise ProblemFileError(path, f"missing key {where}", key=where)
        return default
    value = table[key]
    if not isinstance(value, str) or not value:
        raise ProblemFileError(
            path, f"{where} must be a non-empty string, got {value!r}", key=where
        )
    return value


def _number(
    table: dict[str, Any],
    key: str,
    path: Path,
    section: str,
    default: float | None = None,
    positive: bool = False,
) -> float:
    where = f"{section}.{key}"
    if key not in table:
        if default is None:
            raise ProblemFileError(path, f"missing key {where}", key=where, hint="a number")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ProblemFileError(path, f"{where} must be a finite number, got {value!r}", key=where)
    if positive and value <= 0:
        raise ProblemFileError(path, f"{where} must be > 0, got {value!r}", key=where)
    return float(value)
