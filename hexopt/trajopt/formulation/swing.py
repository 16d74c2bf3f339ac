"""Swing-foot constraints: clearance above the terrain and the mid-swing step height.

Clearance holds at the knots and at samples between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

from hexopt.trajopt.formulation.quantities import IntervalQuantities, KnotQuantities
from hexopt.trajopt.formulation.term import INF, Constraint, Dims, ProblemData, RowBound
from hexopt.trajopt.schedule import clearance_fraction, interval_swing_fraction


def required_clearance(data: ProblemData, tau: float) -> float:
    """Height [m] a swing foot must keep above the terrain at swing progress ``tau``.

    ``clearance`` plus the NLP's ``clearance_margin``, times the verifier's ramp profile.
    """
    need = data.options.clearance + data.options.clearance_margin
    return float(need * clearance_fraction(tau, data.options.clearance_ramp))


class SwingClearance(Constraint):
    """Swing feet above the terrain at the knots: foot z minus terrain height [m]."""

    name = "swing_clearance"
    unit = "m"
    relaxation = 1e-3

    def size(self, dims: Dims) -> int:
        """One row per foot."""
        return dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """Foot height above the terrain under it."""
        return x.feet[2::3] - x.terrain_under_feet

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """The ramped clearance for feet in the air."""
        s = data.schedule
        out = []
        for i, leg in enumerate(data.robot.leg_names):
            if not s.contact[k, i]:
                tau = float(s.swing_fraction[k, i])
                out.append(RowBound(i, required_clearance(data, tau), INF, f"{leg} tau={tau:.3f}"))
        return out


class StepHeight(Constraint):
    """The mid-swing foot reaches ``step_height_fraction`` of the plan's apex [m] (foot z)."""

    name = "step_height"
    unit = "m"
    relaxation = 1e-3

    def size(self, dims: Dims) -> int:
        """One row per foot."""
        return dims.nf

    def rows(self, x: KnotQuantities) -> Any:
        """Foot heights."""
        return x.feet[2::3]

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """At the knot nearest mid-swing of each swinging foot."""
        s, o = data.schedule, data.options
        out = []
        for i, leg in enumerate(data.robot.leg_names):
            tau = s.swing_fraction[k, i]
            if s.contact[k, i] or o.step_height_fraction == 0:
                continue
            if abs(tau - 0.5) > 0.5 / o.knots_per_phase + 1e-9:
                continue
            higher = max(s.swing_start[k, i, 2], s.footholds[k, i, 2])
            rise = s.apex[k, i] - higher
            bound = float(higher + o.step_height_fraction * rise * 4.0 * tau * (1.0 - tau))
            out.append(RowBound(i, bound, INF, leg))
        return out


@dataclass(frozen=True)
class IntervalSwingClearance(Constraint):
    """Swing feet above the terrain at ``samples`` instants ``Δt·j/(m+1)`` inside each interval.

    The state there follows the integration rule; rows are sample major, then foot.
    """

    samples: int = 2

    name = "swing_clearance"
    unit = "m"
    relaxation = 1e-3

    def size(self, dims: Dims) -> int:
        """One row per foot and sample."""
        return dims.nf * self.samples

    def rows(self, x: IntervalQuantities) -> Any:
        """Foot heights above the terrain at the samples."""
        heights = x.swing_sample_heights()
        return ca.vertcat(*heights) if heights else ca.SX(0, 1)

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Feet in the air during the interval (not down at both of its knots)."""
        s = data.schedule
        nf = s.contact.shape[1]
        t, dt = float(s.t[k]), float(s.dt[k])
        out = []
        for j in range(self.samples):
            frac = (j + 1) / (self.samples + 1)
            for i, leg in enumerate(data.robot.leg_names):
                if s.contact[k, i] and s.contact[k + 1, i]:
                    continue
                tau = interval_swing_fraction(s, k, i, frac)
                out.append(RowBound(j * nf + i, required_clearance(data, tau), INF,
                                    f"{leg} tau={tau:.3f}", t + frac * dt))  # fmt: skip
        return out
