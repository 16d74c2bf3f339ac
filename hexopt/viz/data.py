"""The arrays the pictures read, taken from a trajectory file or any object that holds them.

The pictures are written against the trajectory-file format of the design notes (``t``, ``q``,
``v``, ``a``, ``tau``, ``forces``, ``contact``, ``feet``, ``com``, ``joint_names``,
``foot_names``, ``mu``, ``terrain_*`` and the ``dense_`` copy), so they work on a written
``trajectory.npz``, on the mapping :func:`numpy.load` returns, or on a result object whose
attributes carry the same names.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import InputFileError
from hexopt.terrain.heightmap import HeightMap

REQUIRED = ("t", "q", "forces", "contact", "feet", "com")


@dataclass(frozen=True, eq=False)
class TrajectoryData:
    """Trajectory arrays on one time grid (SI units, world frame, Pinocchio conventions).

    Attributes:
        t: ``[N]`` time of each sample [s].
        q: ``[N, nq]`` free-flyer configurations ``[x y z qx qy qz qw, joints]``.
        v: ``[N, nv]`` tangent velocities (base part in the base frame), or None.
        tau: ``[N, nj]`` joint torques [N·m], or None.
        forces: ``[N, nfeet, 3]`` world-frame contact forces [N].
        contact: ``[N, nfeet]`` True where the foot is in stance.
        feet: ``[N, nfeet, 3]`` world positions of the foot frames [m].
        com: ``[N, 3]`` centre of mass [m].
        joint_names: Actuated joint names, in ``q[7:]`` order.
        foot_names: Foot frame names, in ``forces``/``feet`` order.
        mu: Friction coefficient used by the optimiser.
        terrain: The height map stored in the file, or None.

    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64] | None
    tau: NDArray[np.float64] | None
    forces: NDArray[np.float64]
    contact: NDArray[np.bool_]
    feet: NDArray[np.float64]
    com: NDArray[np.float64]
    joint_names: tuple[str, ...]
    foot_names: tuple[str, ...]
    mu: float
    terrain: HeightMap | None

    @property
    def n_feet(self) -> int:
        """Number of feet."""
        return int(self.forces.shape[1])

    @property
    def duration(self) -> float:
        """Time span [s]."""
        return float(self.t[-1] - self.t[0])


def _getter(source: Any) -> Any:
    if isinstance(source, Mapping) or hasattr(source, "files"):
        keys = set(source.files) if hasattr(source, "files") else set(source.keys())
        return lambda name: source[name] if name in keys else None
    return lambda name: getattr(source, name, None)


def _names(value: Any) -> tuple[str, ...]:
    if value is None:
        return ()
    return tuple(str(v) for v in np.asarray(value).reshape(-1))


def _flatten_trajectory(trajectory: Any) -> dict[str, Any]:
    """Flatten a :class:`hexopt.io.trajectory_file.Trajectory` into the file-format names."""
    flat: dict[str, Any] = {}
    for name in ("t", "q", "v", "a", "tau", "forces", "contact", "feet", "com", "footholds"):
        flat[name] = getattr(trajectory.knots, name, None)
        flat[f"dense_{name}"] = getattr(trajectory.dense, name, None)
    terrain = trajectory.terrain
    flat.update(
        joint_names=trajectory.joint_names,
        foot_names=trajectory.foot_names,
        mu=trajectory.mu,
        terrain_heights=terrain.heights,
        terrain_resolution=terrain.resolution,
        terrain_origin=terrain.origin,
    )
    return {k: v for k, v in flat.items() if v is not None}


def trajectory_data(source: Any, *, dense: bool = False) -> TrajectoryData:
    """Read the arrays of a trajectory for plotting.

    Args:
        source: Path of a ``trajectory.npz``, a mapping of its arrays, a
            :class:`hexopt.io.trajectory_file.Trajectory`, an object with the file's names as
            attributes, or a :class:`TrajectoryData`.
        dense: Use the ``dense_`` resampled copy when the source has one.

    Raises:
        InputFileError: the file is missing or lacks an array the pictures need.

    """
    if isinstance(source, TrajectoryData):
        return source
    label = "trajectory"
    if isinstance(source, (str, Path)):
        path = Path(source)
        if not path.is_file():
            raise InputFileError(path, "no such trajectory file")
        with np.load(path, allow_pickle=False) as npz:
            source = {name: npz[name] for name in npz.files}
        label = str(path)
    if hasattr(source, "knots") and hasattr(source, "dense"):
        source = _flatten_trajectory(source)
    get = _getter(source)
    prefix = "dense_" if dense and get("dense_t") is not None else ""

    def array(name: str, *, required: bool = False) -> Any:
        value = get(prefix + name)
        if value is None and prefix:
            value = get(name)
        if value is None and required:
            raise InputFileError(
                label,
                f"trajectory lacks the array {name!r}",
                hint="write it with hexopt.io.trajectory_file.write_trajectory",
            )
        return value

    for name in REQUIRED:
        array(name, required=True)
    terrain = None
    heights = get("terrain_heights")
    if heights is not None:
        terrain = HeightMap(
            np.asarray(heights, dtype=float),
            float(np.asarray(get("terrain_resolution"))),
            tuple(np.asarray(get("terrain_origin"), dtype=float).reshape(2)),  # type: ignore[arg-type]
            name="trajectory terrain",
        )
    mu = get("mu")
    optional = {name: array(name) for name in ("v", "tau")}
    return TrajectoryData(
        t=np.asarray(array("t"), dtype=float).reshape(-1),
        q=np.asarray(array("q"), dtype=float),
        v=None if optional["v"] is None else np.asarray(optional["v"], dtype=float),
        tau=None if optional["tau"] is None else np.asarray(optional["tau"], dtype=float),
        forces=np.asarray(array("forces"), dtype=float),
        contact=np.asarray(array("contact"), dtype=bool),
        feet=np.asarray(array("feet"), dtype=float),
        com=np.asarray(array("com"), dtype=float),
        joint_names=_names(get("joint_names")),
        foot_names=_names(get("foot_names")),
        mu=float(np.asarray(mu)) if mu is not None else float("nan"),
        terrain=terrain,
    )


def quaternion_to_rpy(quat_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    """Roll, pitch, yaw [rad] (ZYX convention) of ``[..., 4]`` unit quaternions ``(x, y, z, w)``."""
    x, y, z, w = np.moveaxis(np.asarray(quat_xyzw, dtype=float), -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def swing_intervals(
    t: NDArray[np.float64], contact: NDArray[np.bool_]
) -> list[tuple[float, float]]:
    """``(start, end)`` times [s] of the runs where ``contact`` is False (the swings of a foot)."""
    swing = ~np.asarray(contact, dtype=bool)
    runs: list[tuple[float, float]] = []
    k = 0
    while k < len(swing):
        if swing[k]:
            j = k
            while j + 1 < len(swing) and swing[j + 1]:
                j += 1
            start = t[k - 1] if k > 0 else t[k]
            end = t[j + 1] if j + 1 < len(t) else t[j]
            runs.append((float(start), float(end)))
            k = j + 1
        else:
            k += 1
    return runs
