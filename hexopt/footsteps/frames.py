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


def fit_to_feet(
    body: NDArray[np.float64], feet: NDArray[np.float64], body_height: float, max_tilt: float
) -> None:
    """Fill height, roll and pitch of poses ``body [B, 6]`` (in place) from the feet.

    The body is parallel to the plane fitted through ``feet`` (tilt clipped to
    ``max_tilt`` [rad]), its height ``body_height`` above that plane, lowered by half the depth
    of the lowest foot below the plane (a leg reaches further up than down).
    """
    design = np.column_stack([feet[:, 0], feet[:, 1], np.ones(len(feet))])
    normal = design.T @ design
    if abs(np.linalg.det(normal)) < 1e-12:
        a, b, c = 0.0, 0.0, float(feet[:, 2].mean())
    else:
        a, b, c = np.linalg.solve(normal, design.T @ feet[:, 2])
    low = min(0.0, float((feet[:, 2] - design @ np.array([a, b, c])).min()))
    yaw = body[:, 3]
    slope_x = a * np.cos(yaw) + b * np.sin(yaw)
    slope_y = -a * np.sin(yaw) + b * np.cos(yaw)
    body[:, 2] = a * body[:, 0] + b * body[:, 1] + c + body_height + 0.5 * low
    body[:, 4] = np.clip(np.arctan(slope_y), -max_tilt, max_tilt)
    body[:, 5] = np.clip(-np.arctan(slope_x), -max_tilt, max_tilt)
