"""From the NLP's solution to a :class:`~hexopt.io.trajectory_file.Trajectory` (knots + dense).

The dense copy follows the same integration rule as the NLP (constant tangent-space
acceleration per interval, ``pinocchio.integrate``), so it is exact, not an approximation.
Dense forces: for feet in contact at both ends of an interval, the forces nearest the
piecewise-linear path through the knot forces and the NLP's forces at its dynamics samples
(:mod:`hexopt.trajopt.formulation.samples`) that realise the base rows of the dynamics at that
sample inside the friction pyramid and, given the limits, with the joint torques inside them
(:mod:`hexopt.trajopt.dense_forces`); zero on feet in the air. With a multiple of the NLP's
``dynamics_samples`` dense samples per interval, every NLP sample is a dense sample, whose
forces the NLP already made feasible. Dense torques are the joint rows of ``RNEA − Σ Jᵀf``
with those forces.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.io.trajectory_file import INTEGRATION_RULE, Trajectory, TrajectoryGrid
from hexopt.paths import relative_to_repo
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.dense_forces import ForceDistributor
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import KnotSchedule
from hexopt.trajopt.transcription import WalkingNLP

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def decode(nlp: WalkingNLP, w: NDArray[np.float64], n_feet: int) -> dict[str, NDArray[np.float64]]:
    """Knot arrays (rows = knots) and the cost terms from a decision vector."""
    q, v, a, f, tau, feet, com, samples, costs = (np.asarray(x) for x in nlp.outputs(w))
    n = q.shape[1]
    m = samples.shape[0] // (3 * n_feet)
    return {
        "sample_forces": samples.T.reshape(n, m, n_feet, 3),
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
    model: pin.Model,
    q: NDArray,
    v: NDArray,
    a: NDArray,
    forces: NDArray,
    stance: NDArray,
    foot_ids: list[int],
    normals: NDArray,
    mu: float,
    min_normal: float,
    tau_limits: NDArray | None,
) -> tuple[NDArray, NDArray, NDArray, NDArray, int]:
    """Dense forces realising the base wrench (see :mod:`dense_forces`), torques, feet, CoM."""
    data = model.createData()
    tau = np.zeros((len(q), model.nv - 6))
    feet = np.zeros((len(q), len(foot_ids), 3))
    com = np.zeros((len(q), 3))
    out_forces = forces.copy()
    failed = 0
    distributor = ForceDistributor(mu, min_normal)
    for k in range(len(q)):
        gen = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        jac = np.array(
            [pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in foot_ids]
        )
        down = np.flatnonzero(stance[k])
        torques = None if tau_limits is None else (jac[down][:, :, 6:], gen[6:], tau_limits)
        found = distributor.distribute(
            jac[down][:, :, :6], gen[:6], normals[k, down], forces[k, down], torques=torques
        )
        if found is None:
            failed += 1
        else:
            out_forces[k, down] = found
        for i, fid in enumerate(foot_ids):
            gen -= jac[i].T @ out_forces[k, i]
            feet[k, i] = data.oMf[fid].translation
        tau[k] = gen[6:]
        com[k] = pin.centerOfMass(model, data, q[k], False)
    return out_forces, tau, feet, com, failed


def dense_grid(
    robot: Robot,
    knots: TrajectoryGrid,
    per_interval: int,
    terrain: HeightMap,
    mu: float,
    min_normal: float,
    *,
    sample_forces: NDArray | None = None,
    tau_limits: NDArray | None = None,
) -> tuple[TrajectoryGrid, int]:
    """Resample the knot grid with ``per_interval`` samples per interval (plus the last knot).

    Args:
        robot: The robot.
        knots: The knot grid.
        per_interval: Dense samples per interval.
        terrain: Height map (normals at the footholds).
        mu: Friction coefficient.
        min_normal: Minimum normal force of the dense forces [N].
        sample_forces: ``[N, m, nf, 3]`` forces at the NLP's ``m`` dynamics samples of the
            interval each knot starts [N]; the dense forces follow the path through them.
        tau_limits: ``[nj]`` effort limits [N·m] the dense torques must respect (where forces
            that do exist).

    Returns the grid and the number of samples whose forces could not be made consistent.
    """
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
            else:
                f = _force_path(knots, sample_forces, k, frac)
                rows["forces"].append(np.where(both[:, None], f, 0.0))
            rows["contact"].append(both)
            rows["footholds"].append(knots.footholds[k])
    arrays = {key: np.asarray(value) for key, value in rows.items()}
    foot_ids = list(robot.foot_frame_ids)
    normals = terrain.normal(arrays["footholds"][..., 0], arrays["footholds"][..., 1])
    forces, tau, feet, com, failed = _frame_quantities(
        model, arrays["q"], arrays["v"], arrays["a"], arrays["forces"], arrays["contact"],
        foot_ids, normals, mu, min_normal, tau_limits,
    )  # fmt: skip
    arrays["forces"] = forces
    return TrajectoryGrid(tau=tau, feet=feet, com=com, **arrays), failed


def _force_path(knots: TrajectoryGrid, samples: NDArray | None, k: int, frac: float) -> NDArray:
    """Forces ``[nf, 3]`` at fraction ``frac`` of interval ``k`` on a piecewise-linear path.

    The path ``f_k → g_1 → … → g_m`` runs through the NLP's sample forces (the last at the
    interval's end), or ``f_k → f_k+1`` without samples.
    """
    if samples is None or samples.shape[1] == 0:
        nodes = np.stack([knots.forces[k], knots.forces[k + 1]])
    else:
        nodes = np.concatenate([knots.forces[k][None], samples[k]])
    pos = frac * (len(nodes) - 1)
    i = min(int(np.floor(pos)), len(nodes) - 2)
    return (1 - (pos - i)) * nodes[i] + (pos - i) * nodes[i + 1]


def dense_samples_per_interval(dynamics_samples: int, at_least: int = 10) -> int:
    """Dense samples per interval: the smallest multiple of ``dynamics_samples`` ≥ ``at_least``."""
    m = max(dynamics_samples, 1)
    return m * -(-at_least // m)


def make_trajectory(
    robot: Robot,
    terrain: HeightMap,
    schedule: KnotSchedule,
    decoded: dict[str, NDArray[np.float64]],
    options: TrajoptOptions,
    mu: float,
    robot_spec: str,
    solver_stats: dict[str, Any],
    dense_per_interval: int | None = None,
) -> Trajectory:
    """Assemble the trajectory (knots from the NLP, dense copy by the same rule).

    ``dense_per_interval`` defaults to :func:`dense_samples_per_interval` of the NLP's
    ``dynamics_samples`` (so every NLP sample is a dense sample).
    """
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
    per = dense_per_interval or dense_samples_per_interval(options.dynamics_samples)
    return assemble_trajectory(
        robot, knots, terrain, mu, robot_spec, trajectory_settings(options), solver_stats, per,
        sample_forces=decoded.get("sample_forces"),
        tau_limits=np.asarray(robot.tau_max) * options.tau_scale,
    )  # fmt: skip


def trajectory_settings(options: TrajoptOptions, friction: str | None = None) -> dict[str, Any]:
    """The limits a trajectory file records as its claims (``settings``), from ``options``.

    Args:
        options: The trajectory-optimisation options the trajectory was made with.
        friction: The friction model actually enforced, when it is not ``options.friction``
            (a peer solver that enforces the pyramid whatever the options say).

    """
    return {
        "min_normal_force": options.min_normal_force,
        "clearance": options.clearance,
        "clearance_ramp": options.clearance_ramp,
        "clearance_profile": "min(1, (min(tau, 1 - tau) / clearance_ramp)^2) * clearance",
        "tau_scale": options.tau_scale,
        "velocity_scale": options.velocity_scale,
        "com_margin": options.com_margin,
        "friction": friction or options.friction,
    }


def assemble_trajectory(
    robot: Robot,
    knots: TrajectoryGrid,
    terrain: HeightMap,
    mu: float,
    robot_spec: str,
    settings: dict[str, Any],
    solver_stats: dict[str, Any],
    dense_per_interval: int = 10,
    *,
    sample_forces: NDArray | None = None,
    tau_limits: NDArray | None = None,
) -> Trajectory:
    """A :class:`Trajectory` of ``knots`` with its dense copy made by the file's own rule.

    ``sample_forces`` and ``tau_limits``: see :func:`dense_grid`.
    """
    # between knots only unilateral contact is asked (f_n >= 0): the NLP's minimum normal force
    # is a margin at its knots; the dense forces need only be physically realisable
    dense, failed = dense_grid(
        robot, knots, dense_per_interval, terrain, mu, 0.0, sample_forces=sample_forces,
        tau_limits=tau_limits,
    )  # fmt: skip
    return Trajectory(
        knots=knots,
        dense=dense,
        joint_names=tuple(robot.joint_names),
        foot_names=tuple(robot.foot_frames),
        robot=robot_spec,
        robot_urdf=relative_to_repo(robot.urdf_path),
        terrain=terrain,
        mu=mu,
        integration=INTEGRATION_RULE,
        settings=settings,
        solver=solver_stats | {"dense_force_failures": failed},
    )
