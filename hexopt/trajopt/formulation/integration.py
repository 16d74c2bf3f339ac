"""The integration rule between knots: the stage-wise "gap" rows.

Constant tangent-space acceleration over each interval.
"""

from __future__ import annotations

from typing import Any

from hexopt.trajopt.formulation.quantities import IntervalQuantities
from hexopt.trajopt.formulation.term import Constraint, Dims, ProblemData, RowBound


def tangent_names(joint_names: list[str] | tuple[str, ...]) -> list[str]:
    """Names of the ``nv`` tangent components."""
    return ["base x", "base y", "base z", "base rx", "base ry", "base rz", *joint_names]


class IntegrationQ(Constraint):
    """``δ_{k+1} − chart(integrate(q_k, v_k Δt + a_k Δt²/2)) = 0`` [m, rad]."""

    name = "integration_q"
    unit = "m|rad"
    scale = 1e-7
    gap = True

    def size(self, dims: Dims) -> int:
        """``nv`` rows."""
        return dims.nv

    def rows(self, x: IntervalQuantities) -> Any:
        """Chart coordinates of the next knot minus the integrated ones."""
        return x.integration_q

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Equalities on every interval."""
        return [
            RowBound(j, 0.0, 0.0, n) for j, n in enumerate(tangent_names(data.robot.joint_names))
        ]


class IntegrationV(Constraint):
    """``v_{k+1} − v_k − a_k Δt = 0`` [m/s, rad/s]."""

    name = "integration_v"
    unit = "m/s|rad/s"
    scale = 1e-7
    gap = True

    def size(self, dims: Dims) -> int:
        """``nv`` rows."""
        return dims.nv

    def rows(self, x: IntervalQuantities) -> Any:
        """Velocity of the next knot minus the integrated one."""
        return x.v1 - x.v0 - x.a0 * x.dt

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Equalities on every interval."""
        return [
            RowBound(j, 0.0, 0.0, n) for j, n in enumerate(tangent_names(data.robot.joint_names))
        ]
