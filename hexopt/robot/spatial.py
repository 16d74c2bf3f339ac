r"""CasADi spatial algebra for the symbolic twin (same conventions as Pinocchio).

Transforms are pairs ``(R, p)`` (3×3, 3×1) mapping child to parent coordinates. Motions are
``(v, w)`` (linear at the frame origin, angular) and forces ``(f, n)`` (force, moment about the
origin), both in local coordinates. Quaternions are ``[x, y, z, w]``.
Functions take numpy constants or CasADi SX/MX alike.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

Expr = Any  # casadi.SX | casadi.MX | numpy.ndarray
SMALL_ANGLE2 = 1e-12  # [rad^2] below this the series expansions of exp/log are used


def skew(v: Expr) -> Expr:
    """Cross-product matrix ``[v]x`` of a 3-vector."""
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def quat_to_rot(quat: Expr) -> Expr:
    """Rotation matrix of a unit quaternion ``[x, y, z, w]`` (Eigen's formula)."""
    x, y, z, w = quat[0], quat[1], quat[2], quat[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def axis_rotation(axis: np.ndarray, angle: Expr) -> Expr:
    """Rotation by ``angle`` about the constant unit ``axis`` (exact zeros kept for x, y, z)."""
    c, s = ca.cos(angle), ca.sin(angle)
    if np.count_nonzero(axis) == 1:
        k = int(np.flatnonzero(axis)[0])
        s = s * float(np.sign(axis[k]))
        i, j = [m for m in range(3) if m != k]
        rows = [[0.0] * 3 for _ in range(3)]
        rows[k][k] = 1.0
        rows[i][i], rows[j][j] = c, c
        rows[i][j], rows[j][i] = -s if (j - i) % 3 == 1 else s, s if (j - i) % 3 == 1 else -s
        return ca.vertcat(*[ca.horzcat(*row) for row in rows])
    k = skew(axis)
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def compose(a: tuple[Expr, Expr], b: tuple[Expr, Expr]) -> tuple[Expr, Expr]:
    """Compose transforms ``(R, p)``: ``a * b``."""
    return a[0] @ b[0], a[1] + a[0] @ b[1]


def motion_inverse_act(m: tuple[Expr, Expr], v: Expr, w: Expr) -> tuple[Expr, Expr]:
    """Express the parent-frame motion ``(v, w)`` in the child frame of ``m``."""
    rt = m[0].T
    return rt @ (v - ca.cross(m[1], w)), rt @ w


def force_act(m: tuple[Expr, Expr], f: Expr, n: Expr) -> tuple[Expr, Expr]:
    """Express the child-frame force ``(f, n)`` in the parent frame of ``m``."""
    rf = m[0] @ f
    return rf, m[0] @ n + ca.cross(m[1], rf)


def motion_cross(v: Expr, w: Expr, v2: Expr, w2: Expr) -> tuple[Expr, Expr]:
    """Motion cross product ``(v, w) x (v2, w2)``."""
    return ca.cross(w, v2) + ca.cross(v, w2), ca.cross(w, w2)


def force_cross(v: Expr, w: Expr, f: Expr, n: Expr) -> tuple[Expr, Expr]:
    """Dual cross product ``(v, w) x* (f, n)``."""
    return ca.cross(w, f), ca.cross(w, n) + ca.cross(v, f)


def inertia_times(
    mass: float, com: np.ndarray, inertia: np.ndarray, v: Expr, w: Expr
) -> tuple[Expr, Expr]:
    """Spatial inertia (mass, CoM, rotational inertia about the CoM) times motion ``(v, w)``."""
    vc = v + ca.cross(w, com)
    linear = mass * vc
    return linear, inertia @ w + ca.cross(com, linear)


def _safe_sqrt(x2: Expr) -> Expr:
    return ca.sqrt(ca.if_else(x2 < SMALL_ANGLE2, 1.0, x2))


def quat_multiply(a: Expr, b: Expr) -> Expr:
    """Hamilton product of quaternions ``[x, y, z, w]``."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return ca.vertcat(aw * bv + bw * av + ca.cross(av, bv), aw * bw - ca.dot(av, bv))


def quat_exp(w: Expr) -> Expr:
    """Map the rotation vector ``w`` [rad] to its unit quaternion."""
    t2 = ca.dot(w, w)
    t = _safe_sqrt(t2)
    small = t2 < SMALL_ANGLE2
    k = ca.if_else(small, 0.5 - t2 / 48, ca.sin(t / 2) / t)
    return ca.vertcat(k * w, ca.if_else(small, 1 - t2 / 8, ca.cos(t / 2)))


def se3_left_jacobian(w: Expr) -> Expr:
    """``V(w)`` with ``exp6(v, w).translation = V(w) v`` (SO(3) left Jacobian)."""
    t2 = ca.dot(w, w)
    t = _safe_sqrt(t2)
    small = t2 < SMALL_ANGLE2
    a = ca.if_else(small, 0.5 - t2 / 24, (1 - ca.cos(t)) / t2)
    b = ca.if_else(small, 1.0 / 6 - t2 / 120, (t - ca.sin(t)) / (t2 * t))
    k = skew(w)
    return np.eye(3) + a * k + b * (k @ k)


def quat_log(quat: Expr) -> Expr:
    """Rotation vector [rad] of the unit quaternion ``[x, y, z, w]`` (shortest rotation)."""
    sign = ca.if_else(quat[3] < 0, -1.0, 1.0)
    vec = sign * quat[:3]
    w = sign * quat[3]
    s2 = ca.dot(vec, vec)
    s = _safe_sqrt(s2)
    theta = 2 * ca.atan2(s, w)
    k = ca.if_else(s2 < SMALL_ANGLE2, 2 / w * (1 - s2 / (3 * w * w)), theta / s)
    return k * vec


def se3_left_jacobian_inverse(w: Expr) -> Expr:
    """``V(w)^-1``, the inverse of :func:`se3_left_jacobian`."""
    t2 = ca.dot(w, w)
    t = _safe_sqrt(t2)
    small = t2 < SMALL_ANGLE2
    c = ca.if_else(small, 1.0 / 12 + t2 / 720, (1 - t * ca.sin(t) / (2 * (1 - ca.cos(t)))) / t2)
    k = skew(w)
    return np.eye(3) - 0.5 * k + c * (k @ k)
