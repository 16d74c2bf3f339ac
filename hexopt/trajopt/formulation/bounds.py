"""Bounds on the decision variables, one class per kind (applied in the formulation's order)."""

from __future__ import annotations

import numpy as np

from hexopt.trajopt.formulation.integration import tangent_names
from hexopt.trajopt.formulation.term import INF, ProblemData, VariableBound, VariableBox

ROTATION_BOUND = 1.0  # [rad] largest orientation change from the guess (keeps the chart valid)


def _free(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.full(n, -INF), np.full(n, INF)


class BaseRotationBound(VariableBound):
    """The base orientation stays within ±1 rad of the guess (the chart stays valid) [rad]."""

    name = "base_rotation_bound"
    component = "delta"
    unit = "rad"

    def box(self, data: ProblemData, k: int) -> VariableBox:
        """The three rotation coordinates of ``δ``."""
        lo, hi = _free(data.robot.nv)
        lo[3:6], hi[3:6] = -ROTATION_BOUND, ROTATION_BOUND
        return VariableBox(lo, hi, tangent_names(data.robot.joint_names))


class JointPositionLimits(VariableBound):
    """URDF joint position limits, as bounds on the chart coordinates about the guess [rad]."""

    name = "joint_position_limits"
    component = "delta"
    unit = "rad"
    relaxation = 1e-3

    def box(self, data: ProblemData, k: int) -> VariableBox:
        """The joint coordinates of ``δ``."""
        r = data.robot
        lo, hi = _free(r.nv)
        q_ref = data.guess.q[k]
        lo[6:], hi[6:] = np.asarray(r.q_lower) - q_ref[7:], np.asarray(r.q_upper) - q_ref[7:]
        return VariableBox(lo, hi, tangent_names(r.joint_names))


class JointVelocityLimits(VariableBound):
    """URDF joint velocity limits times ``velocity_scale`` [rad/s].

    They hold between the knots too, by construction: over an interval the velocity
    ``v_k + a_k s`` is linear in time, so it stays between its (bounded) values at both knots.
    """

    name = "joint_velocity_limits"
    component = "v"
    unit = "rad/s"
    relaxation = 1e-3

    def box(self, data: ProblemData, k: int) -> VariableBox:
        """The joint rates."""
        r = data.robot
        lo, hi = _free(r.nv)
        v_lim = np.asarray(r.v_max) * data.options.velocity_scale
        lo[6:], hi[6:] = -v_lim, v_lim
        return VariableBox(lo, hi, tangent_names(r.joint_names))


class RestAtEnds(VariableBound):
    """Start at rest (``v = 0``) and end at rest (``v = 0``) [m/s, rad/s]."""

    name = "rest_at_ends"
    component = "v"
    unit = "m/s|rad/s"

    def box(self, data: ProblemData, k: int) -> VariableBox | None:
        """All velocities at the first and last knot (with ``rest_at_ends``)."""
        if not data.options.rest_at_ends or k not in (0, data.schedule.n - 1):
            return None
        nv = data.robot.nv
        return VariableBox(np.zeros(nv), np.zeros(nv), tangent_names(data.robot.joint_names))


class StillAtEnd(VariableBound):
    """End at rest: zero acceleration at the last knot [m/s², rad/s²]."""

    name = "rest_at_ends"
    component = "a"
    unit = "m/s²|rad/s²"

    def box(self, data: ProblemData, k: int) -> VariableBox | None:
        """All accelerations at the last knot (with ``rest_at_ends``)."""
        if not data.options.rest_at_ends or k != data.schedule.n - 1:
            return None
        nv = data.robot.nv
        return VariableBox(np.zeros(nv), np.zeros(nv), tangent_names(data.robot.joint_names))


class SwingForceZero(VariableBound):
    """Feet that are not loaded at a knot (in the air, or lifting off) carry no force [m·g]."""

    name = "swing_force_zero"
    component = "f"
    unit = "m·g"

    def box(self, data: ProblemData, k: int) -> VariableBox:
        """Zero on the feet not loaded at ``k``."""
        loaded = np.repeat(data.schedule.loaded[k], 3)
        lo, hi = np.where(loaded, -INF, 0.0), np.where(loaded, INF, 0.0)
        names = [f"{leg} {c}" for leg in data.robot.leg_names for c in "xyz"]
        return VariableBox(lo, hi, names)
