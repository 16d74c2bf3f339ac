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
(``solver_*``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError
from hexopt.io.atomic import write_npz_atomic
from hexopt.terrain.heightmap import HeightMap

TRAJECTORY_FORMAT = "hexopt-trajectory/1"
INTEGRATION_RULE = (
    "constant tangent-space acceleration on each knot interval [t_k, t_k+1): for 0 <= s <= dt, "
    "v(t_k + s) = v_k + a_k s and q(t_k + s) = pinocchio.integrate(q_k, v_k s + a_k s^2 / 2) "
    "(SE(3) exponential for the free-flyer)"
)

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


def write_trajectory(path: str | Path, trajectory: Trajectory) -> Path:
    """Write ``trajectory`` to ``path`` (``.npz``) atomically.

    Raises:
        OutputError: the folder does not exist or is not writable.

    """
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
    }
    for key, value in trajectory.solver.items():
        if isinstance(value, (bool, int, float, str)):
            arrays[f"solver_{key}"] = np.array(value)
    return write_npz_atomic(path, **arrays)


def load_trajectory(path: str | Path) -> Trajectory:
    """Read a file written by :func:`write_trajectory`.

    Raises:
        InputFileError: missing file, not an ``.npz``, or not a hexopt trajectory.

    """
    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "no such trajectory file", hint="make one with hexopt optimize")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError) as exc:
        raise InputFileError(path, f"not a readable .npz file ({exc})") from exc
    if str(arrays.get("format", "")) != TRAJECTORY_FORMAT:
        raise InputFileError(
            path, "not a hexopt trajectory file", hint=f"expected format {TRAJECTORY_FORMAT}"
        )
    try:
        knots = TrajectoryGrid(**{name: arrays[name] for name in _GRID})
        dense = TrajectoryGrid(**{name: arrays[f"dense_{name}"] for name in _GRID})
        terrain = HeightMap(
            arrays["terrain_heights"],
            float(arrays["terrain_resolution"]),
            tuple(arrays["terrain_origin"]),
            str(arrays["terrain_name"]),
        )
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
            settings=json.loads(str(arrays["settings"])),
            solver=json.loads(str(arrays["solver_stats"])),
        )
    except (KeyError, ValueError, TypeError) as exc:
        raise InputFileError(path, f"malformed trajectory file: {exc!r}") from exc
