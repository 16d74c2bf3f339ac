"""Independent verification of a written trajectory (numeric Pinocchio + OSQP).

Nothing here imports :mod:`hexopt.trajopt`: the checks recompute the dynamics from the file's
``(q, v, a, forces)`` with plain Pinocchio, resample between knots with ``pinocchio.integrate``
and ask OSQP for contact forces of their own.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from hexopt.errors import HexoptError, OutOfMapError, RobotModelError
from hexopt.io.trajectory_file import Trajectory, load_trajectory, trajectory_problem
from hexopt.verify import checks
from hexopt.verify.force_qp import solve_force_qp
from hexopt.verify.kinematics import evaluate_grid, foot_frame_ids, resample
from hexopt.verify.physics import PhysicsLimits, reconcile
from hexopt.verify.provenance import robot_notes, trusted_limits
from hexopt.verify.report import Check, VerificationReport

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

GRAVITY = 9.81
WRENCH_REL_TOL = 1e-4  # base-wrench residual ≤ 1e-4·m·g (issue 5)
FORCE_TOL = 1e-6  # friction / normal / swing-force tolerance, relative to m·g
STANCE_DRIFT_TOL = 1e-3  # [m]
STANCE_SPEED_TOL = 1e-3  # [m/s] residual slip speed at the knots (1 mm/s: < 1 mm over a stance)
CLEARANCE_TOL = 5e-4  # [m]
INTEGRATION_TOL = 1e-6  # [m, rad, m/s, rad/s]
KINEMATICS_TOL = 1e-6  # file feet/com vs forward kinematics [m]
FOOTHOLD_TOL = 1e-3  # footholds on the terrain surface [m]


def verify_trajectory(
    trajectory: Trajectory | str | Path,
    *,
    robot: Robot | None = None,
    settings: Any = None,
    problem: str | Path | None = None,
    dense_per_interval: int = 20,
    force_qp: bool = True,
) -> VerificationReport:
    """Run every check on a trajectory (or a ``trajectory.npz``).

    The physical parameters (friction coefficient, minimum normal force, clearance, CoM margin,
    torque and velocity limit factors) come from the robot and the problem, never from the file
    alone (:mod:`hexopt.verify.provenance`); where the file claims other values the report says
    so and the stricter value is used. Tolerances are the verifier's own.

    Args:
        trajectory: The trajectory or the path of its file.
        robot: A loaded robot (``hexopt.robot.load_robot``); by default the file's robot.
        settings: The trajectory-optimisation settings the trajectory was made with (an options
            object or a ``[trajopt]`` dict), when the caller made it.
        problem: A problem file whose ``[trajopt]`` table gives the settings.
        dense_per_interval: Samples per knot interval for the densely sampled checks.
        force_qp: Also run the OSQP contact-force QP at every knot.

    Raises:
        InputFileError: the file cannot be read, or its arrays are malformed.
        RobotModelError: the robot's joints or feet do not match the file.

    """
    source = "<memory>"
    if not isinstance(trajectory, Trajectory):
        source = str(trajectory)
        trajectory = load_trajectory(trajectory)
    else:
        problem_text = trajectory_problem(trajectory)
        if problem_text:
            raise HexoptError(f"malformed trajectory: {problem_text}")
    if robot is None:
        from hexopt.robot import load_robot

        robot = load_robot(trajectory.robot)
    model: pin.Model = robot.model
    _check_robot_matches(robot, trajectory)
    trusted, origin = trusted_limits(trajectory, robot, settings=settings, problem=problem)
    claims = {"mu": trajectory.mu, **trajectory.settings}
    limits, differences = reconcile(trusted, claims)
    notes = (f"physical parameters from {origin}", *robot_notes(trajectory, robot), *differences)
    foot_ids = foot_frame_ids(model, trajectory.foot_names)
    times: dict[str, float] = {}
    out: list[Check] = []
    kn = trajectory.knots
    weight = float(robot.mass) * GRAVITY
    names = trajectory.joint_names

    start = time.perf_counter()
    dyn = evaluate_grid(model, kn.q, kn.v, kn.a, kn.forces, foot_ids)
    out.append(checks.base_wrench(kn.t, dyn.residual, weight, WRENCH_REL_TOL))
    normals = _normals(trajectory, kn.footholds)
    loaded = loaded_feet(kn.contact)
    out += checks.contact_forces(
        kn.t,
        kn.forces,
        loaded,
        normals,
        limits.mu,
        limits.min_normal_force,
        FORCE_TOL * weight,
        trajectory.foot_names,
    )
    tau = dyn.residual[:, 6:]
    tau_lim = np.asarray(robot.tau_max) * limits.tau_scale
    v_lim = np.asarray(robot.v_max) * limits.velocity_scale
    out.append(
        checks.ratio_limit("torque_limits", kn.t, tau, tau_lim, names, "max |tau| / effort limit")
    )
    out.append(
        Check.bound(
            "torque_consistency",
            np.abs(tau - kn.tau).max(),
            1e-6 * float(tau_lim.max()),
            unit="N·m",
            description="file tau vs RNEA joint rows - J^T f recomputed",
        )
    )
    out.append(
        Check.bound(
            "kinematics_consistency",
            max(np.abs(dyn.feet - kn.feet).max(), np.abs(dyn.com - kn.com).max()),
            KINEMATICS_TOL,
            unit="m",
            description="file feet and com vs Pinocchio forward kinematics",
        )
    )
    out.append(
        Check.bound(
            "quaternion_norm",
            np.abs(np.linalg.norm(kn.q[:, 3:7], axis=1) - 1.0).max(),
            1e-9,
            description="| |quaternion| - 1 | at every knot",
        )
    )
    stance_vel = np.where(kn.contact, np.linalg.norm(dyn.foot_velocities, axis=-1), 0.0)
    out.append(
        Check.bound(
            "stance_foot_velocity",
            stance_vel.max(),
            STANCE_SPEED_TOL,
            unit="m/s",
            description="max stance foot speed at the knots",
        )
    )
    if limits.com_margin >= 0.0:
        out.append(
            checks.support_margin(kn.t, dyn.com, kn.footholds, loaded, limits.com_margin, 1e-6)
        )
    times["knots"] = time.perf_counter() - start

    start = time.perf_counter()
    out += _dense_checks(trajectory, robot, foot_ids, dense_per_interval, v_lim, limits)
    times["dense"] = time.perf_counter() - start

    start = time.perf_counter()
    out += _dense_copy_checks(trajectory, model, foot_ids, weight, tau_lim, limits.mu)
    times["dense_copy"] = time.perf_counter() - start

    start = time.perf_counter()
    out += _integration_checks(trajectory, model)
    times["integration"] = time.perf_counter() - start

    if force_qp:
        start = time.perf_counter()
        out.append(_force_qp_check(trajectory, dyn, normals, weight, limits.mu))
        times["force_qp"] = time.perf_counter() - start
    return VerificationReport(
        tuple(out), source, times, notes, limits.to_dict(), _solver_claim(trajectory)
    )


def _solver_claim(trajectory: Trajectory) -> dict[str, Any]:
    """What the file says about its solve (shown, not trusted: the checks are the verdict)."""
    keys = ("name", "status", "converged", "iterations")
    return {k: trajectory.solver[k] for k in keys if k in trajectory.solver}


def loaded_feet(contact: np.ndarray) -> np.ndarray:
    """Feet that may carry force at each knot: in contact at this knot and the next one.

    A foot on its foothold at the knot where it lifts off carries no force there (the
    acceleration held over the next interval must be produced without it); it must not pull or
    push either, so the zero-force check covers it.
    """
    out = np.array(contact, dtype=bool)
    out[:-1] &= out[1:]
    return out


def _check_robot_matches(robot: Robot, trajectory: Trajectory) -> None:
    for label, mine, theirs in (
        ("joints", tuple(robot.joint_names), tuple(trajectory.joint_names)),
        ("feet", tuple(robot.foot_frames), tuple(trajectory.foot_names)),
    ):
        if mine != theirs:
            raise RobotModelError(
                robot.name,
                f"its {len(mine)} {label} do not match the trajectory's {len(theirs)} "
                f"{'joint_names' if label == 'joints' else 'foot_names'}",
                hint="verify with the robot the trajectory was made for",
            )


def _normals(trajectory: Trajectory, footholds: np.ndarray) -> np.ndarray:
    try:
        return trajectory.terrain.normal(footholds[..., 0], footholds[..., 1])
    except OutOfMapError as error:
        raise HexoptError(f"a foothold lies outside the terrain map: {error.message}") from error


def _terrain_height(trajectory: Trajectory, points: np.ndarray) -> np.ndarray:
    x0, x1, y0, y1 = trajectory.terrain.extent
    x = np.clip(points[..., 0], x0, x1)
    y = np.clip(points[..., 1], y0, y1)
    height = trajectory.terrain.height(x, y)
    off = (x != points[..., 0]) | (y != points[..., 1])
    return np.where(off, np.inf, height)  # off the map never counts as clear


def _dense_checks(
    trajectory: Trajectory,
    robot: Robot,
    foot_ids: list[int],
    per: int,
    v_lim: np.ndarray,
    limits: PhysicsLimits,
) -> list[Check]:
    kn = trajectory.knots
    model = robot.model
    t, q, v, a, interval, _ = resample(model, kn.t, kn.q, kn.v, kn.a, per)
    zero_f = np.zeros((len(t), len(foot_ids), 3))
    dyn = evaluate_grid(model, q, v, a, zero_f, foot_ids)
    nxt = np.minimum(interval + 1, len(kn.t) - 1)
    stance = kn.contact[interval] & kn.contact[nxt]
    footholds = kn.footholds[interval]
    swing, frac = checks.swing_profile(kn.t, kn.contact, t, limits.clearance_ramp)
    required = frac * limits.clearance
    height = _terrain_height(trajectory, dyn.feet)
    on_terrain = np.abs(kn.footholds[..., 2] - _terrain_height(trajectory, kn.footholds))
    qj = np.vstack([kn.q[:, 7:], q[:, 7:]])
    tq = np.r_[kn.t, t]
    return [
        checks.stance_drift(
            t, dyn.feet, footholds, stance, trajectory.foot_names, STANCE_DRIFT_TOL
        ),
        checks.swing_clearance(
            t, dyn.feet, height, swing, required, trajectory.foot_names, CLEARANCE_TOL
        ),
        Check.bound(
            "footholds_on_terrain",
            np.where(kn.contact, on_terrain, 0.0).max(),
            FOOTHOLD_TOL,
            unit="m",
            description="max |foothold z - terrain height| of stance feet",
        ),
        checks.position_limits(
            tq, qj, np.asarray(robot.q_lower), np.asarray(robot.q_upper), trajectory.joint_names
        ),
        checks.ratio_limit(
            "joint_velocity_limits",
            tq,
            np.vstack([kn.v[:, 6:], v[:, 6:]]),
            v_lim,
            trajectory.joint_names,
            "max |joint rate| / velocity limit (knots and dense samples)",
        ),
    ]


def _integration_checks(trajectory: Trajectory, model: pin.Model) -> list[Check]:
    kn, de = trajectory.knots, trajectory.dense
    dq_err, dv_err = np.zeros(kn.n - 1), np.zeros(kn.n - 1)
    for k in range(kn.n - 1):
        dt = kn.t[k + 1] - kn.t[k]
        q_next = pin.integrate(model, kn.q[k], kn.v[k] * dt + 0.5 * kn.a[k] * dt * dt)
        dq_err[k] = np.abs(pin.difference(model, q_next, kn.q[k + 1])).max()
        dv_err[k] = np.abs(kn.v[k] + kn.a[k] * dt - kn.v[k + 1]).max()
    dense_err = _dense_rule_error(kn, de, model)
    kq, kv = int(np.argmax(dq_err)), int(np.argmax(dv_err))
    return [
        Check.bound(
            "integration_q",
            dq_err[kq],
            INTEGRATION_TOL,
            where=f"interval {kq}",
            description="q_k+1 vs integrate(q_k, v_k dt + a_k dt^2/2), inf-norm of the difference",
        ),
        Check.bound(
            "integration_v",
            dv_err[kv],
            INTEGRATION_TOL,
            where=f"interval {kv}",
            description="v_k+1 vs v_k + a_k dt",
        ),
        Check.bound(
            "dense_copy_rule",
            dense_err,
            INTEGRATION_TOL,
            description="dense_q, dense_v vs the integration rule from the knots",
        ),
    ]


def _dense_rule_error(kn: Any, de: Any, model: pin.Model) -> float:
    if de.n == 0 or de.t[0] < kn.t[0] - 1e-12 or de.t[-1] > kn.t[-1] + 1e-12:
        return float("inf")
    k_of = np.clip(np.searchsorted(kn.t, de.t, side="right") - 1, 0, kn.n - 1)
    worst = 0.0
    for j, k in enumerate(k_of):
        s = de.t[j] - kn.t[k]
        q = pin.integrate(model, kn.q[k], kn.v[k] * s + 0.5 * kn.a[k] * s * s)
        worst = max(
            worst,
            np.abs(pin.difference(model, q, de.q[j])).max(),
            np.abs(kn.v[k] + kn.a[k] * s - de.v[j]).max(),
        )
    return float(worst)


def _force_qp_check(
    trajectory: Trajectory, dyn: Any, normals: np.ndarray, weight: float, mu: float
) -> Check:
    kn = trajectory.knots
    loaded = loaded_feet(kn.contact)
    residuals = np.zeros(kn.n)
    for k in range(kn.n):
        stance = np.flatnonzero(loaded[k])
        result = solve_force_qp(
            dyn.jacobians[k, stance][:, :, :6], dyn.rnea[k, :6], normals[k, stance], mu
        )
        residuals[k] = result.residual
    k = int(np.argmax(residuals))
    return Check.bound(
        "force_qp_residual",
        residuals[k],
        WRENCH_REL_TOL * weight,
        unit="N|N·m",
        where=f"knot {k}, t={kn.t[k]:.3f} s",
        description="OSQP: friction-cone forces from (q, v, a) alone realising the base wrench",
    )


def _dense_copy_checks(
    trajectory: Trajectory,
    model: pin.Model,
    foot_ids: list[int],
    weight: float,
    tau_lim: Any,
    mu: float,
) -> list[Check]:
    """The file's dense copy satisfies the dynamics, contact and torque checks too."""
    de = trajectory.dense
    dyn = evaluate_grid(model, de.q, de.v, de.a, de.forces, foot_ids)
    normals = _normals(trajectory, de.footholds)
    found = [checks.base_wrench(de.t, dyn.residual, weight, WRENCH_REL_TOL)]
    found += checks.contact_forces(
        de.t,
        de.forces,
        de.contact,
        normals,
        mu,
        0.0,  # between knots: unilateral contact (the minimum normal force is a knot margin)
        FORCE_TOL * weight,
        trajectory.foot_names,
    )
    found.append(
        checks.ratio_limit(
            "torque_limits", de.t, dyn.residual[:, 6:], tau_lim, trajectory.joint_names, ""
        )
    )
    return [
        replace(c, name=f"dense_{c.name}", description=f"dense copy: {c.description}".strip())
        for c in found
    ]
