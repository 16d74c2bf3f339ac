"""The cost terms of the walking NLP, one class each (weights: :class:`CostWeights` by name).

Each term is ``||r||²`` of its weighted residual ``r``; knot terms are averaged over the knots,
the interval term over the duration. The residuals also give the Gauss–Newton Hessian.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from hexopt.trajopt.formulation.parameters import STANCE_COST_MASK, SWING_MASK, SWING_REFERENCE
from hexopt.trajopt.formulation.quantities import (
    IntervalQuantities,
    KnotQuantities,
    limits,
    per_foot,
)
from hexopt.trajopt.formulation.term import Cost


class Torque(Cost):
    """Joint torques over their effort limits."""

    name = "torque"

    def unweighted(self, x: KnotQuantities) -> Any:
        """``τⱼ / τⱼ,max``."""
        return x.tau[6:] / limits(x.robot.tau_max)


class JointVelocity(Cost):
    """Joint rates over their (scaled) velocity limits."""

    name = "joint_velocity"

    def unweighted(self, x: KnotQuantities) -> Any:
        """``q̇ⱼ / q̇ⱼ,max``."""
        return x.v[6:] / limits(np.asarray(x.robot.v_max) * self.options.velocity_scale)


class Acceleration(Cost):
    """Tangent-space accelerations (regularisation) [m/s², rad/s²]."""

    name = "acceleration"

    def unweighted(self, x: KnotQuantities) -> Any:
        """``a``."""
        return x.a


class Posture(Cost):
    """Joint angles minus the standing posture [rad]."""

    name = "posture"

    def unweighted(self, x: KnotQuantities) -> Any:
        """``qⱼ − qⱼ,nominal``."""
        return x.q[7:] - ca.DM(x.robot.standing_configuration()[7:])


class BodyLevel(Cost):
    """Roll and pitch of the base (``qx, qy`` of its quaternion)."""

    name = "body_level"

    def unweighted(self, x: KnotQuantities) -> Any:
        """``(qx, qy)``."""
        return x.q[3:5]


class BodyTracking(Cost):
    """Base pose minus the plan's (the chart reference) [m, rad]."""

    name = "body_tracking"

    def unweighted(self, x: KnotQuantities) -> Any:
        """The base part of ``δ``."""
        return x.delta[:6]


class StanceVelocity(Cost):
    """Velocity of stance feet after their touch-down knot [m/s]."""

    name = "stance_velocity"
    parameters = (STANCE_COST_MASK,)

    def unweighted(self, x: KnotQuantities) -> Any:
        """Masked foot velocities."""
        return per_foot(x.p["stance_cost_mask"]) * x.foot_velocities


class SwingTracking(Cost):
    """Swing feet minus the plan's swing arc [m]."""

    name = "swing_tracking"
    parameters = (SWING_MASK, SWING_REFERENCE)

    def unweighted(self, x: KnotQuantities) -> Any:
        """Masked foot position errors."""
        return per_foot(x.p["swing_mask"]) * (x.feet - x.p["swing_reference"])


class ForceRate(Cost):
    r"""Change of the contact forces over an interval [m·g/√s].

    Along the path ``f_k → g_1 → … → g_m → f_{k+1}`` through the dynamics samples
    (:mod:`~hexopt.trajopt.formulation.samples`), each step over ``Δt/m``:
    :math:`\sum_j \lVert g_j - g_{j-1} \rVert^2 / (\Delta t / m)`; without samples
    ``||f_{k+1} − f_k||² / Δt``. A linear path costs the same whatever ``m``.
    """

    name = "force_rate"

    def unweighted(self, x: IntervalQuantities) -> Any:
        """Successive force differences over the root of their step."""
        path = [x.f0, *x.g0, x.f1]
        step = x.dt / max(len(x.g0), 1)
        return ca.vertcat(*[(b - a) / ca.sqrt(step) for a, b in zip(path, path[1:])])
