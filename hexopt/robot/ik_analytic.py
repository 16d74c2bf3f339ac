r"""Closed-form inverse kinematics of 3-DoF legs: one hip joint, then two parallel joints.

Applies to the hexapod (yaw–pitch–pitch) and to the usual quadruped legs (roll–pitch–pitch,
with a lateral hip offset). With all joints at zero, let :math:`p_1, p_2, p_3` be the joint
origins, :math:`p_f` the foot point, :math:`a_1 \perp u = a_2 \parallel a_3` the axes (base
frame). The foot's offset along the rotated :math:`u` is invariant,
:math:`(p - p_1)\cdot R_1(q_1) u = (p_f - p_1)\cdot u`, which fixes :math:`q_1` (two branches);
what remains is a planar two-link problem about :math:`u` (two knee branches). Of the four
candidates the one within the joint limits closest to the nominal posture is returned.
Everything is vectorised over targets with numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import pinocchio as pin

from hexopt.robot.joints import joint_kind
from hexopt.robot.legs import Leg

AXIS_TOLERANCE = 1e-9
REACH_TOLERANCE = 1e-6  # [m] residual below which a solution counts as exact
LIMIT_TOLERANCE = 1e-9  # [rad]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis (broadcasting), without ``np.cross``'s overhead."""
    a = np.asarray(a)
    b = np.asarray(b)
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _rotate(axis: np.ndarray, angle: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rotate ``vectors`` [N, 3] about the unit ``axis`` by ``angle`` [N] (Rodrigues)."""
    c = np.cos(angle)[:, None]
    s = np.sin(angle)[:, None]
    cross = _cross(axis, vectors)
    dot = vectors @ axis
    return vectors * c + cross * s + np.outer(dot, axis) * (1 - c)


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class AnalyticLegIK:
    """Closed-form IK of one yaw/roll–pitch–pitch leg, in the base frame.

    Args:
        p1: First joint origin [m]. p2, p3: second and third joint origins [m] (all zero angles).
        pf: Foot point with all joints at zero [m].
        a1: First joint axis. u: Second joint axis. s3: +1 if the third axis equals u, else -1.
        lower, upper: Joint limits [rad]. nominal: Nominal joint angles [rad].

    """

    p1: np.ndarray
    p2: np.ndarray
    p3: np.ndarray
    pf: np.ndarray
    a1: np.ndarray
    u: np.ndarray
    s3: float
    lower: np.ndarray
    upper: np.ndarray
    nominal: np.ndarray

    @staticmethod
    def from_model(
        model: pin.Model, leg: Leg, lower: np.ndarray, upper: np.ndarray, nominal: np.ndarray
    ) -> AnalyticLegIK | None:
        """Build the solver for ``leg``, or None when the closed form does not apply to it."""
        if leg.dof != 3:
            return None
        kinds = [joint_kind(model, j) for j in leg.joint_ids]
        if any(k.kind != "revolute" for k in kinds):
            return None
        placement = pin.SE3.Identity()
        origins, axes = [], []
        for joint_id, kind in zip(leg.joint_ids, kinds):
            placement = placement * model.jointPlacements[joint_id]
            origins.append(placement.translation.copy())
            axes.append(placement.rotation @ kind.axis)
        foot = placement * model.frames[leg.foot_frame_id].placement
        a1, u, a3 = axes
        if abs(a1 @ u) > AXIS_TOLERANCE or np.linalg.norm(_cross(u, a3)) > AXIS_TOLERANCE:
            return None
        return AnalyticLegIK(
            p1=origins[0],
            p2=origins[1],
            p3=origins[2],
            pf=foot.translation.copy(),
            a1=a1,
            u=u,
            s3=float(np.sign(u @ a3)),
            lower=np.asarray(lower, float),
            upper=np.asarray(upper, float),
            nominal=np.asarray(nominal, float),
        )

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Foot positions [N, 3] in the base frame for joint angles ``q`` [N, 3] [rad]."""
        q = np.atleast_2d(q)
        n = len(q)
        l2 = np.broadcast_to(self.pf - self.p3, (n, 3))
        inner = (self.p3 - self.p2) + _rotate(self.u, self.s3 * q[:, 2], l2)
        leg = (self.p2 - self.p1) + _rotate(self.u, q[:, 1], inner)
        return self.p1 + _rotate(self.a1, q[:, 0], leg)

    @cached_property
    def _constants(self) -> dict[str, Any]:
        """Target-independent quantities: hip offset, in-plane basis and link vectors."""
        u = self.u
        l1 = self.p3 - self.p2
        l1 = l1 - (l1 @ u) * u
        l2 = self.pf - self.p3
        l2 = l2 - (l2 @ u) * u
        seed = l1 if np.linalg.norm(l1) > 1e-12 else np.cross(u, np.eye(3)[np.argmin(np.abs(u))])
        e1 = seed / np.linalg.norm(seed)
        e2 = np.cross(u, e1)
        link1 = np.array([l1 @ e1, l1 @ e2])
        link2 = np.array([l2 @ e1, l2 @ e2])
        return {
            "w": (self.pf - self.p1) @ u,
            "a1xu": np.cross(self.a1, u),
            "basis": np.column_stack([e1, e2]),
            "link1": link1,
            "link2": link2,
            "a3": link1 @ link2,
            "b3": link1[1] * link2[0] - link1[0] * link2[1],
            "c3": link1 @ link1 + link2 @ link2,
        }

    def _hip_branches(self, d: np.ndarray) -> np.ndarray:
        k = self._constants
        a = d @ self.u
        b = d @ k["a1xu"]
        rho = np.maximum(np.hypot(a, b), 1e-300)
        spread = np.arccos(np.clip(k["w"] / rho, -1.0, 1.0))
        phi = np.arctan2(b, a)
        return np.stack([phi + spread, phi - spread], axis=1)

    def _planar(self, d: np.ndarray, q1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Knee branches ``theta3`` [N, 2] and matching ``q2`` [N, 2] for hip angles ``q1``."""
        k = self._constants
        r = (_rotate(self.a1, -q1, d) - (self.p2 - self.p1)) @ k["basis"]  # [N, 2] in-plane
        c = 0.5 * (np.einsum("ij,ij->i", r, r) - k["c3"])
        spread = np.arccos(np.clip(c / max(np.hypot(k["a3"], k["b3"]), 1e-300), -1.0, 1.0))
        centre = np.arctan2(k["b3"], k["a3"])
        theta3 = np.stack([centre + spread, centre - spread], axis=1)
        cos, sin = np.cos(theta3), np.sin(theta3)
        (x1, y1), (x2, y2) = k["link1"], k["link2"]
        ex = x1 + cos * x2 - sin * y2  # e = link1 + R(theta3) link2, [N, 2] per branch
        ey = y1 + sin * x2 + cos * y2
        rx, ry = r[:, :1], r[:, 1:]
        q2 = np.arctan2(ex * ry - ey * rx, ex * rx + ey * ry)
        return theta3, q2

    def solve(self, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """IK for foot targets [N, 3] in the base frame [m].

        Returns:
            ``(q [N, 3] rad, reachable [N] bool, error [N] m)``; unreachable targets get the
            candidate closest to the target (joint angles clipped to the limits).

        """
        targets = np.atleast_2d(np.asarray(targets, dtype=float))
        n = len(targets)
        d = targets - self.p1
        candidates = np.empty((n, 4, 3))
        for i, q1 in enumerate(self._hip_branches(d).T):
            theta3, q2 = self._planar(d, q1)
            for k in range(2):
                candidates[:, 2 * i + k] = np.stack([q1, q2[:, k], self.s3 * theta3[:, k]], 1)
        candidates = self.nominal + _wrap(candidates - self.nominal)
        inside = np.all(
            (candidates >= self.lower - LIMIT_TOLERANCE)
            & (candidates <= self.upper + LIMIT_TOLERANCE),
            axis=2,
        )
        clipped = np.clip(candidates, self.lower, self.upper)
        feet = self.forward(clipped.reshape(-1, 3)).reshape(n, 4, 3)
        error = np.linalg.norm(feet - targets[:, None, :], axis=2)
        exact = inside & (error < REACH_TOLERANCE)
        distance = np.sum((clipped - self.nominal) ** 2, axis=2)
        score = np.where(exact, distance, 1e6 + error * 1e3 + distance)
        best = np.argmin(score, axis=1)
        rows = np.arange(n)
        return clipped[rows, best], exact[rows, best], error[rows, best]
