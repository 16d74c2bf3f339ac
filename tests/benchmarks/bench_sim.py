"""``hexopt bench sim``: simulated steps per second of the RL step simulator vs bare ``mj_step``.

The one step simulator of hexopt (:mod:`hexopt.sim.stepping`: the learner's, and the one tutorial 6
shows). On one terrain (``--terrain``: ``flat`` or a family of :mod:`hexopt.terrain.families`,
seed 0; default rubble) with the Snake Monster, all in the same process:

- **baseline**: a bare ``mujoco.mj_step`` loop on one environment's model and data, with the
  servo targets held (no Python between physics steps);
- **step simulator, 1 thread**: ``--envs`` environments each taking ``--steps`` footsteps of the
  footstep search, stepped together by :meth:`StepSimulator.step_many` on one worker — IK
  targets, PD servos and judging included;
- the same on ``--workers`` threads (MuJoCo releases the GIL during ``mj_step``).

Also reported: the footsteps that held (no fall, every foot down, landed within 2 cm), a
check that the benchmark simulated real walking, not a robot lying on the ground.

Reported: physics steps per wall second of each, the step simulator's throughput relative to
the bare loop, and the speed-up of the threads over one. The machine may be shared: only the
ratios measured in this one job mean anything.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

DESCRIPTION = "RL step simulator (footsteps in MuJoCo, threads) vs a bare mj_step loop"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--terrain", default="rubble", help="flat or a terrain family [rubble]")
    parser.add_argument("--envs", type=int, default=4, help="environments stepped together [4]")
    parser.add_argument("--steps", type=int, default=4, help="footsteps per environment [4]")
    parser.add_argument("--workers", type=int, default=2, help="threads [2]")


def _commands(robot: Any, terrain: Any, n: int) -> tuple[Any, list[Any]]:
    from hexopt.footsteps.candidates import foothold_candidates
    from hexopt.footsteps.search import FootstepSearch, Goal, SearchStats
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait.options import GaitOptions
    from hexopt.gait.schedule import make_gait
    from hexopt.learning.reinforcement.episodes import LEARNER_PLANNER
    from hexopt.sim.stepping import StepCommand

    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(), robot.leg_names, robot.hip_positions)
    cost, valid = np.zeros(terrain.shape), np.ones(terrain.shape, bool)
    cands = foothold_candidates(terrain, cost, valid, max_cost=1.0)
    search = FootstepSearch(terrain, cost, valid, cands, geom, gait, LEARNER_PLANNER)
    goal = Goal(1.0, 0.0)
    start = node = search.start_node(0.0, 0.0, 0.0, goal)
    commands = []
    for _ in range(n):
        child = search.expand([node], goal, SearchStats(), 1)[0]
        commands.append(
            StepCommand(
                gait.swing_mask(node.phase),
                child.feet,
                node.body,
                child.body,
                gait.phase_durations[0],
                gait.step_height,
            )  # fmt: skip
        )
        node = child
    return start, commands


def _stepper(robot: Any, terrain: Any, start: Any, commands: list, envs: int, workers: int):
    from hexopt.sim.stepping import SteppingOptions, StepSimulator

    sim = StepSimulator(SteppingOptions(workers=workers))
    pool = [sim.make_env(robot, terrain) for _ in range(envs)]
    for env in pool:
        env.reset(start.body, start.feet)
        env.physics_steps = 0
    held = 0
    t0 = time.perf_counter()
    for command in commands:
        outcomes = sim.step_many(pool, [command] * envs)
        held += sum(
            not o.fell and o.contacts_lost == 0 and o.landing_error < 0.02 for o in outcomes
        )
    seconds = time.perf_counter() - t0
    sim.close()
    return sum(env.physics_steps for env in pool), seconds, pool[0], held


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Time the step simulator against the bare loop; return the figures."""
    import hexopt.sim  # noqa: F401, I001  (sets MUJOCO_GL before mujoco is first imported)
    import mujoco  # here, not at module level: `hexopt --help` loads every benchmark script

    from hexopt.robot import load_robot
    from hexopt.terrain import make_terrain
    from hexopt.terrain.families import make_family

    robot = load_robot("snake_monster")
    if args.terrain == "flat":
        terrain = make_terrain("flat", length=2.3, width=1.2, origin=(-0.5, -0.6))
    else:
        terrain = make_family(args.terrain, 0).heightmap
    start, commands = _commands(robot, terrain, args.steps)
    one = _stepper(robot, terrain, start, commands, args.envs, 1)
    many = _stepper(robot, terrain, start, commands, args.envs, args.workers)
    env, held = one[2], one[3]
    n_bare = one[0] // args.envs
    t0 = time.perf_counter()
    for _ in range(n_bare):
        mujoco.mj_step(env.model, env.data)
    bare = time.perf_counter() - t0
    rate_bare = n_bare / bare
    rate_one, rate_many = one[0] / one[1], many[0] / many[1]
    return {
        "terrain": args.terrain,
        "envs": args.envs,
        "footsteps_per_env": args.steps,
        "timestep_s": float(env.model.opt.timestep),
        "bare_mj_step_steps_per_s": round(rate_bare),
        "stepper_1_thread_steps_per_s": round(rate_one),
        f"stepper_{args.workers}_threads_steps_per_s": round(rate_many),
        "stepper_vs_bare_1_thread": round(rate_one / rate_bare, 3),
        f"speedup_{args.workers}_threads_vs_1": round(rate_many / rate_one, 3),
        "footsteps_landed_held": held,
        "footsteps_per_s": round(args.envs * args.steps / many[1], 2),
        "real_time_factor": round(rate_many * float(env.model.opt.timestep), 2),
        "note": "wall times on a shared machine; compare the ratios only",
    }
