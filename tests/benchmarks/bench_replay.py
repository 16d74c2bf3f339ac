"""``hexopt bench replay``: simulated seconds per wall second of the MuJoCo replay.

On the default problem's trajectory (``--trajectory FILE``, or planned here first with
``problems/default.toml``, which takes minutes), in one process:

- ``replay``: :func:`hexopt.sim.replay_trajectory` with the default controller (ff+pd), i.e.
  what ``hexopt replay`` and the plan's replay stage pay (the servo commands, the recording
  every 5 ms with contact forces, the fall check every 10 ms, the metrics);
- ``bare_mj_step``: the baseline: the same model, the same initial state and the same servo
  commands, stepped by a bare ``mj_step`` loop that records nothing.

Reported: simulated seconds per wall second of each, and ``replay / bare`` (the cost of what
hexopt adds around MuJoCo's integrator).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

DESCRIPTION = "MuJoCo replay of the default problem: simulated s per wall s vs a bare mj_step loop"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hexopt bench replay``."""
    parser.add_argument(
        "--trajectory", type=Path, help="trajectory.npz (default: plan problems/default.toml)"
    )


def _default_trajectory(folder: Path) -> Path:
    import hexopt
    from hexopt.paths import problems_dir

    result = hexopt.plan(problems_dir() / "default.toml", replay=False)
    if not result.ok:
        raise RuntimeError(f"the default problem did not verify: {result.verdict}")
    result.write(folder, pictures="none")
    return folder / "trajectory.npz"


def _bare_loop(sim: Any, trajectory: Any) -> tuple[float, float]:
    """Wall time [s] and simulated time [s] of a bare mj_step loop with the replay's commands."""
    import mujoco
    import numpy as np

    from hexopt.sim import ReplayGains
    from hexopt.sim.controller import configure_joint_servos, joint_gains, servo_commands
    from hexopt.sim.replay import _references

    dense = trajectory.dense
    dt = sim.options.timestep
    steps = int(round((dense.t[-1] - dense.t[0]) / dt))
    times = dense.t[0] + dt * np.arange(steps)
    q_ref, v_ref, tau_ff = _references(trajectory, times, sim.robot.nj)
    kp, kd = joint_gains("ff+pd", ReplayGains(), sim.tau_max)
    configure_joint_servos(sim, kp, kd)
    commands = servo_commands(kp, kd, q_ref, v_ref, tau_ff)
    data = sim.make_data()
    sim.set_state(data, dense.q[0], dense.v[0])
    model, ctrl, ai = sim.model, data.ctrl, sim.actuator_index
    start = time.perf_counter()
    for k in range(steps):
        ctrl[ai] = commands[k]
        mujoco.mj_step(model, data)
    return time.perf_counter() - start, steps * dt


def run(args: argparse.Namespace) -> dict:
    """Time the replay and the bare loop on the same trajectory."""
    from hexopt.io.trajectory_file import load_trajectory
    from hexopt.robot import load_robot
    from hexopt.sim.replay import replay_model, replay_trajectory

    with tempfile.TemporaryDirectory() as folder:
        path = args.trajectory or _default_trajectory(Path(folder))
        trajectory = load_trajectory(path)
    robot = load_robot(trajectory.robot)
    sim = replay_model(robot, trajectory)
    result = replay_trajectory(trajectory, robot, sim=sim)
    bare_wall, bare_simulated = _bare_loop(sim, trajectory)
    replay_rate = result.simulated_time / result.wall_time
    bare_rate = bare_simulated / bare_wall
    return {
        "trajectory": str(args.trajectory or "problems/default.toml (planned here)"),
        "timestep_s": sim.options.timestep,
        "simulated_s": result.simulated_time,
        "replay_wall_s": result.wall_time,
        "replay_sim_s_per_wall_s": replay_rate,
        "bare_mj_step_wall_s": bare_wall,
        "bare_mj_step_sim_s_per_wall_s": bare_rate,
        "ratio_replay_over_bare": replay_rate / bare_rate,
        "replay_walks": result.metrics.walks,
    }
