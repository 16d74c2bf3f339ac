"""Numeric side of the transcription: knot parameters, which rows apply where, their bounds.

The stage functions (:mod:`hexopt.trajopt.stage`) compute every row at every knot; these
helpers decide, from the plan's schedule, which rows are kept at each knot, with what bounds and
under which name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexopt.footsteps.support import support_halfplanes
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.constraints import RowInfo
from hexopt.trajopt.guess import InitialGuess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule
from hexopt.trajopt.stage import MAX_EDGES, KnotRows

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

ROTATION_BOUND = 1.0  # [rad] largest orientation change from the guess (keeps the chart valid)
INF = np.inf
Row = tuple[int, float, float, RowInfo]


def base_axes() -> list[str]:
    """Names of the 6 base rows (Pinocchio: linear then angular, base frame)."""
    return ["base fx", "base fy", "base fz", "base mx", "base my", "base mz"]


def tangent_names(joint_names: list[str]) -> list[str]:
    """Names of the ``nv`` tangent components."""
    return ["base x", "base y", "base z", "base rx", "base ry", "base rz", *joint_names]


def tangent_basis(normal: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors spanning the plane orthogonal to ``normal``."""
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def clearance_fraction(tau: NDArray[np.float64] | float, ramp: float) -> Any:
    """Return the required fraction of the clearance at swing progress ``tau``: a quadratic ramp.

    ``min(1, (min(τ, 1−τ) / ramp)²)``: zero at lift-off and touch-down (where the foot rests on
    its foothold, so its height grows quadratically), the full clearance mid-swing. The
    verifier applies the same profile.
    """
    tau = np.asarray(tau, dtype=float)
    return np.minimum(1.0, (np.minimum(tau, 1.0 - tau) / ramp) ** 2)


def touchdown(schedule: KnotSchedule, k: int, i: int) -> bool:
    """Whether knot ``k`` starts a stance of foot ``i`` (first knot, or after a swing knot)."""
    return bool(schedule.contact[k, i]) and (k == 0 or not schedule.contact[k - 1, i])


def interval_swing_fraction(schedule: KnotSchedule, k: int, i: int, frac: float) -> float:
    """Swing progress of foot ``i`` at fraction ``frac`` of interval ``[t_k, t_k+1]``."""
    start = 0.0 if schedule.contact[k, i] else schedule.swing_fraction[k, i]
    end = 1.0 if schedule.contact[k + 1, i] else schedule.swing_fraction[k + 1, i]
    return float(start + frac * (end - start))


def knot_parameters(
    robot: Robot, terrain: HeightMap, schedule: KnotSchedule, guess: InitialGuess, mu: float
) -> NDArray[np.float64]:
    """``[n_p, N]`` knot parameters (layout of :func:`hexopt.trajopt.stage.knot_function`)."""
    n, nf = schedule.contact.shape
    normals = terrain.normal(schedule.footholds[..., 0], schedule.footholds[..., 1])
    columns = []
    for k in range(n):
        t1, t2 = zip(*(tangent_basis(nrm) for nrm in normals[k]))
        edges = np.zeros((MAX_EDGES, 2))
        rows, _ = _polygon(schedule, k)
        edges[: len(rows)] = rows
        stance_cost = [schedule.contact[k, i] and not touchdown(schedule, k, i) for i in range(nf)]
        columns.append(
            np.concatenate([
                guess.q[k], normals[k].ravel(), np.ravel(t1), np.ravel(t2),
                edges.ravel(order="F"), (~schedule.contact[k]).astype(float),
                schedule.swing_reference[k].ravel(), np.asarray(stance_cost, dtype=float), [mu],
            ])
        )  # fmt: skip
    return np.stack(columns, axis=1)


def _polygon(schedule: KnotSchedule, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    stance = schedule.loaded[k]
    if stance.sum() < 3:
        return np.zeros((0, 2)), np.zeros(0)
    rows, offsets = support_halfplanes(schedule.footholds[k], stance)
    if len(rows) > MAX_EDGES:
        raise ValueError(f"support polygon with {len(rows)} edges > {MAX_EDGES}")
    return rows, offsets


def knot_row_bounds(
    layout: KnotRows,
    robot: Robot,
    schedule: KnotSchedule,
    options: TrajoptOptions,
    weight: float,
    mu: float,
) -> list[list[Row]]:
    """Per knot: ``(row in the knot output, lower, upper, info)`` of the rows that apply."""
    n, nf = schedule.contact.shape
    legs = tuple(robot.leg_names)
    joints = list(robot.joint_names)
    start = {name: s for name, (s, _) in layout.blocks().items()}
    need = options.clearance + options.clearance_margin
    out: list[list[Row]] = []
    for k in range(n):
        t = float(schedule.t[k])
        rows: list[Row] = []

        def add(
            block: str, j: int, lo: float, up: float, detail: str, scale: float, unit: str
        ) -> None:
            rows.append((start[block] + j, lo, up, RowInfo(block, k, t, detail, scale, unit)))  # noqa: B023

        for j, axis in enumerate(base_axes()):
            add("dynamics_base", j, 0.0, 0.0, axis, 1e-6, "m·g")
        for j, name in enumerate(joints):
            add(
                "torque_limits",
                j,
                -options.tau_scale,
                options.tau_scale,
                name,
                1e-6,
                "of URDF limit",
            )
        for i, leg in enumerate(legs):
            if schedule.contact[k, i]:
                for c in range(3):
                    hold = float(schedule.footholds[k, i, c])
                    add("stance_position", 3 * i + c, hold, hold, f"{leg} {'xyz'[c]}", 1e-6, "m")
                fixed_v = options.rest_at_ends and k in (0, n - 1)
                if touchdown(schedule, k, i) and not fixed_v:
                    for c in range(3):
                        add(
                            "stance_velocity", 3 * i + c, 0.0, 0.0, f"{leg} {'xyz'[c]}", 1e-6, "m/s"
                        )
                if schedule.loaded[k, i]:
                    add(
                        "min_normal_force",
                        i,
                        options.min_normal_force / weight,
                        INF,
                        leg,
                        1e-6,
                        "m·g",
                    )
                    if layout.pyramid:
                        for c, side in enumerate(("-t1", "+t1", "-t2", "+t2")):
                            add("friction_cone", 4 * i + c, 0.0, INF, f"{leg} {side}", 1e-6, "m·g")
                    else:
                        add("friction_cone", i, 0.0, INF, leg, 1e-8, "(m·g)²")
            else:
                tau = float(schedule.swing_fraction[k, i])
                lo = float(need * clearance_fraction(tau, options.clearance_ramp))
                add("swing_clearance", i, lo, INF, f"{leg} tau={tau:.3f}", 1e-6, "m")
                bound = _step_height_bound(schedule, k, i, options)
                if bound is not None:
                    add("step_height", i, bound, INF, leg, 1e-6, "m")
        if options.com_margin >= 0.0:
            poly, offsets = _polygon(schedule, k)
            for e in range(len(poly)):
                add("support_polygon", e, -INF, float(offsets[e] - options.com_margin), f"edge {e}",
                    1e-6, "m")  # fmt: skip
        out.append(rows)
    return out


def _step_height_bound(
    schedule: KnotSchedule, k: int, i: int, options: TrajoptOptions
) -> float | None:
    tau = schedule.swing_fraction[k, i]
    if abs(tau - 0.5) > 0.5 / options.knots_per_phase + 1e-9 or options.step_height_fraction == 0:
        return None
    higher = max(schedule.swing_start[k, i, 2], schedule.footholds[k, i, 2])
    rise = schedule.apex[k, i] - higher
    return float(higher + options.step_height_fraction * rise * 4.0 * tau * (1.0 - tau))


def interval_row_bounds(
    robot: Robot, schedule: KnotSchedule, options: TrajoptOptions
) -> list[list[Row]]:
    """Per interval: the integration rows and the swing-clearance samples that apply."""
    n, nf = schedule.contact.shape
    nv, m = robot.nv, options.swing_samples
    names = tangent_names(list(robot.joint_names))
    legs = tuple(robot.leg_names)
    need = options.clearance + options.clearance_margin
    out: list[list[Row]] = []
    for k in range(n - 1):
        t, dt = float(schedule.t[k]), float(schedule.dt[k])
        rows: list[Row] = [
            (j, 0.0, 0.0, RowInfo("integration_q", k, t, names[j], 1e-7, "m|rad"))
            for j in range(nv)
        ]
        rows += [
            (nv + j, 0.0, 0.0, RowInfo("integration_v", k, t, names[j], 1e-7, "m/s|rad/s"))
            for j in range(nv)
        ]
        for j in range(m):
            frac = (j + 1) / (m + 1)
            for i in range(nf):
                if schedule.contact[k, i] and schedule.contact[k + 1, i]:
                    continue
                tau = interval_swing_fraction(schedule, k, i, frac)
                lo = float(need * clearance_fraction(tau, options.clearance_ramp))
                info = RowInfo("swing_clearance", k, t + frac * dt, f"{legs[i]} tau={tau:.3f}",
                               1e-6, "m")  # fmt: skip
                rows.append((2 * nv + j * nf + i, lo, INF, info))
        out.append(rows)
    return out


def variable_bounds(
    robot: Robot,
    schedule: KnotSchedule,
    guess: InitialGuess,
    weight: float,
    options: TrajoptOptions,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], list[RowInfo]]:
    """Bounds, initial values and names of every variable, knot by knot."""
    nv = robot.nv
    n, nf = schedule.contact.shape
    legs = tuple(robot.leg_names)
    names = tangent_names(list(robot.joint_names))
    v_lim = np.asarray(robot.v_max) * options.velocity_scale
    lo_all, hi_all, x_all, info = [], [], [], []
    for k in range(n):
        q_ref = guess.q[k]
        t = float(schedule.t[k])
        d_lo = np.r_[np.full(3, -INF), np.full(3, -ROTATION_BOUND), robot.q_lower - q_ref[7:]]
        d_hi = np.r_[np.full(3, INF), np.full(3, ROTATION_BOUND), robot.q_upper - q_ref[7:]]
        v_lo, v_hi = np.r_[np.full(6, -INF), -v_lim], np.r_[np.full(6, INF), v_lim]
        a_lo, a_hi = np.full(nv, -INF), np.full(nv, INF)
        if options.rest_at_ends and k in (0, n - 1):
            v_lo, v_hi = np.zeros(nv), np.zeros(nv)
        if options.rest_at_ends and k == n - 1:
            a_lo, a_hi = np.zeros(nv), np.zeros(nv)
        stance = np.repeat(schedule.loaded[k], 3)
        f_lo, f_hi = np.where(stance, -INF, 0.0), np.where(stance, INF, 0.0)
        lo = np.r_[d_lo, v_lo, a_lo, f_lo]
        hi = np.r_[d_hi, v_hi, a_hi, f_hi]
        x0 = np.r_[np.zeros(nv), guess.v[k], guess.a[k], guess.forces[k].ravel() / weight]
        lo_all.append(lo)
        hi_all.append(hi)
        x_all.append(np.clip(x0, lo, hi))
        info += [RowInfo("joint_position_limits" if j >= 6 else "base_rotation_bound", k, t,
                         names[j], 1e-6, "rad") for j in range(nv)]  # fmt: skip
        info += [RowInfo("joint_velocity_limits" if j >= 6 else "rest_at_ends", k, t, names[j],
                         1e-6, "rad/s") for j in range(nv)]  # fmt: skip
        info += [RowInfo("rest_at_ends", k, t, names[j], 1e-6, "rad/s²") for j in range(nv)]
        info += [RowInfo("swing_force_zero", k, t, f"{legs[i]} {c}", 1e-6, "m·g")
                 for i in range(nf) for c in "xyz"]  # fmt: skip
    return np.concatenate(lo_all), np.concatenate(hi_all), np.concatenate(x_all), info
