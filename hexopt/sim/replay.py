"""Replay a trajectory file in MuJoCo: :func:`replay_trajectory` → :class:`ReplayResult`.

The simulation starts from the file's first dense state and runs for the file's duration. At
every physics step the controller of :mod:`hexopt.sim.controller` turns the file's dense joint
references (linearly interpolated between samples) and torques into motor commands. The state
is recorded every ``record_interval`` seconds; the simulation stops early when the robot falls
(see :mod:`hexopt.sim.metrics`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import RobotModelError
from hexopt.io.trajectory_file import Trajectory
from hexopt.progress import progress_bar
from hexopt.sim.contacts import foot_contact_forces
from hexopt.sim.controller import (
    ReplayGains,
    check_controller,
    configure_joint_servos,
    joint_gains,
    servo_commands,
)
from hexopt.sim.metrics import FallCriteria, ReplayMetrics, fallen, replay_metrics
from hexopt.sim.model import SimModel, build_sim_model
from hexopt.sim.options import SimOptions

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

RECORD_INTERVAL = 0.005  # [s]
FALL_CHECK_EVERY = 2  # recorded samples between two fall checks (10 ms)


@dataclass(frozen=True)
class ReplayResult:
    """A simulated replay and its comparison with the plan.

    Attributes:
        t: ``[n]`` recorded times [s] (the file's time axis).
        q: ``[n, nq]`` simulated configurations (Pinocchio convention).
        v: ``[n, nv]`` simulated velocities (Pinocchio convention).
        forces: ``[n, nf, 3]`` simulated world-frame ground force on each foot [N].
        touching: ``[n, nf]`` whether each foot touches the ground.
        feet: ``[n, nf, 3]`` simulated foot-frame origins [m].
        tau: ``[n, nj]`` commanded torques before the motors' clipping [N·m].
        metrics: The figures of ``replay.json``.
        controller: ``"ff+pd"``, ``"pd"`` or ``"ff"``.
        gains: The PD gains.
        options: The MuJoCo settings.
        wall_time: Wall time of the simulation loop [s].

    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    forces: NDArray[np.float64]
    touching: NDArray[np.bool_]
    feet: NDArray[np.float64]
    tau: NDArray[np.float64]
    metrics: ReplayMetrics
    controller: str
    gains: ReplayGains
    options: SimOptions
    wall_time: float
    planned: dict[str, NDArray[Any]] = field(default_factory=dict, repr=False)

    @property
    def simulated_time(self) -> float:
        """Simulated seconds [s]."""
        return float(self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.simulated_time / max(self.wall_time, 1e-9)


def check_robot_matches(robot: Robot, trajectory: Trajectory) -> None:
    """Refuse a trajectory made for another robot.

    Raises:
        RobotModelError: the joint or foot names of the file are not the robot's.

    """
    if tuple(robot.joint_names) != tuple(trajectory.joint_names) or tuple(
        robot.foot_frames
    ) != tuple(trajectory.foot_names):
        raise RobotModelError(
            robot.name,
            f"the trajectory was made for robot {trajectory.robot!r}: its joints and feet "
            f"({len(trajectory.joint_names)} joints, feet {', '.join(trajectory.foot_names)}) "
            f"are not this robot's ({robot.nj} joints, feet {', '.join(robot.foot_frames)})",
            hint="replay with the robot the trajectory was made for (omit --robot)",
        )


def replay_model(
    robot: Robot, trajectory: Trajectory, options: SimOptions | None = None
) -> SimModel:
    """The MuJoCo model to replay ``trajectory`` on (its terrain, checked at its footholds).

    Raises:
        TerrainError: the terrain near the footholds cannot be a MuJoCo height field.

    """
    footholds = np.unique(np.round(trajectory.dense.footholds[..., :2].reshape(-1, 2), 6), axis=0)
    return build_sim_model(robot, trajectory.terrain, options, footholds=footholds)


def _references(trajectory: Trajectory, times: NDArray[np.float64], nj: int) -> tuple[Any, ...]:
    dense = trajectory.dense
    q = np.stack([np.interp(times, dense.t, dense.q[:, 7 + j]) for j in range(nj)], axis=1)
    v = np.stack([np.interp(times, dense.t, dense.v[:, 6 + j]) for j in range(nj)], axis=1)
    tau = np.stack([np.interp(times, dense.t, dense.tau[:, j]) for j in range(nj)], axis=1)
    return q, v, tau


def replay_trajectory(
    trajectory: Trajectory,
    robot: Robot,
    *,
    controller: str = "ff+pd",
    gains: ReplayGains | None = None,
    options: SimOptions | None = None,
    sim: SimModel | None = None,
    record_interval: float = RECORD_INTERVAL,
    fall: FallCriteria | None = None,
    progress: bool = False,
) -> ReplayResult:
    """Simulate ``trajectory`` on ``robot`` with the replay controller.

    Args:
        trajectory: A loaded trajectory file.
        robot: The robot it was made for.
        controller: ``"ff+pd"`` (torques + PD), ``"pd"`` (PD only) or ``"ff"`` (torques only).
        gains: PD gains (default :class:`ReplayGains`).
        options: MuJoCo settings (default :class:`SimOptions`).
        sim: A model built already for this robot and the trajectory's terrain.
        record_interval: Time between recorded samples [s].
        fall: When the robot counts as fallen (default :class:`FallCriteria`).
        progress: Show a progress bar.

    Raises:
        RobotModelError: the file was made for another robot.
        TerrainError: the file's terrain cannot be a MuJoCo height field.
        ConfigError: unknown controller.

    """
    check_controller(controller)
    check_robot_matches(robot, trajectory)
    gains = gains or ReplayGains()
    fall = fall or FallCriteria()
    sim = sim or replay_model(robot, trajectory, options)
    options = sim.options
    model, data = sim.model, sim.make_data()
    dense = trajectory.dense
    dt = options.timestep
    steps = int(round((dense.t[-1] - dense.t[0]) / dt))
    every = max(1, int(round(record_interval / dt)))
    step_times = dense.t[0] + dt * np.arange(steps)
    q_ref, v_ref, tau_ff = _references(trajectory, step_times, robot.nj)
    if controller == "pd":
        tau_ff = np.zeros_like(tau_ff)
    kp, kd = joint_gains(controller, gains, sim.tau_max)
    configure_joint_servos(sim, kp, kd)
    commands = servo_commands(kp, kd, q_ref, v_ref, tau_ff)
    ai = sim.actuator_index
    sim.set_state(data, dense.q[0], dense.v[0])
    log: dict[str, list[Any]] = {k: [] for k in ("t", "q", "v", "f", "touch", "feet", "tau")}

    qi, di = sim.qpos_index, sim.dof_index

    def record(t: float, k: int) -> bool:
        forces, touching = foot_contact_forces(sim, data)
        q, v = data.qpos[qi], data.qvel[di]
        tau = tau_ff[k] + kp * (q_ref[k] - q) + kd * (v_ref[k] - v)  # before clipping
        values = (t, data.qpos, data.qvel, forces, touching, data.site_xpos[sim.foot_sites], tau)
        for key, value in zip(log, values):
            log[key].append(np.array(value, copy=True))
        return len(log["t"]) % FALL_CHECK_EVERY == 0 and fallen(sim, data, robot, fall)

    start = time.perf_counter()
    record(float(dense.t[0]), 0)
    ctrl = data.ctrl
    fell = False
    bar = progress_bar(
        total=steps, desc="      replay", unit="step", disable=not progress, leave=False
    )
    with bar:
        for k in range(steps):
            ctrl[ai] = commands[k]
            mujoco.mj_step(model, data)
            if (k + 1) % every == 0 or k == steps - 1:
                bar.update(every)
                if record(float(step_times[k] + dt), min(k + 1, steps - 1)):
                    fell = True
                    break
    wall = time.perf_counter() - start
    fell = fell or fallen(sim, data, robot, fall)
    arrays = {k: np.array(v) for k, v in log.items()}
    states = [sim.from_mujoco(qpos, qvel) for qpos, qvel in zip(arrays["q"], arrays["v"])]
    arrays["q"] = np.array([q for q, _ in states])
    arrays["v"] = np.array([v for _, v in states])
    metrics = replay_metrics(trajectory, robot, arrays, fell)
    return ReplayResult(
        t=arrays["t"],
        q=arrays["q"],
        v=arrays["v"],
        forces=arrays["f"],
        touching=arrays["touch"],
        feet=arrays["feet"],
        tau=arrays["tau"],
        metrics=metrics,
        controller=controller,
        gains=gains,
        options=options,
        wall_time=wall,
    )
