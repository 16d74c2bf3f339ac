"""Swing-foot constraints: clearance above the terrain and the mid-swing step height.

Clearance holds at the knots and at samples between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy import ndimage

from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.formulation.quantities import IntervalQuantities, KnotQuantities
from hexopt.trajopt.formulation.term import INF, Constraint, Dims, ProblemData, RowBound
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule, clearance_fraction, interval_swing_fraction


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


def clearance_terrain(
    terrain: HeightMap, schedule: KnotSchedule, options: TrajoptOptions
) -> HeightMap:
    """The surface the NLP's clearance rows keep swing feet above.

    The NLP checks clearance at the knots and at ``swing_samples`` instants between them; the
    verifier checks the dense trajectory. A terrain edge that lies between two checks is seen
    by neither (measured on ``stairs``: a riser crossed between two samples, the foot 5.5 mm
    under the required clearance there). So the rows use the height map raised to its maximum
    within ``r`` (plus a cell) of each point, ``r`` the largest horizontal distance a swing foot
    travels between two checks (the plan's step over the checks of its swing): every point
    between two checks is within ``r`` of both, so the raised surface at both bounds the map
    under the foot between them. Within a cell and a half of a foothold (where a foot lifts off
    and lands) the surface is the map's own. Used with ``edge_aware_clearance``.
    """
    res = terrain.resolution
    swing = ~schedule.contact
    steps = np.linalg.norm((schedule.footholds - schedule.swing_start)[..., :2], axis=-1)
    checks = options.knots_per_phase * (options.swing_samples + 1)
    travel = float(steps[swing].max()) / checks if swing.any() else 0.0
    # + 1 cell: the bilinear surface under a point is bounded by its cell's corners
    cells = int(np.ceil(travel / res)) + 1
    iy, ix = np.mgrid[-cells : cells + 1, -cells : cells + 1]
    raised = ndimage.maximum_filter(terrain.heights, footprint=ix**2 + iy**2 <= cells**2,
                                    mode="nearest")  # fmt: skip
    # the map's own surface within a cell and a half of every foothold (lift-off, landing)
    own = np.zeros(terrain.shape, dtype=bool)
    gx, gy = np.meshgrid(terrain.x_coords, terrain.y_coords)
    for x, y in np.unique(np.round(schedule.footholds[..., :2].reshape(-1, 2), 6), axis=0):
        own |= (gx - x) ** 2 + (gy - y) ** 2 <= (1.5 * res) ** 2
    heights = np.where(own, terrain.heights, raised)
    return HeightMap(heights, res, terrain.origin, name=f"{terrain.name} (clearance surface)")
