"""The step simulator for learning from simulated walks: one footstep at a time, many robots.

:class:`StepSimulator` holds ``n_envs`` robots on one terrain (one ``MjData`` each, one shared
``MjModel``). :meth:`StepSimulator.step` takes one :class:`StepCommand` per environment — the
body pose the footstep search gives, the footholds, which legs swing — and simulates it in
every environment at once (a thread per environment; MuJoCo releases the GIL while it steps).

How a step is driven: over ``duration`` the *reference* body moves from the previous command's
pose to the new one (smoothstep in time), each swing foot moves from its foothold to the new
one along an arc ``step_height`` above the higher end, and every stance foot stays on its
foothold. Every ``control_interval`` the feet's references, in the reference body's frame, go
through the robot's leg IK; the joints hold those angles by the replay's PD servos
(:class:`~hexopt.sim.controller.ReplayGains`, no feed-forward torque). Nothing closes the loop
on the measured body: what the robot does with it is what :class:`StepStability` measures.

Stability, measured from the simulation (every control interval):

- ``fell``: :func:`hexopt.sim.metrics.fallen` (tilt, body height, off the map);
- ``slip_max`` [m]: largest displacement of a stance foot from where it was at the step's start,
  while it touches;
- ``tilt_max`` [rad]: largest tilt of the base from vertical;
- ``support_margin_min`` [m]: smallest distance of the centre of mass's ground projection inside
  the polygon of the stance feet that touch, over the instants when at least 3 do (negative:
  outside; ``-inf`` when never 3);
- ``contact_lost``: stance feet out of contact for more than ``lost_after`` (20 ms) in total
  during the step (a touch-down bounce is not a loss);
- ``landing_error_max`` [m]: largest horizontal distance of a swing foot from its new foothold at
  the end; ``landed``: every swing foot touches at the end within ``landing_tolerance``;
- ``reachable``: the leg IK reached every reference of the step.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.support import stability_margin
from hexopt.sim.contacts import base_tilt, foot_contact_forces
from hexopt.sim.controller import ReplayGains, configure_joint_servos, servo_commands
from hexopt.sim.metrics import FallCriteria, fallen
from hexopt.sim.model import SimModel, build_sim_model
from hexopt.sim.options import SimOptions
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


@dataclass(frozen=True)
class StepCommand:
    """One footstep of one robot.

    Attributes:
        body: ``[6]`` body pose at the end of the step ``(x, y, z, yaw, roll, pitch)`` [m, rad]
            (the footstep search's convention).
        footholds: ``[n_feet, 3]`` world footholds at the end of the step [m] (stance feet:
            where they stand).
        swing: ``[n_feet]`` True for the legs that step.
        duration: Time of the step [s].
        step_height: Swing apex above the higher of lift-off and touch-down [m].

    """

    body: NDArray[np.float64]
    footholds: NDArray[np.float64]
    swing: NDArray[np.bool_]
    duration: float = 0.6
    step_height: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "body", np.asarray(self.body, dtype=float).reshape(6))
        object.__setattr__(self, "footholds", np.asarray(self.footholds, dtype=float))
        object.__setattr__(self, "swing", np.asarray(self.swing, dtype=bool))
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise ConfigError("duration", self.duration, "must be a positive time [s]")
        if self.footholds.shape != (len(self.swing), 3):
            raise ConfigError("footholds", self.footholds.shape, "must be [n_feet, 3]")


@dataclass(frozen=True)
class StepStability:
    """What one simulated footstep did (see the module docstring for the definitions)."""

    fell: bool
    slip_max: float
    tilt_max: float
    support_margin_min: float
    contact_lost: int
    landing_error_max: float
    landed: bool
    reachable: bool
    feet: NDArray[np.float64] = field(repr=False)
    body_position: NDArray[np.float64] = field(repr=False)


def body_rotation(body: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation of a ``(x, y, z, yaw, roll, pitch)`` pose: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return np.asarray(pin.rpy.rpyToMatrix(body[4], body[5], body[3]))


def _smoothstep(s: NDArray[np.float64]) -> NDArray[np.float64]:
    return s * s * (3.0 - 2.0 * s)


@dataclass
class _Env:
    data: Any
    body: NDArray[np.float64]
    feet: NDArray[np.float64]


class StepSimulator:
    """``n_envs`` robots on one terrain, stepped one footstep at a time, in parallel.

    Args:
        robot: The hexopt robot.
        terrain: The terrain (one MuJoCo height field for all environments).
        n_envs: Number of environments.
        options: MuJoCo settings (default :class:`SimOptions`).
        gains: Joint PD gains (default :class:`ReplayGains`).
        control_interval: Time between two IK references [s] (a multiple of the timestep).
        landing_tolerance: Horizontal distance [m] within which a swing foot has landed.
        threads: Worker threads (default: ``n_envs``, at most 8).

    Raises:
        TerrainError: the terrain cannot be a MuJoCo height field.

    """

    def __init__(
        self,
        robot: Robot,
        terrain: HeightMap,
        n_envs: int = 1,
        *,
        options: SimOptions | None = None,
        gains: ReplayGains | None = None,
        control_interval: float = 0.005,
        landing_tolerance: float = 0.02,
        threads: int | None = None,
    ) -> None:
        if n_envs < 1:
            raise ConfigError("n_envs", n_envs, "need at least one environment")
        self.robot = robot
        self.sim: SimModel = build_sim_model(robot, terrain, options)
        self.substeps = max(1, int(round(control_interval / self.sim.options.timestep)))
        self.control_interval = self.substeps * self.sim.options.timestep
        self.landing_tolerance = float(landing_tolerance)
        self.lost_after = 0.02  # [s] out of contact longer than this is a lost contact
        self.fall = FallCriteria()
        gains = gains or ReplayGains()
        self._kp = gains.kp * self.sim.tau_max
        self._kd = gains.kd * self.sim.tau_max
        configure_joint_servos(self.sim, self._kp, self._kd)
        self._envs = [
            _Env(self.sim.make_data(), np.zeros(6), np.zeros((0, 3))) for _ in range(n_envs)
        ]
        self._pool = ThreadPoolExecutor(max_workers=threads or min(n_envs, 8))

    @property
    def n_envs(self) -> int:
        """Number of environments."""
        return len(self._envs)

    def data(self, env: int) -> Any:
        """The ``MjData`` of environment ``env`` (to read, or to copy)."""
        return self._envs[env].data

    def close(self) -> None:
        """Stop the worker threads."""
        self._pool.shutdown(wait=True)

    def __enter__(self) -> StepSimulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- references ----------------------------------------------------------------------

    def _joint_references(
        self, bodies: NDArray[np.float64], feet: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], bool]:
        """``[K, nj]`` joint angles putting ``feet [K, nf, 3]`` under ``bodies [K, 6]``."""
        robot = self.robot
        q = np.tile(robot.nominal_joint_angles, (len(bodies), 1))
        rotations = np.array([body_rotation(b) for b in bodies])
        local = np.einsum("kji,kfj->kfi", rotations, feet - bodies[:, None, :3])
        reachable = True
        for i, leg in enumerate(robot.legs):
            angles, ok = robot.leg_ik_batch(leg.name, local[:, i])
            q[:, leg.q_indices - 7] = angles
            reachable &= bool(np.all(ok))
        return q, reachable

    def _state(self, body: NDArray[np.float64], joints: NDArray[np.float64]) -> NDArray[np.float64]:
        q = self.robot.neutral_with(joints)
        q[:3] = body[:3]
        q[3:7] = pin.Quaternion(body_rotation(body)).coeffs()
        return q

    # --- reset and step ------------------------------------------------------------------

    def reset(
        self, env: int, body: NDArray[np.float64], feet: NDArray[np.float64], settle: float = 0.2
    ) -> bool:
        """Put robot ``env`` with its base at ``body`` and its feet on ``feet``, and let it settle.

        Args:
            env: Environment index.
            body: ``[6]`` body pose ``(x, y, z, yaw, roll, pitch)`` [m, rad].
            feet: ``[n_feet, 3]`` world foot positions [m] (on the terrain).
            settle: Time [s] the robot then stands, holding the posture, so that every foot is
                loaded before the first step.

        Returns:
            Whether the leg IK reaches every foot.

        """
        body = np.asarray(body, dtype=float).reshape(6)
        feet = np.asarray(feet, dtype=float)
        joints, reachable = self._joint_references(body[None], feet[None])
        target = self._envs[env]
        target.body, target.feet = body.copy(), feet.copy()
        target.data.ctrl[self.sim.actuator_index] = servo_commands(
            self._kp, self._kd, joints[0], np.zeros_like(joints[0]), np.zeros_like(joints[0])
        )
        self.sim.set_state(target.data, self._state(body, joints[0]), np.zeros(self.robot.nv))
        steps = int(round(settle / self.sim.options.timestep))
        if steps:
            mujoco.mj_step(self.sim.model, target.data, nstep=steps)
        return reachable

    def _plan(
        self, env: _Env, command: StepCommand
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
        ticks = max(1, int(round(command.duration / self.control_interval)))
        s = np.arange(1, ticks + 1) / ticks
        w = _smoothstep(s)
        start, end = env.body, command.body
        yaw_end = start[3] + (end[3] - start[3] + np.pi) % (2 * np.pi) - np.pi
        end = np.r_[end[:3], yaw_end, end[4:]]
        bodies = start + w[:, None] * (end - start)
        feet = np.repeat(env.feet[None], ticks, axis=0)
        for i in np.flatnonzero(command.swing):
            a, b = env.feet[i], command.footholds[i]
            feet[:, i] = a + w[:, None] * (b - a)
            lift = command.step_height + 0.5 * abs(b[2] - a[2])
            feet[:, i, 2] += 4.0 * s * (1.0 - s) * lift
        joints, reachable = self._joint_references(bodies, feet)
        rates = np.gradient(joints, self.control_interval, axis=0)
        commands = servo_commands(self._kp, self._kd, joints, rates, np.zeros_like(joints))
        return commands, feet, reachable

    def _run(self, index: int, command: StepCommand) -> StepStability:
        env = self._envs[index]
        sim, data = self.sim, env.data
        commands, _, reachable = self._plan(env, command)
        stance = ~command.swing
        start = data.site_xpos[sim.foot_sites].copy()
        slip = tilt = 0.0
        margin = np.inf
        lost = np.zeros(len(stance))
        fell = False
        touching = np.zeros(len(stance), dtype=bool)
        for u in commands:
            data.ctrl[sim.actuator_index] = u
            mujoco.mj_step(sim.model, data, nstep=self.substeps)
            feet = data.site_xpos[sim.foot_sites]
            _, touching = foot_contact_forces(sim, data)
            down = stance & touching
            lost += (stance & ~touching) * self.control_interval
            if down.any():
                slip = max(slip, float(np.max(np.linalg.norm(feet[down] - start[down], axis=1))))
            tilt = max(tilt, base_tilt(data, sim.base_body))
            com = data.subtree_com[sim.base_body]
            if down.sum() >= 3:
                margin = min(margin, float(stability_margin(feet[:, :2], down, com[:2])))
            if fallen(sim, data, self.robot, self.fall):
                fell = True
                break
        feet = data.site_xpos[sim.foot_sites].copy()
        swing = command.swing
        errors = np.linalg.norm(feet[swing, :2] - command.footholds[swing, :2], axis=1)
        landing = float(errors.max(initial=0.0))
        landed = bool(not fell and np.all(touching[swing]) and landing <= self.landing_tolerance)
        env.body = command.body.copy()
        env.feet = np.where(swing[:, None], command.footholds, env.feet)
        return StepStability(
            fell=fell, slip_max=slip, tilt_max=tilt,
            support_margin_min=float(margin) if np.isfinite(margin) else float("-inf"),
            contact_lost=int(np.sum(lost > self.lost_after)),
            landing_error_max=landing, landed=landed,
            reachable=reachable, feet=feet, body_position=data.xpos[sim.base_body].copy(),
        )  # fmt: skip

    def step(self, commands: Sequence[StepCommand | None]) -> list[StepStability | None]:
        """Simulate one footstep in every environment whose command is not None (in parallel).

        Raises:
            ConfigError: not one command (or None) per environment.

        """
        if len(commands) != self.n_envs:
            raise ConfigError(
                "commands", len(commands), f"need one per environment ({self.n_envs})"
            )
        jobs = {
            i: self._pool.submit(self._run, i, c) for i, c in enumerate(commands) if c is not None
        }
        return [jobs[i].result() if i in jobs else None for i in range(self.n_envs)]
