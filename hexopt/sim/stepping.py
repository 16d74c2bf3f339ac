r"""The step simulator of the RL learner: one footstep of the search, simulated in MuJoCo.

A step (:class:`StepCommand`) is one phase of the footstep search: the body moves from its pose
to the next (``(x, y, z, yaw, roll, pitch)``, eased by a smoothstep), the swing feet from
their footholds to the chosen ones along a parabolic arc (apex ``step_height`` above the higher
end), and every stance foot holds where it stands. Each sample of this motion is turned into
joint targets by the robot's leg IK (:meth:`hexopt.robot.Robot.leg_ik_batch`) in the planned
body frame; the joints track them with **PD position servos** inside MuJoCo (gains relative
to the URDF effort limit, the force clipped at that limit; see :class:`SteppingOptions`), so
the body goes where the legs push it, and the ground and gravity decide whether it stays up.
A swing foot aims ``press_depth`` below its foothold so it loads the ground. The motion is
followed by ``settle_time`` holding the final targets.

**Stability** (:class:`StepOutcome`), measured in the simulation:

- ``slip`` [m]: largest horizontal displacement of a foot while it should stand — stance feet
  over the whole step, landed swing feet over the settle time;
- ``landing_error`` [m]: largest distance of a landed swing foot from where it was aimed (a
  foot that slid off an edge or stopped on a rim);
- ``tilt_error`` [rad]: rotation angle between the simulated and the planned final body
  orientation; ``tilt`` [rad]: angle of the body's z axis from the vertical;
- ``support_margin`` [m]: distance of the centre of mass's ground projection inside the
  polygon of the feet touching the ground at the end (negative outside);
- ``contacts_lost``: feet off the ground at the end (all should be down): no MuJoCo contact
  and more than ``contact_tolerance`` above the terrain under it (a foot hanging over an edge
  or stopped on a rim; a foot of a statically indeterminate stance that carries no load but
  rests on the ground is down);
- ``fell``: ``tilt > fall_tilt``, or the base lower than ``fall_height`` × the planned body
  height above its footholds, or fewer than three feet on the ground.

The score :attr:`StepOutcome.stability` in ``[−1, 0]`` (0: the step went exactly as
planned) is ``−(slip/slip_scale + landing_error/landing_scale + tilt_error/tilt_scale +
contacts_lost + [support_margin < 0])``, clipped at −1, and −1 after a fall.

**The world is MuJoCo's.** Stone and block corners have cells whose bilinear surface (what
hexopt plans on) and MuJoCo's two triangles differ by centimetres, which the replay refuses
(:func:`hexopt.sim.heightfield.check_representable`); the step simulator accepts them
(:data:`STEPPING_SIM`: ``max_twist`` of 1 m) because what it judges is how the simulated robot
fares on the simulated ground, corners as MuJoCo makes them.

**Vectorised**: :meth:`StepSimulator.step_many` steps many environments (each its own
``MjModel``/``MjData``: different terrains) in one call, on a thread pool; MuJoCo's ``mj_step``
releases the GIL, so the environments run in parallel.
"""

from __future__ import annotations

import copy
import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.frames import pose_rotations
from hexopt.footsteps.support import stability_margins
from hexopt.sim.model import SimModel, build_sim_model
from hexopt.sim.options import SimOptions
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

#: MuJoCo settings of the step simulator: :class:`SimOptions` defaults, any cell twist allowed.
STEPPING_SIM = SimOptions(max_twist=1.0)


@dataclass(frozen=True)
class SteppingOptions:
    """How a footstep is simulated and judged (same for every robot and terrain).

    Attributes:
        kp: Servo stiffness per N·m of effort limit [1/rad].
        kd: Servo damping per N·m of effort limit [s/rad].
        control_period: Period of the IK targets [s] (the servos run at every physics step,
            targets linearly interpolated in between).
        settle_time: Time holding the final targets after the motion [s].
        stand_time: Time the robot stands still before its first step [s].
        press_depth: How far below its foothold a swing foot aims [m].
        contact_tolerance: Height [m] above the terrain up to which a foot counts as down.
        slip_scale: Slip [m] that costs one unit of stability.
        landing_scale: Landing error [m] that costs one unit of stability.
        tilt_scale: Orientation error [rad] that costs one unit of stability.
        fall_tilt: Body tilt from the vertical [rad] counted as a fall.
        fall_height: Fraction of the planned body height below which the base counts as
            fallen.
        workers: Threads of :meth:`StepSimulator.step_many`.

    """

    kp: float = 40.0
    kd: float = 0.8
    control_period: float = 0.005
    settle_time: float = 0.15
    stand_time: float = 0.3
    press_depth: float = 0.002
    contact_tolerance: float = 0.005
    slip_scale: float = 0.02
    landing_scale: float = 0.03
    tilt_scale: float = 0.15
    fall_tilt: float = 0.6
    fall_height: float = 0.5
    workers: int = 2

    def __post_init__(self) -> None:
        for name in (
            "kp", "control_period", "slip_scale", "landing_scale", "tilt_scale", "fall_tilt",
        ):  # fmt: skip
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(name, value, "must be > 0")
        for name in ("kd", "settle_time", "stand_time", "press_depth", "contact_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(name, value, "must be >= 0")
        if not 0 < self.fall_height < 1:
            raise ConfigError("fall_height", self.fall_height, "must lie in (0, 1)")
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ConfigError("workers", self.workers, "must be a positive integer")


@dataclass(frozen=True)
class StepCommand:
    """One footstep: body pose and footholds before and after, which legs swing.

    Attributes:
        swing: ``[n_legs]`` True for the legs that step.
        feet_after: ``[n_legs, 3]`` footholds after the step [m] (stance entries ignored:
            stance feet hold where they stand).
        body_before: ``[6]`` planned body pose ``(x, y, z, yaw, roll, pitch)`` at the start.
        body_after: ``[6]`` planned body pose at the end.
        duration: Duration of the motion [s].
        step_height: Swing apex above the higher foothold [m].

    """

    swing: NDArray[np.bool_]
    feet_after: NDArray[np.float64]
    body_before: NDArray[np.float64]
    body_after: NDArray[np.float64]
    duration: float
    step_height: float


@dataclass(frozen=True)
class StepOutcome:
    """What the simulation says about one step (module doc).

    Attributes:
        slip: Largest slip of a standing foot [m].
        landing_error: Largest distance of a landed swing foot from its foothold [m].
        tilt_error: Final body orientation error [rad].
        tilt: Final body tilt from the vertical [rad].
        support_margin: Final margin of the CoM in the contact polygon [m].
        contacts_lost: Feet without ground contact at the end.
        fell: Whether the robot fell.
        stability: Score in ``[−1, 0]`` (module doc).
        foot_landing_error: ``[n_legs]`` per-foot landing error [m] (0 for stance feet).
        foot_slip: ``[n_legs]`` per-foot slip [m].
        foot_contact: ``[n_legs]`` feet down at the end (touching or within the tolerance).
        feet: ``[n_legs, 3]`` simulated foot positions at the end [m].

    """

    slip: float
    landing_error: float
    tilt_error: float
    tilt: float
    support_margin: float
    contacts_lost: int
    fell: bool
    stability: float
    foot_landing_error: NDArray[np.float64] = field(repr=False)
    foot_slip: NDArray[np.float64] = field(repr=False)
    foot_contact: NDArray[np.bool_] = field(repr=False)
    feet: NDArray[np.float64] = field(repr=False)


def _smoothstep(s: NDArray[np.float64]) -> NDArray[np.float64]:
    return s * s * (3.0 - 2.0 * s)


def _rotation_angle(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    cos = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


class SteppingEnv:
    """One robot on one terrain in MuJoCo, stepped by step commands.

    Args:
        robot: The hexopt robot.
        terrain: The height map.
        options: Stepping options.
        sim_options: MuJoCo contact and integration settings (default :data:`STEPPING_SIM`).

    """

    def __init__(
        self,
        robot: Robot,
        terrain: HeightMap,
        options: SteppingOptions | None = None,
        sim_options: SimOptions | None = None,
    ) -> None:
        self.opt = options or SteppingOptions()
        self.sim: SimModel = build_sim_model(robot, terrain, sim_options or STEPPING_SIM)
        self.robot = robot
        self.model = copy.deepcopy(self.sim.model)
        self._make_servos()
        self.data = mujoco.MjData(self.model)
        self.legs = tuple(robot.leg_names)
        self.leg_columns = [robot.leg_q_indices(leg) - 7 for leg in self.legs]
        self.dt = float(self.model.opt.timestep)
        self.physics_steps = 0

    def _make_servos(self) -> None:
        """Turn the torque motors into PD position servos clipped at the effort limit."""
        m, sim = self.model, self.sim
        tau = sim.tau_max
        for j, act in enumerate(sim.actuator_index):
            m.actuator_gaintype[act] = mujoco.mjtGain.mjGAIN_FIXED
            m.actuator_biastype[act] = mujoco.mjtBias.mjBIAS_AFFINE
            m.actuator_gainprm[act, :] = 0.0
            m.actuator_biasprm[act, :] = 0.0
            m.actuator_gainprm[act, 0] = self.opt.kp * tau[j]
            m.actuator_biasprm[act, 1] = -self.opt.kp * tau[j]
            m.actuator_biasprm[act, 2] = -self.opt.kd * tau[j]
            m.actuator_ctrlrange[act] = (self.robot.q_lower[j], self.robot.q_upper[j])
            m.actuator_forcelimited[act] = 1
            m.actuator_forcerange[act] = (-tau[j], tau[j])

    # --- kinematics ----------------------------------------------------------------------------

    def feet(self) -> NDArray[np.float64]:
        """``[n_legs, 3]`` foot contact points (foot frame origins) now [m]."""
        return np.array(self.data.site_xpos[self.sim.foot_sites])

    def joint_targets(
        self, body: NDArray[np.float64], feet: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``[K, nj]`` joint targets placing feet ``[K, n_legs, 3]`` from body poses ``[K, 6]``."""
        R = pose_rotations(body)
        local = np.einsum("kji,klj->kli", R, feet - body[:, None, :3])
        q = np.empty((len(body), len(self.robot.joint_names)))
        for k, (leg, cols) in enumerate(zip(self.legs, self.leg_columns)):
            q[:, cols] = self.robot.leg_ik_batch(leg, local[:, k])[0]
        return np.clip(q, self.robot.q_lower, self.robot.q_upper)

    def _down(self, feet: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Feet touching the terrain or within ``contact_tolerance`` above it."""
        terrain = self.sim.terrain
        inside = terrain.contains(feet[:, 0], feet[:, 1])
        x = np.where(inside, feet[:, 0], terrain.origin[0])
        y = np.where(inside, feet[:, 1], terrain.origin[1])
        gap = feet[:, 2] - terrain.height(x, y)
        return self._contacts() | (inside & (gap <= self.opt.contact_tolerance))

    def _contacts(self) -> NDArray[np.bool_]:
        geoms = {int(g): k for k, g in enumerate(self.sim.foot_geoms)}
        down = np.zeros(len(self.legs), bool)
        terrain = self.sim.terrain_geom
        for c in self.data.contact[: self.data.ncon]:
            for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                if b == terrain and int(a) in geoms:
                    down[geoms[int(a)]] = True
        return down

    # --- simulation ----------------------------------------------------------------------------

    def _track(self, targets: NDArray[np.float64], record: bool) -> NDArray[np.float64]:
        """Servo through ``targets [K, nj]`` (one per control period); feet ``[K, n, 3]``."""
        per = max(1, round(self.opt.control_period / self.dt))
        act = self.sim.actuator_index
        feet = np.empty((len(targets), len(self.legs), 3)) if record else np.empty((0, 0, 3))
        previous = targets[0]
        for k, target in enumerate(targets):
            for i in range(per):
                self.data.ctrl[act] = previous + (target - previous) * (i + 1) / per
                mujoco.mj_step(self.model, self.data)
            self.physics_steps += per
            previous = target
            if record:
                feet[k] = self.data.site_xpos[self.sim.foot_sites]
        return feet

    def reset(self, body: NDArray[np.float64], feet: NDArray[np.float64]) -> None:
        """Stand the robot at body pose ``[6]`` with feet ``[n_legs, 3]``, then let it settle."""
        body = np.asarray(body, dtype=float)
        joints = self.joint_targets(body[None], np.asarray(feet, dtype=float)[None])[0]
        R = pose_rotations(body[None])[0]
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R.ravel())
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0:3] = body[:3] + np.array([0.0, 0.0, 0.002])
        self.data.qpos[3:7] = quat
        self.data.qpos[self.sim.qpos_index] = joints
        mujoco.mj_forward(self.model, self.data)
        n = max(1, round(self.opt.stand_time / self.opt.control_period))
        self._track(np.repeat(joints[None], n, axis=0), record=False)

    def step(self, command: StepCommand) -> StepOutcome:
        """Simulate one footstep from the current state and judge it (module doc)."""
        opt = self.opt
        swing = np.asarray(command.swing, dtype=bool)
        start = self.feet()
        goal = np.where(swing[:, None], np.asarray(command.feet_after, dtype=float), start)
        n_move = max(2, round(command.duration / opt.control_period) + 1)
        s = np.linspace(0.0, 1.0, n_move)
        e = _smoothstep(s)
        body = command.body_before[None] + e[:, None] * (command.body_after - command.body_before)
        feet = start[None] + e[:, None, None] * (goal - start)[None]
        top = np.maximum(start[:, 2], goal[:, 2])
        lift = top + command.step_height - (start[:, 2] + e[:, None] * (goal[:, 2] - start[:, 2]))
        feet[..., 2] += np.where(swing[None], 4.0 * s[:, None] * (1.0 - s[:, None]) * lift, 0.0)
        feet[-1, swing, 2] -= opt.press_depth
        n_settle = max(1, round(opt.settle_time / opt.control_period))
        body = np.concatenate([body, np.repeat(body[-1:], n_settle, axis=0)])
        feet = np.concatenate([feet, np.repeat(feet[-1:], n_settle, axis=0)])
        simulated = self._track(self.joint_targets(body, feet), record=True)
        return self._judge(command, swing, start, goal, simulated, n_move)

    def _judge(
        self,
        command: StepCommand,
        swing: NDArray[np.bool_],
        start: NDArray[np.float64],
        goal: NDArray[np.float64],
        simulated: NDArray[np.float64],
        n_move: int,
    ) -> StepOutcome:
        opt = self.opt
        stance_slip = np.linalg.norm(simulated[:, :, :2] - start[None, :, :2], axis=2).max(0)
        landed = simulated[n_move - 1 :]
        settle_slip = np.linalg.norm(landed[:, :, :2] - landed[:1, :, :2], axis=2).max(0)
        foot_slip = np.where(swing, settle_slip, stance_slip)
        final = simulated[-1]
        foot_landing = np.where(swing, np.linalg.norm(final - goal, axis=1), 0.0)
        contact = self._down(final)
        R_sim = np.array(self.data.xmat[self.sim.base_body]).reshape(3, 3)
        R_plan = pose_rotations(np.asarray(command.body_after, dtype=float)[None])[0]
        tilt_error = _rotation_angle(R_plan, R_sim)
        tilt = float(np.arccos(np.clip(R_sim[2, 2], -1.0, 1.0)))
        com = np.array(self.data.subtree_com[self.sim.base_body])
        margin = float(stability_margins(final, contact, com)) if contact.sum() >= 3 else -1.0
        base_z = float(self.data.xpos[self.sim.base_body][2])
        planned_height = float(command.body_after[2] - np.mean(goal[:, 2]))
        height = base_z - float(np.mean(final[:, 2]))
        fell = bool(
            tilt > opt.fall_tilt
            or height < opt.fall_height * planned_height
            or contact.sum() < 3
            or not np.isfinite(self.data.qpos).all()
        )
        slip, landing = float(foot_slip.max()), float(foot_landing.max())
        lost = int((~contact).sum())
        penalty = slip / opt.slip_scale + landing / opt.landing_scale
        penalty += tilt_error / opt.tilt_scale + lost + float(margin < 0)
        stability = -1.0 if fell else -float(min(1.0, penalty))
        return StepOutcome(
            slip, landing, tilt_error, tilt, margin, lost, fell, stability,
            foot_landing, foot_slip, contact, final,
        )  # fmt: skip


class StepSimulator:
    """Many stepping environments stepped together (one per environment, own terrain).

    Args:
        options: Stepping options (``workers`` threads).

    """

    def __init__(self, options: SteppingOptions | None = None) -> None:
        self.opt = options or SteppingOptions()
        self._pool = ThreadPoolExecutor(max_workers=self.opt.workers)

    def make_env(self, robot: Robot, terrain: HeightMap) -> SteppingEnv:
        """A new environment of ``robot`` on ``terrain``."""
        return SteppingEnv(robot, terrain, self.opt)

    def step_many(self, envs: list[SteppingEnv], commands: list[StepCommand]) -> list[StepOutcome]:
        """Step every environment by its command, in parallel; outcomes in order."""
        if len(envs) != len(commands):
            raise ConfigError("commands", len(commands), f"need one per environment ({len(envs)})")
        if len(envs) == 1:
            return [envs[0].step(commands[0])]
        return list(self._pool.map(lambda ec: ec[0].step(ec[1]), zip(envs, commands)))

    def close(self) -> None:
        """Stop the thread pool."""
        self._pool.shutdown(wait=True)
