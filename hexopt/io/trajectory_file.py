"""The trajectory file (``trajectory.npz``): the optimiser's knot grid plus a dense resample.

Arrays (``N`` knots, ``nf`` feet; the dense copy has the same names prefixed ``dense_``):
``t [N]`` [s], ``q [N, nq]`` (Pinocchio free-flyer ``[x y z qx qy qz qw, joints]``),
``v [N, nv]``, ``a [N, nv]`` (base linear/angular in the base frame, then joint rates),
``tau [N, nj]`` [N·m], ``forces [N, nf, 3]`` (world frame, at the foot-frame origins) [N],
``contact [N, nf]`` bool, ``feet [N, nf, 3]`` [m], ``com [N, 3]`` [m], ``footholds [N, nf, 3]``
(the foothold each foot stands on, or swings to, at each knot) [m]. Metadata: ``joint_names``,
``foot_names``, ``robot`` (robot name or URDF path as :func:`hexopt.robot.load_robot` takes it),
``robot_urdf`` (URDF path relative to the repository), ``terrain_heights [ny, nx]``,
``terrain_resolution``, ``terrain_origin [2]``, ``mu``, ``integration`` (the rule between
knots, in words), the constraint settings the verifier needs (``min_normal_force``,
``clearance``, ``clearance_ramp``, ``tau_scale``, ``velocity_scale``) and the solver statistics
(``solver_*``) and ``provenance`` (content hashes of the robot description and the problem
file; see :mod:`hexopt.verify.physics`). The settings and ``mu`` are the file's claims: the
verifier compares them with the robot's and the problem's values and never trusts them alone.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import HexoptError, InputFileError
from hexopt.io.arrays import read_npz, read_npz_bytes
from hexopt.io.atomic import npz_bytes, write_npz_atomic
from hexopt.terrain.heightmap import HeightMap

TRAJECTORY_FORMAT = "hexopt-trajectory/1"
INTEGRATION_RULE = (
    "constant tangent-space acceleration on each knot interval [t_k, t_k+1): for 0 <= s <= dt, "
    "v(t_k + s) = v_k + a_k s and q(t_k + s) = pinocchio.integrate(q_k, v_k s + a_k s^2 / 2) "
    "(SE(3) exponential for the free-flyer)"
)

_REMAKE = "the file is damaged or was not written by hexopt: make it again with hexopt optimize"
_GRID = ("t", "q", "v", "a", "tau", "forces", "contact", "feet", "com", "footholds")


@dataclass(frozen=True)
class TrajectoryGrid:
    """One time grid of a trajectory (the knots, or the dense resample). Units as the module."""

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    tau: NDArray[np.float64]
    forces: NDArray[np.float64]
    contact: NDArray[np.bool_]
    feet: NDArray[np.float64]
    com: NDArray[np.float64]
    footholds: NDArray[np.float64]

    def __post_init__(self) -> None:
        n = len(self.t)
        for name in _GRID:
            value = np.asarray(getattr(self, name), dtype=bool if name == "contact" else float)
            if value.shape[:1] != (n,):
                raise ValueError(f"{name} has {value.shape[:1]} rows, t has {n}")
            object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        """Number of samples."""
        return len(self.t)


@dataclass(frozen=True)
class Trajectory:
    """A whole-body trajectory: knots, dense resample and what is needed to check it.

    Attributes:
        knots: The optimiser's knot grid.
        dense: The dense resample (same rule between knots).
        joint_names: Actuated joint names, in ``q[7:]`` order.
        foot_names: Foot frame names, in ``forces[:, i]`` order.
        robot: Robot name or URDF path (as :func:`hexopt.robot.load_robot` takes it).
        robot_urdf: URDF path relative to the repository (or absolute).
        terrain: The height map the trajectory was made on.
        mu: Friction coefficient.
        integration: The rule between knots, in words.
        settings: Constraint settings the verifier needs (``min_normal_force`` [N],
            ``clearance`` [m], ``clearance_ramp``, ``tau_scale``, ``velocity_scale``).
        solver: Solver statistics (name, status, converged, iterations, times [s], objective).
        provenance: What ties the file to its inputs: ``robot_sha256`` (content hash of the
            robot description), ``problem`` (the problem file's path) and ``problem_sha256``.
            The verifier trusts only what it can check against these hashes.

    """

    knots: TrajectoryGrid
    dense: TrajectoryGrid
    joint_names: tuple[str, ...]
    foot_names: tuple[str, ...]
    robot: str
    robot_urdf: str
    terrain: HeightMap
    mu: float
    integration: str = INTEGRATION_RULE
    settings: dict[str, Any] = field(default_factory=dict)
    solver: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, str] = field(default_factory=dict)

    def with_knots(self, **arrays: Any) -> Trajectory:
        """Return a copy with some knot arrays replaced (the dense copy is kept as is)."""
        grid = {name: getattr(self.knots, name) for name in _GRID} | arrays
        return Trajectory(**{**self._fields(), "knots": TrajectoryGrid(**grid)})

    def with_dense(self, **arrays: Any) -> Trajectory:
        """Return a copy with some dense arrays replaced."""
        grid = {name: getattr(self.dense, name) for name in _GRID} | arrays
        return Trajectory(**{**self._fields(), "dense": TrajectoryGrid(**grid)})

    def _fields(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def trajectory_arrays(trajectory: Trajectory) -> dict[str, Any]:
    """The arrays of the file of ``trajectory``, by name (what :func:`write_trajectory` writes)."""
    arrays: dict[str, Any] = {"format": np.array(TRAJECTORY_FORMAT)}
    for name in _GRID:
        arrays[name] = getattr(trajectory.knots, name)
        arrays[f"dense_{name}"] = getattr(trajectory.dense, name)
    terrain = trajectory.terrain
    arrays |= {
        "joint_names": np.array(trajectory.joint_names),
        "foot_names": np.array(trajectory.foot_names),
        "robot": np.array(trajectory.robot),
        "robot_urdf": np.array(trajectory.robot_urdf),
        "terrain_heights": np.asarray(terrain.heights),
        "terrain_resolution": np.array(terrain.resolution),
        "terrain_origin": np.asarray(terrain.origin, dtype=float),
        "terrain_name": np.array(terrain.name),
        "mu": np.array(trajectory.mu),
        "integration": np.array(trajectory.integration),
        "settings": np.array(json.dumps(trajectory.settings)),
        "solver_stats": np.array(json.dumps(trajectory.solver, default=str)),
        "provenance": np.array(json.dumps(trajectory.provenance)),
    }
    for key, value in trajectory.solver.items():
        if isinstance(value, (bool, int, float, str)):
            arrays[f"solver_{key}"] = np.array(value)
    return arrays


def write_trajectory(path: str | Path, trajectory: Trajectory) -> Path:
    """Write ``trajectory`` to ``path`` (``.npz``) atomically.

    Raises:
        OutputError: the folder does not exist or is not writable.

    """
    return write_npz_atomic(path, **trajectory_arrays(trajectory))


def encode_trajectory(trajectory: Trajectory) -> bytes:
    """The bytes of the ``.npz`` file of ``trajectory``, in memory (the file's exact content)."""
    return npz_bytes(**trajectory_arrays(trajectory))


def decode_trajectory(data: bytes, source: str = "<memory>") -> Trajectory:
    """Read the bytes of a trajectory file (:func:`encode_trajectory`) with the file's checks.

    Raises:
        InputFileError: as :func:`load_trajectory`; ``source`` names the bytes in messages.

    """
    return _checked(read_npz_bytes(data, source, "trajectory"), Path(source))


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a file written by :func:`write_trajectory`.

    Raises:
        InputFileError: missing, empty, truncated or not an ``.npz``; not a hexopt trajectory;
            or its arrays are malformed (wrong dtype or shape, NaN/inf, times not increasing).

    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "no such trajectory file", hint="make one with hexopt optimize")
    return _checked(read_npz(path, "trajectory"), path)


def _checked(arrays: dict[str, NDArray], path: Path) -> Trajectory:
    """The trajectory of a file's ``arrays``, every check of :func:`load_trajectory` made."""
    if str(arrays.get("format", "")) != TRAJECTORY_FORMAT:
        raise InputFileError(
            path, "not a hexopt trajectory file", hint=f"expected format {TRAJECTORY_FORMAT}"
        )
    for name in (*_GRID, *(f"dense_{n}" for n in _GRID)):
        kind = arrays[name].dtype.kind if name in arrays else "missing"
        if kind not in ("biu" if name.endswith("contact") else "iuf"):
            raise InputFileError(
                path,
                f"array {name} is {kind if kind == 'missing' else arrays[name].dtype}, "
                "not real numbers",
                hint=_REMAKE,
            )
    try:
        trajectory = _from_arrays(arrays)
    except HexoptError as error:
        raise InputFileError(
            path, f"malformed trajectory file: {error.message}", hint=_REMAKE
        ) from error
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        raise InputFileError(path, f"malformed trajectory file: {exc!r}", hint=_REMAKE) from exc
    problem = trajectory_problem(trajectory)
    if problem:
        raise InputFileError(path, f"malformed trajectory file: {problem}", hint=_REMAKE)
    return trajectory


def trajectory_problem(trajectory: Trajectory) -> str:
    """What makes ``trajectory`` unusable (inconsistent shapes, NaN/inf values), or ``""``.

    Shapes follow from ``joint_names`` (``nj``) and ``foot_names`` (``nf``): ``q [N, 7 + nj]``,
    ``v``/``a [N, 6 + nj]``, ``tau [N, nj]``, ``forces``/``feet``/``footholds [N, nf, 3]``,
    ``contact [N, nf]``, ``com [N, 3]``; times strictly increase; every value is finite.
    """
    nj, nf = len(trajectory.joint_names), len(trajectory.foot_names)
    if nj == 0 or nf == 0:
        return "no joint_names or no foot_names"
    if len(set(trajectory.joint_names)) != nj or len(set(trajectory.foot_names)) != nf:
        return "joint_names or foot_names repeat a name"
    if not (math.isfinite(trajectory.mu) and trajectory.mu > 0):
        return f"mu = {trajectory.mu} is not a positive number"
    shapes = {
        "t": (), "q": (7 + nj,), "v": (6 + nj,), "a": (6 + nj,), "tau": (nj,),
        "forces": (nf, 3), "contact": (nf,), "feet": (nf, 3), "com": (3,), "footholds": (nf, 3),
    }  # fmt: skip
    for prefix, grid, least in (("", trajectory.knots, 2), ("dense_", trajectory.dense, 1)):
        if grid.n < least:
            return f"{prefix}t has {grid.n} samples, needs at least {least}"
        for name, tail in shapes.items():
            value = getattr(grid, name)
            if value.shape != (grid.n, *tail):
                expected = ", ".join(["N", *map(str, tail)])
                return (
                    f"{prefix}{name} has shape {value.shape}, expected [{expected}] for "
                    f"{nj} joints and {nf} feet"
                )
            bad = ~np.isfinite(value)
            if bad.any():
                row = int(np.argwhere(bad)[0][0])
                return f"{prefix}{name} holds NaN or infinite values (first at sample {row})"
        if np.any(np.diff(grid.t) <= 0.0):
            return f"{prefix}t does not strictly increase"
    return ""


def _from_arrays(arrays: dict[str, NDArray]) -> Trajectory:
    knots = TrajectoryGrid(**{name: arrays[name] for name in _GRID})
    dense = TrajectoryGrid(**{name: arrays[f"dense_{name}"] for name in _GRID})
    terrain = HeightMap(
        arrays["terrain_heights"],
        float(arrays["terrain_resolution"]),
        tuple(arrays["terrain_origin"]),
        str(arrays["terrain_name"]),
    )
    settings = json.loads(str(arrays["settings"]))
    solver = json.loads(str(arrays["solver_stats"]))
    provenance = json.loads(str(arrays["provenance"])) if "provenance" in arrays else {}
    if not all(isinstance(x, dict) for x in (settings, solver, provenance)):
        raise TypeError("settings, solver_stats and provenance must be JSON objects")
    if not all(isinstance(v, str) for v in provenance.values()):
        raise TypeError("provenance values must be strings (paths and hashes)")
    return Trajectory(
        knots=knots,
        dense=dense,
        joint_names=tuple(str(n) for n in arrays["joint_names"]),
        foot_names=tuple(str(n) for n in arrays["foot_names"]),
        robot=str(arrays["robot"]),
        robot_urdf=str(arrays["robot_urdf"]),
        terrain=terrain,
        mu=float(arrays["mu"]),
        integration=str(arrays["integration"]),
        settings=settings,
        solver=solver,
        provenance=provenance,
    )
