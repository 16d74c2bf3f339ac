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
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from hexopt.trajopt.chart import from_chart, to_chart
from hexopt.trajopt.ground import InterpolantGround, LocalQuadraticGround
from hexopt.trajopt.options import TrajoptOptions

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

Ground = InterpolantGround | LocalQuadraticGround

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
    return nq + 9 * nf + 2 * MAX_EDGES + nf + 3 * nf + nf + 1


def knot_function(robot: Robot, twin: Any, ground: Ground, options: TrajoptOptions) -> ca.Function:
    """``(w_k, p_k, t_k) -> (rows, costs, residuals)`` of one knot.

    The parameter ``p_k`` is ``[q_ref (nq), normals (3 nf), tangents t1 (3 nf), t2 (3 nf),
    polygon normals (2 MAX_EDGES), swing mask (nf), swing reference (3 nf), stance mask (nf),
    friction coefficient μ]`` (μ is data, so that one compiled kernel serves every μ);
    ``t_k`` the terrain data under the feet (``ground.per_point`` values per foot, see
    :mod:`hexopt.trajopt.ground`). ``costs`` are the terms of :data:`COST_NAMES` but the last;
    each is the squared norm of its slice of ``residuals`` (for Gauss–Newton Hessians).
    """
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    w = ca.SX.sym("w", 3 * nv + 3 * nf)
    p = ca.SX.sym("p", knot_parameter_size(nq, nf))
    t = ca.SX.sym("t", ground.per_point * nf)
    delta, v, a, f = w[:nv], w[nv : 2 * nv], w[2 * nv : 3 * nv], w[3 * nv :]
    it = iter(range(p.shape[0]))
    take = lambda size: p[[next(it) for _ in range(size)]]  # noqa: E731
    q_ref, normals, t1, t2 = take(nq), take(3 * nf), take(3 * nf), take(3 * nf)
    edges, swing_mask, swing_ref, stance_mask, mu = (
        take(2 * MAX_EDGES),
        take(nf),
        take(3 * nf),
        take(nf),
        take(1),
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
        m_in = mu / ca.sqrt(2.0)
        cone = ca.vertcat(*[ca.vertcat(m_in * fn[i] - ft1[i], m_in * fn[i] + ft1[i],
                                       m_in * fn[i] - ft2[i], m_in * fn[i] + ft2[i])
                            for i in range(nf)])  # fmt: skip
    else:
        cone = mu**2 * fn**2 - ft1**2 - ft2**2
    polygon = ca.mtimes(ca.reshape(edges, MAX_EDGES, 2), com[:2])
    foot_z = feet[2::3]
    per = ground.per_point
    under = ca.vertcat(
        *[ground.height(feet[3 * i : 3 * i + 2], t[per * i : per * (i + 1)]) for i in range(nf)]
    )
    rows = ca.vertcat(
        tau[:6] / weight,
        tau[6:] / ca.DM(np.asarray(robot.tau_max)),
        feet,
        foot_vel,
        fn,
        cone,
        polygon,
        foot_z - under,
        foot_z,
    )
    wts = options.weights
    v_lim = ca.DM(np.asarray(robot.v_max) * options.velocity_scale)
    q_nom = ca.DM(robot.standing_configuration()[7:])
    per_foot = lambda mask: ca.vec(ca.repmat(mask.T, 3, 1))  # noqa: E731 - 0/1 mask per row
    # each cost term is ||r||² of its residual r (masks are 0 or 1, so mask² = mask)
    residuals = [
        np.sqrt(wts.torque) * tau[6:] / ca.DM(np.asarray(robot.tau_max)),
        np.sqrt(wts.joint_velocity) * v[6:] / v_lim,
        np.sqrt(wts.acceleration) * a,
        np.sqrt(wts.posture) * (q[7:] - q_nom),
        np.sqrt(wts.body_level) * q[3:5],
        np.sqrt(wts.body_tracking) * delta[:6],
        np.sqrt(wts.stance_velocity) * per_foot(stance_mask) * foot_vel,
        np.sqrt(wts.swing_tracking) * per_foot(swing_mask) * (feet - swing_ref),
    ]
    costs = ca.vertcat(*[ca.sumsqr(r) for r in residuals])
    return ca.Function(
        "knot", [w, p, t], [rows, costs, ca.vertcat(*residuals)],
        ["w", "p", "t"], ["rows", "costs", "residuals"],
    )  # fmt: skip


def knot_points_function(robot: Robot, twin: Any) -> ca.Function:
    """``(w_k, p_k) -> xy [2 nf]``: where the feet are at a knot (the terrain data's points)."""
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    w = ca.SX.sym("w", 3 * nv + 3 * nf)
    p = ca.SX.sym("p", knot_parameter_size(nq, nf))
    feet = twin.foot_positions(from_chart(p[:nq], w[:nv]))
    return ca.Function("knot_points", [w, p], [ca.vec(feet[:2, :])], ["w", "p"], ["xy"])


def interval_points_function(robot: Robot, twin: Any, options: TrajoptOptions) -> ca.Function:
    """``(w_k, p) -> xy [2 nf × swing_samples]``: the feet at the interval's clearance samples."""
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    w0 = ca.SX.sym("w0", 3 * nv + 3 * nf)
    p = ca.SX.sym("p", 2 * nq + 1)
    points = [feet[:2, :] for feet in _sample_feet(twin, w0, p, nq, nv, options.swing_samples)]
    xy = ca.vertcat(*[ca.vec(f) for f in points]) if points else ca.SX(0, 1)
    return ca.Function("interval_points", [w0, p], [xy], ["w0", "p"], ["xy"])


def _sample_feet(twin: Any, w0: Any, p: Any, nq: int, nv: int, m: int) -> list[Any]:
    """Foot positions ``[3, nf]`` at the ``m`` clearance samples inside the interval."""
    q0 = from_chart(p[:nq], w0[:nv])
    v0, a0, dt = w0[nv : 2 * nv], w0[2 * nv : 3 * nv], p[2 * nq]
    out = []
    for j in range(m):
        s = dt * (j + 1) / (m + 1)
        out.append(twin.foot_positions(twin.integrate(q0, v0 * s + 0.5 * a0 * s * s)))
    return out


def interval_function(
    robot: Robot, twin: Any, ground: Ground, options: TrajoptOptions
) -> ca.Function:
    """``(w_k, w_k+1, p, t) -> (rows, force_rate, residual)`` of one interval.

    ``p = [q_ref_k, q_ref_k+1, dt]``; ``t`` the terrain data at the clearance samples (sample
    major, then foot). Rows: ``integration_q`` (``δ_{k+1}`` minus the chart of
    ``integrate(q_k, v Δt + a Δt²/2)``), ``integration_v``, then the foot heights above the
    terrain at ``swing_samples`` equally spaced instants inside the interval (by the same
    integration rule). ``force_rate`` is ``||residual||²``.
    """
    nq, nv = robot.nq, robot.nv
    nf = len(robot.leg_names)
    nw = 3 * nv + 3 * nf
    w0, w1 = ca.SX.sym("w0", nw), ca.SX.sym("w1", nw)
    p = ca.SX.sym("p", 2 * nq + 1)
    m, per = options.swing_samples, ground.per_point
    t = ca.SX.sym("t", per * nf * m)
    q_ref0, q_ref1, dt = p[:nq], p[nq : 2 * nq], p[2 * nq]
    delta0, v0, a0, f0 = w0[:nv], w0[nv : 2 * nv], w0[2 * nv : 3 * nv], w0[3 * nv :]
    delta1, v1, f1 = w1[:nv], w1[nv : 2 * nv], w1[3 * nv :]
    q0 = from_chart(q_ref0, delta0)
    q1_pred = twin.integrate(q0, v0 * dt + 0.5 * a0 * dt * dt)
    samples = []
    for j, feet in enumerate(_sample_feet(twin, w0, p, nq, nv, m)):
        for i in range(nf):
            data = t[per * (j * nf + i) : per * (j * nf + i + 1)]
            samples.append(feet[2, i] - ground.height(feet[:2, i], data))
    rows = ca.vertcat(delta1 - to_chart(q_ref1, q1_pred), v1 - v0 - a0 * dt, *samples)
    residual = np.sqrt(options.weights.force_rate) * (f1 - f0) / ca.sqrt(dt)
    return ca.Function(
        "interval", [w0, w1, p, t], [rows, ca.sumsqr(residual), residual],
        ["w0", "w1", "p", "t"], ["rows", "rate", "residual"],
    )  # fmt: skip
