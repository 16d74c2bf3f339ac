"""Rotations and angles of body poses, vectorised (ZYX convention, base → world)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def wrap_angle(angle: NDArray[np.float64] | float) -> Any:
    """Angle(s) wrapped to ``[-π, π)`` [rad]."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def rotation_zyx(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)`` (base → world)."""
    return pose_rotations(np.array([[0.0, 0.0, 0.0, yaw, roll, pitch]]))[0]


def pose_rotations(body: NDArray[np.float64]) -> NDArray[np.float64]:
    """``[B, 3, 3]`` rotations ``Rz(yaw) Ry(pitch) Rx(roll)`` of poses ``[B, 6]``.

    A pose is ``(x, y, z, yaw, roll, pitch)`` [m, rad].
    """
    cy, sy = np.cos(body[:, 3]), np.sin(body[:, 3])
    cr, sr = np.cos(body[:, 4]), np.sin(body[:, 4])
    cp, sp = np.cos(body[:, 5]), np.sin(body[:, 5])
    out = np.empty((len(body), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = (
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
    )
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = (
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
    )
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = -sp, cp * sr, cp * cr
    return out


def planar_rotations(yaw: NDArray[np.float64]) -> NDArray[np.float64]:
    """``[..., 2, 2]`` planar rotations by ``yaw`` [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
