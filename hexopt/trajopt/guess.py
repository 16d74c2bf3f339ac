"""Initial guess of the NLP from the plan: interpolated body, IK joints, static forces.

The guess configurations are also the references ``q_ref`` of the NLP's local coordinates
(:mod:`hexopt.trajopt.chart`), so the optimiser starts at ``delta = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from hexopt.trajopt.schedule import KnotSchedule

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

GRAVITY = 9.81


@dataclass(frozen=True)
class InitialGuess:
    """Guess at every knot (robot foot order).

    Attributes:
        q: ``[N, nq]`` configurations (body from the plan, legs by IK).
        v: ``[N, nv]`` finite-difference velocities (zero at both ends).
        a: ``[N, nv]`` finite-difference accelerations.
        forces: ``[N, nf, 3]`` static force distribution over the loaded feet [N].
        interval_end_forces: ``[N - 1, nf, 3]`` the static forces at the end of each interval
            (the configuration ``q[k+1]``) on the feet loaded over it (``loaded[k]``) [N]. On
            the last interval of a phase these differ from ``forces[k+1]``, which rest on the
            next phase's feet.
        unreachable: ``(knot, leg)`` pairs whose IK target was out of reach.

    """

    q: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    forces: NDArray[np.float64]
    interval_end_forces: NDArray[np.float64]
    unreachable: tuple[tuple[int, str], ...]


def static_forces(
    feet: NDArray[np.float64], com: NDArray[np.float64], weight: float
) -> NDArray[np.float64]:
    """Least-norm forces ``[n, 3]`` on feet ``[n, 3]`` balancing ``weight`` [N] at ``com`` [3].

    Solves ``Σ f_i = (0, 0, weight)`` and ``Σ (p_i − c) × f_i = 0`` in the least-squares sense.
    """
    n = len(feet)
    if n == 0:
        return np.zeros((0, 3))
    rows = np.zeros((6, 3 * n))
    for i, p in enumerate(feet):
        r = p - com
        rows[:3, 3 * i : 3 * i + 3] = np.eye(3)
        rows[3:, 3 * i : 3 * i + 3] = np.array(
            [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]
        )
    wrench = np.array([0.0, 0.0, weight, 0.0, 0.0, 0.0])
    return (np.linalg.pinv(rows) @ wrench).reshape(n, 3)


def initial_guess(robot: Robot, schedule: KnotSchedule) -> InitialGuess:
    """Guess the trajectory from the plan's schedule.

    Args:
        robot: A loaded :class:`hexopt.robot.Robot`.
        schedule: Knot grid of the plan, legs in the robot's order
            (:meth:`KnotSchedule.in_leg_order`).

    """
    model = robot.model
    n = schedule.n
    quats = schedule.body_quaternions()
    q = np.tile(robot.standing_configuration(), (n, 1))
    unreachable: list[tuple[int, str]] = []
    for k in range(n):
        q[k, :3] = schedule.body_position[k]
        q[k, 3:7] = quats[k]
        rot = Rotation.from_quat(quats[k]).as_matrix()
        for i, leg in enumerate(robot.leg_names):
            target_world = schedule.swing_reference[k, i]
            result = robot.leg_ik(leg, rot.T @ (target_world - schedule.body_position[k]))
            if not result.reachable:
                unreachable.append((k, leg))
            q[k, robot.leg_q_indices(leg)] = np.clip(
                result.q,
                robot.q_lower[robot.leg_q_indices(leg) - 7],
                robot.q_upper[robot.leg_q_indices(leg) - 7],
            )
    v = np.zeros((n, model.nv))
    dt = schedule.dt
    for k in range(1, n - 1):
        v[k] = pin.difference(model, q[k - 1], q[k + 1]) / (dt[k - 1] + dt[k])
    a = np.zeros((n, model.nv))
    a[:-1] = np.diff(v, axis=0) / dt[:, None]
    forces = np.zeros((n, len(robot.leg_names), 3))
    end_forces = np.zeros((n - 1, len(robot.leg_names), 3))
    weight = robot.mass * GRAVITY
    loaded, coms = schedule.loaded, [robot.com(q_k) for q_k in q]
    for k in range(n):
        feet = np.flatnonzero(loaded[k])
        forces[k, feet] = static_forces(schedule.footholds[k, feet], coms[k], weight)
        if k < n - 1:
            ends = schedule.footholds[k + 1, feet]
            end_forces[k, feet] = static_forces(ends, coms[k + 1], weight)
    return InitialGuess(q, v, a, forces, end_forces, tuple(unreachable))
