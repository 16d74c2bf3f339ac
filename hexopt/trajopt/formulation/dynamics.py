"""Knot constraints on the rigid-body dynamics: the unactuated base rows and the joint torques."""

from __future__ import annotations

from typing import Any

import numpy as np

from hexopt.trajopt.formulation.quantities import KnotQuantities, limits
from hexopt.trajopt.formulation.term import Constraint, Dims, ProblemData, RowBound

BASE_AXES = ("base fx", "base fy", "base fz", "base mx", "base my", "base mz")


class DynamicsBase(Constraint):
    r"""The 6 base rows of ``RNEA(q, v, a) − Σ Jᵢᵀ fᵢ`` vanish (full rigid-body dynamics).

    Rows in units of ``m·g``: :math:`\tau_{0:6} / (m g) = 0` at every knot.
    """

    name = "dynamics_base"
    unit = "m·g"

    def size(self, dims: Dims) -> int:
        """Six rows (Pinocchio: linear then angular, base frame)."""
        return 6

    def rows(self, x: KnotQuantities) -> Any:
        """Base rows of the inverse dynamics over ``m·g``."""
        return x.tau[:6] / x.weight

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Equalities at every knot."""
        return [RowBound(j, 0.0, 0.0, axis) for j, axis in enumerate(BASE_AXES)]


class TorqueLimits(Constraint):
    """Joint rows of the inverse dynamics within the URDF effort limits times ``tau_scale``.

    Rows: ``τⱼ / τⱼ,max`` in ``[−tau_scale, tau_scale]`` at every knot.
    """

    name = "torque_limits"
    unit = "of URDF limit"
    relaxation = 1e-2

    def size(self, dims: Dims) -> int:
        """One row per joint."""
        return dims.nj

    def rows(self, x: KnotQuantities) -> Any:
        """Joint torques over their limits."""
        return x.tau[6:] / limits(np.asarray(x.robot.tau_max))

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Every joint at every knot."""
        s = data.options.tau_scale
        return [RowBound(j, -s, s, name) for j, name in enumerate(data.robot.joint_names)]
