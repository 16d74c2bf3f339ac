"""A standing-still trajectory in static equilibrium, built with plain Pinocchio (no NLP).

A standard problem whose answer is known: the robot stands in its nominal posture, at rest,
with the least-norm contact forces that balance gravity. Tests use it as an oracle for the
verifier and the trajectory file; it is also the simplest valid ``trajectory.npz``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from hexopt.io.trajectory_file import Trajectory, TrajectoryGrid
from hexopt.paths import relative_to_repo
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def standing_trajectory(
    robot: Robot,
    terrain: HeightMap,
    n_knots: int = 5,
    duration: float = 1.0,
    dense_per_interval: int = 4,
) -> Trajectory:
    """Build the robot standing still above ``(0, 0)`` of ``terrain`` for ``duration`` [s].

    Args:
        robot: Loaded robot.
        terrain: Height map; it must be flat under the feet (the feet are put at the nominal
            standing posture, raised by the terrain height at the origin).
        n_knots: Knots of the grid.
        duration: Length of the trajectory [s].
        dense_per_interval: Dense samples per knot interval.

    """
    model, data = robot.model, robot.model.createData()
    q0 = robot.standing_configuration()
    q0[2] += float(terrain.height(0.0, 0.0))
    feet = robot.foot_positions(q0)
    base_rows = pin.rnea(model, data, q0, np.zeros(model.nv), np.zeros(model.nv))[:6]
    pin.computeJointJacobians(model, data, q0)
    pin.updateFramePlacements(model, data)
    jac = [
        pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
        for f in robot.foot_frame_ids
    ]
    a_base = np.hstack([j[:, :6].T for j in jac])
    f = np.linalg.lstsq(a_base, base_rows, rcond=None)[0].reshape(-1, 3)
    tau = pin.rnea(model, data, q0, np.zeros(model.nv), np.zeros(model.nv))
    tau = tau - sum(j.T @ fi for j, fi in zip(jac, f))

    def grid(n: int) -> TrajectoryGrid:
        nf = len(feet)
        return TrajectoryGrid(
            t=np.linspace(0.0, duration, n),
            q=np.tile(q0, (n, 1)),
            v=np.zeros((n, model.nv)),
            a=np.zeros((n, model.nv)),
            tau=np.tile(tau[6:], (n, 1)),
            forces=np.tile(f, (n, 1, 1)),
            contact=np.ones((n, nf), bool),
            feet=np.tile(feet, (n, 1, 1)),
            com=np.tile(robot.com(q0), (n, 1)),
            footholds=np.tile(feet, (n, 1, 1)),
        )

    return Trajectory(
        knots=grid(n_knots),
        dense=grid((n_knots - 1) * dense_per_interval + 1),
        joint_names=tuple(robot.joint_names),
        foot_names=tuple(robot.foot_frames),
        robot=robot.name,
        robot_urdf=relative_to_repo(robot.urdf_path),
        terrain=terrain,
        mu=float(robot.mu),
        settings={"min_normal_force": 1.0, "clearance": 0.02, "clearance_ramp": 0.25},
        solver={"name": "none", "status": "hand-made", "converged": True, "iterations": 0},
    )
