"""The NLP's per-knot and per-interval CasADi functions (SX), mapped over the knots.

Every knot has the same variables ``w_k = [δ (nv), v (nv), a (nv), f (3 nf)]`` (forces in units
of ``m·g``; swing forces are fixed to zero by their bounds) and the same rows; the transcription
keeps the rows that apply at each knot. Building the functions once and mapping them keeps the
graph and its derivatives small: CasADi differentiates one knot, not ``N`` copies.

Knot rows (in this order, ``nf`` feet, ``nj`` joints): ``dynamics_base`` (6, /m·g),
``torque_limits`` (nj, /URDF limit), ``stance_position`` (3 nf, [m]), ``stance_velocity``
(3 nf, [m/s]), ``min_normal_force`` (nf, [m·g]), ``friction_cone`` (4 nf pyramid or nf cone),
``support_polygon`` (``MAX_EDGES``, [m]), ``swing_clearance`` (nf, foot z minus terrain [m]),
``step_height`` (nf, foot z [m]). Interval rows: ``integration_q`` (nv), ``integration_v`` (nv),
``swing_clearance`` (nf × samples).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hexopt.trajopt.chart import from_chart, to_chart
from hexopt.trajopt.options import TrajoptOptions

MAX_EDGES = 6  # support-polygon half-planes per knot (hexapod: at most 6 stance feet)
COST_NAMES = (
    "torque",
    "joint_velocity",
    "acceleration",
    "posture",
    "body_level",
    "body_tracking",
    "stance_velocity",
    "swing_tracking",
    "force_rate",
)


@dataclass(frozen=True)
class KnotRows:
    """Row offsets of the knot function's constraint output."""

    nf: int
    nj: int
    pyramid: bool

    def blocks(self) -> dict[str, tuple[int, int]]:
        """Block name → (start, size) in the knot output."""
        nf, nj = self.nf, self.nj
        sizes = [
            ("dynamics_base", 6),
            ("torque_limits", nj),
            ("stance_position", 3 * nf),
            ("stance_velocity", 3 * nf),
            ("min_normal_force", nf),
            ("friction_cone", 4 * nf if self.pyramid else nf),
            ("support_polygon", MAX_EDGES),
            ("swing_clearance", nf),
            ("step_height", nf),
        ]
        out, start = {}, 0
        for name, size in sizes:
            out[name] = (start, size)
            start += size
        return out

    @property
    def size(self) -> int:
        """Rows of the knot output."""
        return sum(size for _, size in self.blocks().values())


def knot_parameter_size(nq: int, nf: int) -> int:
    """Length of the knot parameter vector (see :func:`knot_function`)."""
    return nq + 9 * nf + 2 * MAX_EDGES + nf + 3 * nf + nf


def knot_function(
    robot: Any, twin: Any, height: ca.Function, options: TrajoptOptions, mu: float
) -> ca.Function:
    """``(w_k, p_k) -> (rows, costs)`` of one knot.

    The parameter ``p_k`` is ``[q_ref (nq), normals (3 nf), tangents t1 (3 nf), t2 (3 nf),
    polygon normals (2 MAX_EDGES), swing mask (nf), swing reference (3 nf), stance mask (nf)]``.
    """
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    w = ca.SX.sym("w", 3 * nv + 3 * nf)
    p = ca.SX.sym("p", knot_parameter_size(nq, nf))
    delta, v, a, f = w[:nv], w[nv : 2 * nv], w[2 * nv : 3 * nv], w[3 * nv :]
    it = iter(range(p.shape[0]))
    take = lambda size: p[[next(it) for _ in range(size)]]  # noqa: E731
    q_ref, normals, t1, t2 = take(nq), take(3 * nf), take(3 * nf), take(3 * nf)
    edges, swing_mask, swing_ref, stance_mask = (
        take(2 * MAX_EDGES),
        take(nf),
        take(3 * nf),
        take(nf),
    )
    weight = robot.mass * 9.81
    q = from_chart(q_ref, delta)
    tau = twin.rnea(q, v, a, ca.reshape(f * weight, 3, nf))
    feet = ca.vec(twin.foot_positions(q))
    foot_vel = ca.vec(twin.foot_velocities(q, v))
    com = twin.com(q)
    fn = ca.vertcat(*[ca.dot(normals[3 * i : 3 * i + 3], f[3 * i : 3 * i + 3]) for i in range(nf)])
    ft1 = ca.vertcat(*[ca.dot(t1[3 * i : 3 * i + 3], f[3 * i : 3 * i + 3]) for i in range(nf)])
    ft2 = ca.vertcat(*[ca.dot(t2[3 * i : 3 * i + 3], f[3 * i : 3 * i + 3]) for i in range(nf)])
    if options.friction == "pyramid":
        m_in = mu / np.sqrt(2.0)
        cone = ca.vertcat(*[ca.vertcat(m_in * fn[i] - ft1[i], m_in * fn[i] + ft1[i],
                                       m_in * fn[i] - ft2[i], m_in * fn[i] + ft2[i])
                            for i in range(nf)])  # fmt: skip
    else:
        cone = mu**2 * fn**2 - ft1**2 - ft2**2
    polygon = ca.mtimes(ca.reshape(edges, MAX_EDGES, 2), com[:2])
    foot_z = feet[2::3]
    ground = ca.vertcat(*[height(feet[3 * i : 3 * i + 2]) for i in range(nf)])
    rows = ca.vertcat(
        tau[:6] / weight,
        tau[6:] / ca.DM(np.asarray(robot.tau_max)),
        feet,
        foot_vel,
        fn,
        cone,
        polygon,
        foot_z - ground,
        foot_z,
    )
    wts = options.weights
    v_lim = ca.DM(np.asarray(robot.v_max) * options.velocity_scale)
    q_nom = ca.DM(robot.standing_configuration()[7:])
    swing_err = ca.reshape(feet - swing_ref, 3, nf)
    stance_speed = ca.reshape(foot_vel, 3, nf)
    costs = ca.vertcat(
        wts.torque * ca.sumsqr(tau[6:] / ca.DM(np.asarray(robot.tau_max))),
        wts.joint_velocity * ca.sumsqr(v[6:] / v_lim),
        wts.acceleration * ca.sumsqr(a),
        wts.posture * ca.sumsqr(q[7:] - q_nom),
        wts.body_level * ca.sumsqr(q[3:5]),
        wts.body_tracking * ca.sumsqr(delta[:6]),
        wts.stance_velocity * ca.dot(stance_mask, ca.sum1(stance_speed**2).T),
        wts.swing_tracking * ca.dot(swing_mask, ca.sum1(swing_err**2).T),
    )
    return ca.Function("knot", [w, p], [rows, costs], ["w", "p"], ["rows", "costs"])


def interval_function(
    robot: Any, twin: Any, height: ca.Function, options: TrajoptOptions
) -> ca.Function:
    """``(w_k, w_k+1, p) -> (rows, force_rate)`` of one interval; ``p = [q_ref_k, q_ref_k+1, dt]``.

    Rows: ``integration_q`` (``δ_{k+1}`` minus the chart of ``integrate(q_k, v Δt + a Δt²/2)``),
    ``integration_v``, then the foot heights above the terrain at ``swing_samples`` equally
    spaced instants inside the interval (by the same integration rule).
    """
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    nw = 3 * nv + 3 * nf
    w0, w1 = ca.SX.sym("w0", nw), ca.SX.sym("w1", nw)
    p = ca.SX.sym("p", 2 * nq + 1)
    q_ref0, q_ref1, dt = p[:nq], p[nq : 2 * nq], p[2 * nq]
    delta0, v0, a0, f0 = w0[:nv], w0[nv : 2 * nv], w0[2 * nv : 3 * nv], w0[3 * nv :]
    delta1, v1, f1 = w1[:nv], w1[nv : 2 * nv], w1[3 * nv :]
    q0 = from_chart(q_ref0, delta0)
    q1_pred = twin.integrate(q0, v0 * dt + 0.5 * a0 * dt * dt)
    samples = []
    m = options.swing_samples
    for j in range(m):
        s = dt * (j + 1) / (m + 1)
        feet = twin.foot_positions(twin.integrate(q0, v0 * s + 0.5 * a0 * s * s))
        samples += [feet[2, i] - height(feet[:2, i]) for i in range(nf)]
    rows = ca.vertcat(delta1 - to_chart(q_ref1, q1_pred), v1 - v0 - a0 * dt, *samples)
    rate = options.weights.force_rate * ca.sumsqr((f1 - f0) / dt) * dt
    return ca.Function("interval", [w0, w1, p], [rows, rate], ["w0", "w1", "p"], ["rows", "rate"])
