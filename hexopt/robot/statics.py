r"""Static stance: vertical foot forces that hold the robot still and the joint torques they need.

For a configuration ``q`` at rest (``v = a = 0``) on flat ground, the vertical forces
:math:`f_i` of the stance feet solve the six base rows of

.. math:: \mathrm{RNEA}(q, 0, 0) = \sum_i J_i(q)^\top f_i\, e_z

in the least-norm sense (exact for three or more feet around the CoM); the joint rows of
:math:`\mathrm{RNEA}(q, 0, 0) - \sum_i J_i^\top f_i e_z` are the static torques.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hexopt.errors import ConfigError
from hexopt.robot.robot import Robot


@dataclass(frozen=True)
class StaticStance:
    """Result of :func:`static_stance`.

    Args:
        stance: Legs on the ground.
        forces: Vertical force per stance foot [N].
        torques: Joint torques [nj] [N m].
        base_residual: Norm of the unbalanced base wrench [N, N m] (0 when the stance holds).
        torque_ratio: ``|torques| / tau_max`` per joint [-].

    """

    stance: tuple[str, ...]
    forces: np.ndarray
    torques: np.ndarray
    base_residual: float
    torque_ratio: np.ndarray

    @property
    def feasible(self) -> bool:
        """Balanced, all forces pushing (>= 0) and every torque within its limit."""
        return bool(
            self.base_residual < 1e-6
            and np.all(self.forces >= 0)
            and np.all(self.torque_ratio <= 1)
        )


def static_stance(robot: Robot, q: np.ndarray, stance: Sequence[str]) -> StaticStance:
    """Vertical stance forces and joint torques holding ``robot`` still at ``q``.

    Raises:
        ConfigError: no stance leg, or an unknown leg name.

    """
    if not stance:
        raise ConfigError("stance", list(stance), "needs at least one leg on the ground")
    model = robot.model
    data = robot.data()
    q = np.asarray(q, dtype=float)
    zero = np.zeros(model.nv)
    gravity_tau = pin.rnea(model, data, q, zero, zero).copy()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    columns = []
    for leg in stance:
        frame = robot.leg(leg).foot_frame_id
        jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        columns.append(jac.T @ np.array([0.0, 0.0, 1.0]))
    generalized = np.array(columns).T  # [nv, n_stance]
    forces, *_ = np.linalg.lstsq(generalized[:6], gravity_tau[:6], rcond=None)
    tau = gravity_tau - generalized @ forces
    with np.errstate(divide="ignore"):
        ratio = np.abs(tau[6:]) / robot.tau_max
    return StaticStance(
        stance=tuple(stance),
        forces=forces,
        torques=tau[6:],
        base_residual=float(np.linalg.norm(tau[:6])),
        torque_ratio=ratio,
    )
