"""``hexopt bench steps``: footsteps simulated per second by the step simulator vs bare mj_step.

The Snake Monster walks ``--steps`` tripod footsteps of 5 cm on flat ground in each of
``--envs`` environments of :class:`hexopt.sim.steps.StepSimulator` (threads, one MjData each),
in one process. The baseline, in the same job: the same number of physics steps on one MjData
of the same model by a bare ``mj_step`` loop (one thread, no new commands, no measurement),
started from the first environment's final state: the robot standing on its six feet, so it
pays the same contact detection (sphere vs height field dominates MuJoCo's step here).

Reported: footsteps per second, physics steps per second of both, and the ratio
``step simulator / bare`` (above 1 only where the threads beat one core).
"""

from __future__ import annotations

import argparse
import time

DESCRIPTION = "step simulator (threads, many envs) vs a bare mj_step loop: simulated steps/s"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hexopt bench steps``."""
    parser.add_argument("--envs", type=int, default=4, help="environments (4)")
    parser.add_argument("--steps", type=int, default=4, help="footsteps per environment (4)")
    parser.add_argument("--threads", type=int, default=None, help="worker threads (one per env)")


def run(args: argparse.Namespace) -> dict:
    """Walk every environment, then run the bare loop for the same number of physics steps."""
    import mujoco
    import numpy as np

    from hexopt.robot import load_robot
    from hexopt.sim.steps import StepCommand, StepSimulator
    from hexopt.terrain import make_terrain

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=2.5, width=1.2)
    q = robot.standing_configuration()
    body0 = np.array([q[0], q[1], q[2], 0.0, 0.0, 0.0])
    feet0 = robot.foot_positions(q)
    tripod = np.array([True, False, True, False, True, False])
    with StepSimulator(robot, terrain, n_envs=args.envs, threads=args.threads) as sim:
        for env in range(args.envs):
            sim.reset(env, body0, feet0, settle=0.0)
        body, feet = body0, feet0
        landed = 0
        start = time.perf_counter()
        for k in range(args.steps):
            swing = tripod if k % 2 == 0 else ~tripod
            feet = np.where(swing[:, None], feet + [0.05, 0.0, 0.0], feet)
            body = body + [0.025, 0, 0, 0, 0, 0]
            results = sim.step([StepCommand(body, feet, swing)] * args.envs)
            landed += sum(bool(r is not None and r.landed) for r in results)
        wall = time.perf_counter() - start
        duration = StepCommand(body, feet, tripod).duration
        physics = int(round(duration / sim.sim.options.timestep)) * args.steps * args.envs
        model = sim.sim.model
        data = mujoco.MjData(model)
        mujoco.mj_copyData(data, model, sim.data(0))
    begin = time.perf_counter()
    for _ in range(physics):
        mujoco.mj_step(model, data)
    bare = time.perf_counter() - begin
    return {
        "envs": args.envs,
        "footsteps": args.steps * args.envs,
        "footsteps_landed": landed,
        "physics_steps": physics,
        "step_simulator_wall_s": wall,
        "step_simulator_footsteps_per_s": args.steps * args.envs / wall,
        "step_simulator_physics_steps_per_s": physics / wall,
        "bare_mj_step_wall_s": bare,
        "bare_mj_step_physics_steps_per_s": physics / bare,
        "ratio_step_simulator_over_bare": bare / wall,
    }
