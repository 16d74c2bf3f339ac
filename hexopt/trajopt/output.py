"""From the NLP's solution to a :class:`~hexopt.io.trajectory_file.Trajectory` (knots + dense).

The dense copy follows the same integration rule as the NLP (constant tangent-space
acceleration per interval, ``pinocchio.integrate``), so it is exact, not an approximation.
Dense forces are linear between knots for feet in contact at both ends and zero otherwise;
dense torques are the joint rows of ``RNEA − Σ Jᵀf`` with those forces (the base rows hold
exactly only at the knots, where the NLP enforces them).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.io.trajectory_file import INTEGRATION_RULE, Trajectory, TrajectoryGrid
from hexopt.paths import relative_to_repo
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule
from hexopt.trajopt.transcription import WalkingNLP


def decode(nlp: WalkingNLP, w: NDArray[np.float64], n_feet: int) -> dict[str, NDArray[np.float64]]:
    """Knot arrays (rows = knots) and the cost terms from a decision vector."""
    q, v, a, f, tau, feet, com, costs = (np.asarray(x) for x in nlp.outputs(w))
    n = q.shape[1]
    return {
        "q": q.T,
        "v": v.T,
        "a": a.T,
        "forces": f.T.reshape(n, n_feet, 3),
        "tau": tau.T,
        "feet": feet.T.reshape(n, n_feet, 3),
        "com": com.T,
        "costs": costs.ravel(),
    }


def _frame_quantities(
    model: pin.Model, q: NDArray, v: NDArray, a: NDArray, forces: NDArray, foot_ids: list[int]
) -> tuple[NDArray, NDArray, NDArray]:
    data = model.createData()
    tau = np.zeros((len(q), model.nv - 6))
    feet = np.zeros((len(q), len(foot_ids), 3))
    com = np.zeros((len(q), 3))
    for k in range(len(q)):
        gen = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        for i, fid in enumerate(foot_ids):
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            gen -= jac.T @ forces[k, i]
            feet[k, i] = data.oMf[fid].translation
        tau[k] = gen[6:]
        com[k] = pin.centerOfMass(model, data, q[k], False)
    return tau, feet, com


def dense_grid(robot: Any, knots: TrajectoryGrid, per_interval: int) -> TrajectoryGrid:
    """Resample the knot grid with ``per_interval`` samples per interval (plus the last knot)."""
    model = robot.model
    rows: dict[str, list[Any]] = {name: [] for name in ("t", "q", "v", "a", "forces", "contact",
                                                        "footholds")}  # fmt: skip
    n = knots.n
    for k in range(n):
        last = k == n - 1
        dt = 0.0 if last else knots.t[k + 1] - knots.t[k]
        both = knots.contact[k] if last else knots.contact[k] & knots.contact[k + 1]
        for j in range(1 if last else per_interval):
            s = dt * j / per_interval
            frac = j / per_interval
            rows["t"].append(knots.t[k] + s)
            rows["q"].append(
                pin.integrate(model, knots.q[k], knots.v[k] * s + 0.5 * knots.a[k] * s * s)
            )
            rows["v"].append(knots.v[k] + knots.a[k] * s)
            rows["a"].append(knots.a[k])
            if j == 0:
                rows["forces"].append(knots.forces[k])
                rows["contact"].append(knots.contact[k])
            else:
                f = (1 - frac) * knots.forces[k] + frac * knots.forces[k + 1]
                rows["forces"].append(np.where(both[:, None], f, 0.0))
                rows["contact"].append(both)
            rows["footholds"].append(knots.footholds[k])
    arrays = {key: np.asarray(value) for key, value in rows.items()}
    foot_ids = list(robot.foot_frame_ids)
    tau, feet, com = _frame_quantities(
        model, arrays["q"], arrays["v"], arrays["a"], arrays["forces"], foot_ids
    )
    return TrajectoryGrid(tau=tau, feet=feet, com=com, **arrays)


def make_trajectory(
    robot: Any,
    terrain: HeightMap,
    schedule: KnotSchedule,
    decoded: dict[str, NDArray[np.float64]],
    options: TrajoptOptions,
    mu: float,
    robot_spec: str,
    solver_stats: dict[str, Any],
    dense_per_interval: int = 10,
) -> Trajectory:
    """Assemble the trajectory (knots from the NLP, dense copy by the same rule)."""
    knots = TrajectoryGrid(
        t=schedule.t,
        q=decoded["q"],
        v=decoded["v"],
        a=decoded["a"],
        tau=decoded["tau"],
        forces=decoded["forces"],
        contact=schedule.contact,
        feet=decoded["feet"],
        com=decoded["com"],
        footholds=schedule.footholds,
    )
    return Trajectory(
        knots=knots,
        dense=dense_grid(robot, knots, dense_per_interval),
        joint_names=tuple(robot.joint_names),
        foot_names=tuple(robot.foot_frames),
        robot=robot_spec,
        robot_urdf=relative_to_repo(robot.urdf_path),
        terrain=terrain,
        mu=mu,
        integration=INTEGRATION_RULE,
        settings={
            "min_normal_force": options.min_normal_force,
            "clearance": options.clearance,
            "clearance_ramp": options.clearance_ramp,
            "clearance_profile": "min(1, (min(tau, 1 - tau) / clearance_ramp)^2) * clearance",
            "tau_scale": options.tau_scale,
            "velocity_scale": options.velocity_scale,
            "com_margin": options.com_margin,
            "friction": options.friction,
        },
        solver=solver_stats,
    )
