"""The knot grid of a footstep plan: times, contacts, footholds and references at every knot.

Each plan phase is split into ``knots_per_phase`` equal intervals. A knot on a phase boundary
has every foot down (the legs that just landed and the legs about to lift off); a knot inside a
phase has the phase's swing legs in the air. Everything here is numeric and built once.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from hexopt.errors import ConfigError
from hexopt.footsteps.plan import FootstepPlan


@dataclass(frozen=True)
class KnotSchedule:
    """Per-knot facts of a plan (``N`` knots, ``nf`` legs in the plan's ``leg_names`` order).

    Attributes:
        t: ``[N]`` knot times [s].
        phase: ``[N]`` phase index of each knot (a boundary knot belongs to the phase it starts;
            the last knot to the last phase).
        contact: ``[N, nf]`` True where the foot is down.
        footholds: ``[N, nf, 3]`` the foothold each foot stands on, or swings to [m].
        swing_fraction: ``[N, nf]`` progress τ ∈ (0, 1) through the swing (0 for stance).
        swing_start: ``[N, nf, 3]`` lift-off point of the current swing (foothold if stance).
        swing_reference: ``[N, nf, 3]`` the plan's swing arc (foothold if stance) [m].
        apex: ``[N, nf]`` the plan's apex height of the swing [m] (nan for stance).
        body_position: ``[N, 3]`` plan body position, linear within each phase [m].
        body_rpy: ``[N, 3]`` plan body roll, pitch, yaw, linear within each phase [rad].

    """

    t: NDArray[np.float64]
    phase: NDArray[np.int64]
    contact: NDArray[np.bool_]
    footholds: NDArray[np.float64]
    swing_fraction: NDArray[np.float64]
    swing_start: NDArray[np.float64]
    swing_reference: NDArray[np.float64]
    apex: NDArray[np.float64]
    body_position: NDArray[np.float64]
    body_rpy: NDArray[np.float64]

    @property
    def n(self) -> int:
        """Number of knots."""
        return len(self.t)

    @property
    def loaded(self) -> NDArray[np.bool_]:
        """``[N, nf]`` feet that may carry force at each knot: down at this knot and the next.

        A foot about to lift off is still on its foothold at the boundary knot but carries no
        force there: the acceleration held over the next interval is then the one its contact
        set (without that foot) can produce, so the motion between knots stays realisable.
        """
        out = self.contact.copy()
        out[:-1] &= self.contact[1:]
        return out

    @property
    def dt(self) -> NDArray[np.float64]:
        """``[N - 1]`` interval lengths [s]."""
        return np.diff(self.t)

    def in_leg_order(self, plan_legs: tuple[str, ...], legs: tuple[str, ...]) -> KnotSchedule:
        """Return the schedule with its per-leg columns in the order ``legs``.

        Raises:
            ConfigError: the plan's legs are not the robot's legs.

        """
        if sorted(plan_legs) != sorted(legs):
            raise ConfigError(
                "plan.leg_names",
                list(plan_legs),
                "the plan's legs are not the robot's legs",
                hint=f"the robot's legs are {', '.join(legs)}",
            )
        order = [plan_legs.index(leg) for leg in legs]
        per_leg = (
            "contact",
            "footholds",
            "swing_fraction",
            "swing_start",
            "swing_reference",
            "apex",
        )
        changes = {name: getattr(self, name)[:, order] for name in per_leg}
        return replace(self, **changes)

    def body_quaternions(self) -> NDArray[np.float64]:
        """``[N, 4]`` plan body orientations as ``[qx, qy, qz, qw]`` (ZYX roll-pitch-yaw)."""
        return Rotation.from_euler("ZYX", self.body_rpy[:, ::-1]).as_quat()


def swing_arc(
    start: NDArray[np.float64], end: NDArray[np.float64], height: float, tau: float
) -> tuple[NDArray[np.float64], float]:
    """Point of the plan's swing arc at progress ``tau`` and the arc's apex height [m].

    Horizontal motion is linear; the height is linear plus a parabola ``4τ(1−τ)·h`` with ``h``
    chosen so the apex is ``height`` above the higher of ``start`` and ``end``.
    """
    lift = height + 0.5 * abs(float(end[2] - start[2]))
    point = (1.0 - tau) * start + tau * end
    point = point + np.array([0.0, 0.0, 4.0 * tau * (1.0 - tau) * lift])
    return point, max(float(start[2]), float(end[2])) + height


def knot_schedule(plan: FootstepPlan, knots_per_phase: int) -> KnotSchedule:
    """Build the knot grid of ``plan`` with ``knots_per_phase`` intervals per phase.

    Raises:
        ConfigError: the plan has no phases.

    """
    if not plan.phases:
        raise ConfigError("plan.phases", 0, "the plan has no phases", hint="plan at least one step")
    m = knots_per_phase
    legs = plan.leg_names
    n = len(plan.phases) * m + 1
    nf = len(legs)
    t = np.zeros(n)
    phase = np.zeros(n, dtype=np.int64)
    contact = np.ones((n, nf), dtype=bool)
    footholds = np.zeros((n, nf, 3))
    frac = np.zeros((n, nf))
    start_pts = np.zeros((n, nf, 3))
    reference = np.zeros((n, nf, 3))
    apex = np.full((n, nf), np.nan)
    body_p = np.zeros((n, 3))
    body_r = np.zeros((n, 3))
    t0 = 0.0
    body_prev = plan.initial_body
    for p, ph in enumerate(plan.phases):
        before = plan.footholds_before(p)
        swinging = np.array([leg in ph.swing_legs for leg in legs])
        for j in range(m):
            k = p * m + j
            tau = j / m
            t[k] = t0 + tau * ph.duration
            phase[k] = p
            body_p[k] = (1 - tau) * np.asarray(body_prev.position) + tau * np.asarray(
                ph.body.position
            )
            body_r[k] = (1 - tau) * np.asarray(body_prev.rpy) + tau * np.asarray(ph.body.rpy)
            for i in range(nf):
                if j > 0 and swinging[i]:
                    contact[k, i] = False
                    footholds[k, i] = ph.footholds[i]
                    frac[k, i] = tau
                    start_pts[k, i] = before[i]
                    reference[k, i], apex[k, i] = swing_arc(
                        before[i], ph.footholds[i], ph.step_height, tau
                    )
                else:
                    footholds[k, i] = before[i]
                    start_pts[k, i] = before[i]
                    reference[k, i] = before[i]
        t0 += ph.duration
        body_prev = ph.body
    t[-1] = t0
    phase[-1] = len(plan.phases) - 1
    footholds[-1] = plan.phases[-1].footholds
    start_pts[-1] = footholds[-1]
    reference[-1] = footholds[-1]
    body_p[-1] = plan.phases[-1].body.position
    body_r[-1] = plan.phases[-1].body.rpy
    return KnotSchedule(
        t, phase, contact, footholds, frac, start_pts, reference, apex, body_p, body_r
    )


def touchdown(schedule: KnotSchedule, k: int, i: int) -> bool:
    """Whether knot ``k`` starts a stance of foot ``i`` (first knot, or after a swing knot)."""
    return bool(schedule.contact[k, i]) and (k == 0 or not schedule.contact[k - 1, i])


def interval_swing_fraction(schedule: KnotSchedule, k: int, i: int, frac: float) -> float:
    """Swing progress of foot ``i`` at fraction ``frac`` of interval ``[t_k, t_k+1]``."""
    start = 0.0 if schedule.contact[k, i] else schedule.swing_fraction[k, i]
    end = 1.0 if schedule.contact[k + 1, i] else schedule.swing_fraction[k + 1, i]
    return float(start + frac * (end - start))


def clearance_fraction(tau: NDArray[np.float64] | float, ramp: float) -> NDArray[np.float64]:
    """Return the required fraction of the clearance at swing progress ``tau``: a quadratic ramp.

    ``min(1, (min(τ, 1−τ) / ramp)²)``: zero at lift-off and touch-down (where the foot rests on
    its foothold, so its height grows quadratically), the full clearance mid-swing. The
    verifier applies the same profile.
    """
    tau = np.asarray(tau, dtype=float)
    return np.minimum(1.0, (np.minimum(tau, 1.0 - tau) / ramp) ** 2)
