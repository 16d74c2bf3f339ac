"""Knot constraints of the stance feet: foothold, rest at touch-down, friction, normal force.

Stance feet stay on their footholds, are at rest when they land, and push inside the friction
cone with a minimum normal force.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

from hexopt.trajopt.formulation.parameters import (
    CONTACT_NORMALS,
    CONTACT_TANGENTS_1,
    CONTACT_TANGENTS_2,
    FRICTION_COEFFICIENT,
)
from hexopt.trajopt.formulation.quantities import KnotQuantities
from hexopt.trajopt.formulation.term import INF, Constraint, Dims, ProblemData, RowBound
from hexopt.trajopt.schedule import touchdown

AXES = "xyz"


class StancePosition(Constraint):
    """Stance feet at their footholds [m] at every knot they are down.

    Equalities, or a band of ``stance_position_tolerance`` about the foothold when that is
    positive (these rows involve the knot's state only; fatrop's Riccati recursion cannot
    eliminate them as equalities, see :mod:`hexopt.trajopt.backends.fatrop_`).
    """

    name = "stance_position"
    unit = "m"

    def size(self, dims: Dims) -> int:
        """Three rows per foot."""
        return 3 * dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """Foot positions ``[3 nf]``."""
        return x.feet

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Equal to the foothold for feet in contact."""
        s = data.schedule
        band = data.options.stance_position_tolerance
        out = []
        for i, leg in enumerate(data.robot.leg_names):
            if s.contact[k, i]:
                for c in range(3):
                    hold = float(s.footholds[k, i, c])
                    out.append(RowBound(3 * i + c, hold - band, hold + band, f"{leg} {AXES[c]}"))
        return out


class StanceVelocity(Constraint):
    """Stance feet at rest [m/s] at their touch-down knot.

    Later stance knots follow from the fixed positions and the integration rule up to O(Δt³)
    terms and are asked in the cost (:class:`~hexopt.trajopt.formulation.costs.StanceVelocity`):
    imposing them here too makes the constraint Jacobian nearly rank deficient. The ends are
    left out when ``rest_at_ends`` fixes all velocities there already.
    """

    name = "stance_velocity"
    unit = "m/s"

    def size(self, dims: Dims) -> int:
        """Three rows per foot."""
        return 3 * dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """Foot velocities ``[3 nf]``."""
        return x.foot_velocities

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Zero for feet touching down at ``k``."""
        s = data.schedule
        if data.options.rest_at_ends and k in (0, s.n - 1):
            return []
        out = []
        for i, leg in enumerate(data.robot.leg_names):
            if s.contact[k, i] and touchdown(s, k, i):
                out += [RowBound(3 * i + c, 0.0, 0.0, f"{leg} {AXES[c]}") for c in range(3)]
        return out


class MinNormalForce(Constraint):
    """Normal force of every loaded foot at least ``min_normal_force`` [N] (rows in ``m·g``)."""

    name = "min_normal_force"
    unit = "m·g"
    relaxation = 1e-3
    parameters = (CONTACT_NORMALS,)

    def size(self, dims: Dims) -> int:
        """One row per foot."""
        return dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """Force along the terrain normal at the foothold."""
        return x.normal_forces

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Loaded feet (down at this knot and the next)."""
        lo = data.options.min_normal_force / data.weight
        loaded = data.schedule.loaded[k]
        return [RowBound(i, lo, INF, leg) for i, leg in enumerate(data.robot.leg_names)
                if loaded[i]]  # fmt: skip


@dataclass(frozen=True)
class FrictionCone(Constraint):
    """Loaded feet's forces inside the friction cone about the terrain normal.

    ``pyramid``: the 4-sided pyramid inscribed in the cone, rows ``μ/√2 fₙ ∓ f_t1``,
    ``μ/√2 fₙ ∓ f_t2 ≥ 0`` [m·g]; otherwise the exact cone ``μ² fₙ² − f_t1² − f_t2² ≥ 0``
    [(m·g)²].
    """

    pyramid: bool = True

    name = "friction_cone"
    relaxation = 1e-3
    parameters = (CONTACT_NORMALS, CONTACT_TANGENTS_1, CONTACT_TANGENTS_2, FRICTION_COEFFICIENT)

    @property
    def unit(self) -> str:  # type: ignore[override]
        """``m·g`` (pyramid) or ``(m·g)²`` (cone)."""
        return "m·g" if self.pyramid else "(m·g)²"

    @property
    def scale(self) -> float:  # type: ignore[override]
        """A meaningful violation."""
        return 1e-6 if self.pyramid else 1e-8

    def size(self, dims: Dims) -> int:
        """Four rows per foot (pyramid) or one (cone)."""
        return 4 * dims.nf if self.pyramid else dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """The pyramid's faces or the cone."""
        return friction_rows(x.normal_forces, *x.tangent_forces, x.p["mu"], self.pyramid)

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Non-negative on loaded feet."""
        loaded = data.schedule.loaded[k]
        out = []
        for i, leg in enumerate(data.robot.leg_names):
            if not loaded[i]:
                continue
            if self.pyramid:
                out += [RowBound(4 * i + c, 0.0, INF, f"{leg} {side}")
                        for c, side in enumerate(("-t1", "+t1", "-t2", "+t2"))]  # fmt: skip
            else:
                out.append(RowBound(i, 0.0, INF, leg))
        return out


def friction_rows(fn: Any, ft1: Any, ft2: Any, mu: Any, pyramid: bool) -> Any:
    """Friction rows of ``nf`` feet from their normal and tangential force components."""
    if not pyramid:
        return mu**2 * fn**2 - ft1**2 - ft2**2
    m_in = mu / ca.sqrt(2.0)
    return ca.vertcat(*[ca.vertcat(m_in * fn[i] - ft1[i], m_in * fn[i] + ft1[i],
                                   m_in * fn[i] - ft2[i], m_in * fn[i] + ft2[i])
                        for i in range(fn.shape[0])])  # fmt: skip
