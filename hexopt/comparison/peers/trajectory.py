"""A peer's solution (Crocoddyl states and controls) as a hexopt :class:`Trajectory`.

Knots are the shooting nodes: ``q, v`` from the states, ``a`` the contact-constrained forward
dynamics of each node (the acceleration the rule integrator held over the interval; zero at the
last knot, where the robot rests). Contact forces are recomputed here from ``(q, v, a, u)`` —
the least-squares solution of ``RNEA(q, v, a) − Sᵀu = Σ Jᵢᵀ fᵢ`` over the loaded feet, world
frame, at the foot-frame origins — rather than read from Crocoddyl's contact data; at the last
knot they are a static distribution in the friction pyramid. Torques are the joint rows of
``RNEA − Σ Jᵀf``. The dense copy is made by the same resampler as the NLP's
(:func:`hexopt.trajopt.output.dense_grid`). Nothing here judges the result: ``hexopt verify``
does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from hexopt.io.trajectory_file import Trajectory, TrajectoryGrid
from hexopt.trajopt.dense_forces import distribute_forces
from hexopt.trajopt.output import assemble_trajectory

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def _knot_forces(
    model: Any, data: Any, q: Any, v: Any, a: Any, u: Any, foot_ids: list[int], loaded: Any
) -> tuple[np.ndarray, np.ndarray]:
    """Forces ``[nf, 3]`` of the loaded feet realising ``(q, v, a, u)`` and the Jacobians."""
    gen = pin.rnea(model, data, q, v, a).copy()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = np.array(
        [pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in foot_ids]
    )
    forces = np.zeros((len(foot_ids), 3))
    down = np.flatnonzero(loaded)
    if len(down) and u is not None:
        rhs = gen - np.r_[np.zeros(6), u]
        stacked = np.hstack([jac[i].T for i in down])
        forces[down] = np.linalg.lstsq(stacked, rhs, rcond=None)[0].reshape(len(down), 3)
    return forces, jac


def peer_trajectory(
    robot: Robot,
    terrain: Any,
    schedule: Any,
    xs: np.ndarray,
    accelerations: np.ndarray,
    us: np.ndarray,
    settings: dict[str, Any],
    mu: float,
    robot_spec: str,
    solver_stats: dict[str, Any],
    dense_per_interval: int = 10,
) -> Trajectory:
    """Assemble the trajectory of a peer's solution.

    Args:
        robot: Loaded robot.
        terrain: The plan's height map.
        schedule: The knot grid (robot leg order).
        xs: ``[N, nq + nv]`` states.
        accelerations: ``[N - 1, nv]`` node accelerations.
        us: ``[N - 1, nj]`` joint torques [N·m].
        settings: The limits the verifier reads (``min_normal_force``, ``clearance``, ...).
        mu: Friction coefficient.
        robot_spec: The plan's robot name or path.
        solver_stats: Name, status, iterations, ... stored as ``solver_*``.
        dense_per_interval: Dense samples per knot interval.
    """
    model, data = robot.model, robot.model.createData()
    nq, n = robot.nq, schedule.n
    q, v = xs[:, :nq], xs[:, nq:]
    a = np.vstack([accelerations, np.zeros((1, robot.nv))])
    foot_ids = list(robot.foot_frame_ids)
    forces = np.zeros((n, len(foot_ids), 3))
    tau = np.zeros((n, robot.nv - 6))
    feet = np.zeros((n, len(foot_ids), 3))
    com = np.zeros((n, 3))
    normals = terrain.normal(schedule.footholds[..., 0], schedule.footholds[..., 1])
    loaded = schedule.loaded
    for k in range(n):
        u = us[k] if k < n - 1 else None
        forces[k], jac = _knot_forces(model, data, q[k], v[k], a[k], u, foot_ids, loaded[k])
        gen = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        if u is None:
            down = np.flatnonzero(loaded[k])
            found = distribute_forces(
                jac[down][:, :, :6], gen[:6], normals[k, down], np.zeros((len(down), 3)), mu,
                float(settings.get("min_normal_force", 0.0)),
            )  # fmt: skip
            if found is not None:
                forces[k, down] = found
        for i, fid in enumerate(foot_ids):
            gen -= jac[i].T @ forces[k, i]
        tau[k] = gen[6:]
        pin.forwardKinematics(model, data, q[k])
        pin.updateFramePlacements(model, data)
        feet[k] = [data.oMf[f].translation for f in foot_ids]
        com[k] = pin.centerOfMass(model, data, q[k], False)
    knots = TrajectoryGrid(
        t=schedule.t, q=q, v=v, a=a, tau=tau, forces=forces, contact=schedule.contact,
        feet=feet, com=com, footholds=schedule.footholds,
    )  # fmt: skip
    return assemble_trajectory(
        robot, knots, terrain, mu, robot_spec, settings, solver_stats, dense_per_interval
    )
