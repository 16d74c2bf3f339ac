"""Numerical inverse kinematics of one leg with Pinocchio (bounded least squares).

Used for legs the closed form does not cover (not 3 joints, non-parallel knee axes, prismatic
joints). The base is held at the identity so targets are in the base frame. Each target is
tried from the nominal posture, the middle of the limits and a few fixed pseudo-random starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from hexopt.robot.legs import Leg

REACH_TOLERANCE = 1e-6  # [m] residual below which a solution counts as exact
MAX_ITERATIONS = 100
POLISH_STEPS = 10
POLISH_TOLERANCE = 1e-12  # [m]
RANDOM_STARTS = 8


@dataclass
class NumericalLegIK:
    """Bounded least-squares IK of one leg (Pinocchio kinematics, scipy trust-region).

    Args:
        model: The robot's Pinocchio model (free-flyer root).
        leg: The leg.
        lower, upper: The leg's joint limits [rad or m].
        nominal: Nominal joint values (first start, tie-breaker) [rad or m].

    """

    model: pin.Model
    leg: Leg
    lower: np.ndarray
    upper: np.ndarray
    nominal: np.ndarray
    _data: pin.Data = field(init=False, repr=False)
    _starts: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._data = self.model.createData()
        rng = np.random.default_rng(0)
        lo = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, np.pi)
        randoms = rng.uniform(lo, hi, size=(RANDOM_STARTS, self.leg.dof))
        self._starts = np.vstack([self.nominal, 0.5 * (lo + hi), randoms])

    def _foot(self, q: np.ndarray, joints: np.ndarray) -> np.ndarray:
        q[self.leg.q_indices] = joints
        pin.framesForwardKinematics(self.model, self._data, q)
        return self._data.oMf[self.leg.foot_frame_id].translation.copy()

    def forward(self, joints: np.ndarray) -> np.ndarray:
        """Foot position [3] in the base frame for the leg's joint values."""
        return self._foot(pin.neutral(self.model), np.asarray(joints, float))

    def _jacobian(self, q: np.ndarray, joints: np.ndarray) -> np.ndarray:
        q[self.leg.q_indices] = joints
        pin.computeJointJacobians(self.model, self._data, q)
        jac = pin.getFrameJacobian(
            self.model, self._data, self.leg.foot_frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return jac[:3, self.leg.v_indices]

    def _descend(self, target: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, float]:
        """Bounded least squares (trust-region reflective) from ``start``."""
        q = pin.neutral(self.model)
        lo, hi = self.lower, self.upper
        x0 = np.clip(start, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))
        solution = least_squares(
            lambda x: self._foot(q, x) - target,
            x0,
            jac=lambda x: self._jacobian(q, x),
            bounds=(lo, hi),
            method="trf",
            xtol=1e-14,
            ftol=1e-14,
            gtol=1e-14,
            max_nfev=MAX_ITERATIONS,
        )
        joints = np.clip(solution.x, lo, hi)
        for _ in range(POLISH_STEPS):  # Gauss-Newton (least norm) to full precision
            error = target - self._foot(q, joints)
            if np.linalg.norm(error) < POLISH_TOLERANCE:
                break
            step = np.linalg.lstsq(self._jacobian(q, joints), error, rcond=None)[0]
            joints = np.clip(joints + step, lo, hi)
        return joints, float(np.linalg.norm(target - self._foot(q, joints)))

    def solve_one(self, target: np.ndarray) -> tuple[np.ndarray, bool, float]:
        """``(joints, reachable, error [m])`` for one foot target [3] in the base frame."""
        best: tuple[np.ndarray, float] | None = None
        for start in self._starts:
            joints, error = self._descend(np.asarray(target, float), start)
            if best is None or error < best[1] - 1e-12:
                best = (joints, error)
            if error < REACH_TOLERANCE:
                break
        assert best is not None
        return best[0], best[1] < REACH_TOLERANCE, best[1]

    def solve(self, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(q [N, k], reachable [N], error [N])`` for foot targets [N, 3] (base frame)."""
        targets = np.atleast_2d(np.asarray(targets, float))
        results = [self.solve_one(t) for t in targets]
        return (
            np.array([r[0] for r in results]).reshape(len(targets), self.leg.dof),
            np.array([r[1] for r in results], dtype=bool),
            np.array([r[2] for r in results]),
        )
