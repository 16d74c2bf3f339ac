"""Compare the symbolic twin with Pinocchio on random states (used by tests and ``bench twin``)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from hexopt.robot.robot import Robot
from hexopt.robot.twin import SymbolicTwin

State = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def random_states(robot: Robot, n: int, seed: int = 0) -> Iterator[State]:
    """Yield ``(q, v, a, F)``: joints uniform in the limits (<= 3), v, a ~ N(0, 1), F ~ N(0, 50)."""
    model = robot.model
    rng = np.random.default_rng(seed)
    lower = np.r_[-np.ones(7), np.maximum(robot.q_lower, -3)]
    upper = np.r_[np.ones(7), np.minimum(robot.q_upper, 3)]
    for _ in range(n):
        q = np.r_[
            rng.uniform(-1, 1, 3),
            pin.Quaternion(*rng.normal(size=4)).normalized().coeffs(),
            rng.uniform(lower[7:], upper[7:]),
        ]
        yield (
            q,
            rng.normal(size=model.nv),
            rng.normal(size=model.nv),
            rng.normal(scale=50.0, size=(3, len(robot.foot_frame_ids))),
        )


def pinocchio_values(
    robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, forces: np.ndarray
) -> dict[str, np.ndarray]:
    """Every twin output computed numerically by Pinocchio."""
    model, data = robot.model, robot.data()
    pin.forwardKinematics(model, data, q, v, a)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    feet = robot.foot_frame_ids
    jac = np.vstack(
        [pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in feet]
    )
    return {
        "foot_positions": np.array([data.oMf[f].translation for f in feet]).T,
        "foot_jacobians": jac,
        "foot_velocities": (jac @ v).reshape(-1, 3).T,
        "com": pin.centerOfMass(model, data, q),
        "centroidal_momentum": pin.computeCentroidalMomentum(model, data, q, v).vector.copy(),
        "rnea": pin.rnea(model, data, q, v, a) - jac.T @ forces.T.ravel(),
    }


def twin_values(
    twin: SymbolicTwin, q: np.ndarray, v: np.ndarray, a: np.ndarray, forces: np.ndarray
) -> dict[str, np.ndarray]:
    """Every twin output evaluated numerically."""
    return {
        "foot_positions": twin.foot_positions(q).full(),
        "foot_jacobians": twin.foot_jacobians(q).full(),
        "foot_velocities": twin.foot_velocities(q, v).full(),
        "com": twin.com(q).full().ravel(),
        "centroidal_momentum": twin.centroidal_momentum(q, v).full().ravel(),
        "rnea": twin.rnea(q, v, a, forces).full().ravel(),
    }


def max_errors(robot: Robot, n: int = 100, seed: int = 0) -> dict[str, float]:
    """Largest absolute twin-vs-Pinocchio difference of each output over ``n`` random states.

    Also checks ``integrate`` and ``difference`` against ``pin.integrate``/``pin.difference``
    with a random ``dv ~ N(0, 1)`` per state.
    """
    twin = SymbolicTwin(robot)
    rng = np.random.default_rng(seed + 1)
    worst: dict[str, float] = {}
    for q, v, a, forces in random_states(robot, n, seed):
        ref = pinocchio_values(robot, q, v, a, forces)
        got = twin_values(twin, q, v, a, forces)
        dv = rng.normal(size=robot.nv)
        q1 = pin.integrate(robot.model, q, dv)
        ref["integrate"], got["integrate"] = q1, twin.integrate(q, dv).full().ravel()
        ref["difference"] = pin.difference(robot.model, q, q1)
        got["difference"] = twin.difference(q, q1).full().ravel()
        for key, value in ref.items():
            worst[key] = max(worst.get(key, 0.0), float(np.max(np.abs(got[key] - value))))
    return worst
