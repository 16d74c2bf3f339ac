"""``hexopt bench twin``: one evaluation of foot positions + CoM + RNEA, twin vs Pinocchio.

Per robot, on one random state ``(q, v, a, F)``, timed in the same process, medians over
``--calls`` calls (at least 1000):

- ``twin_s``: the twin's combined CasADi function ``foot_com_rnea(q, v, a, F)`` called from
  Python (numpy in, DM out), i.e. what a Python caller pays;
- ``twin_separate_s``: ``foot_positions(q)``, ``com(q)`` and ``rnea(q, v, a, F)`` as three calls;
- ``twin_mapped_per_eval_s``: the combined function mapped over 1000 states in one call, per
  state: the cost inside a CasADi graph (an NLP), without Python overhead;
- ``pinocchio_s``: the same quantities by Pinocchio: ``centerOfMass`` (kinematics pass),
  ``updateFramePlacements`` (feet), the world foot forces turned into joint-frame ``pin.Force``
  and ``rnea(q, v, a, fext)``;
- ``pinocchio_core_no_forces_s``: only the three C++ calls without contact forces (a lower
  bound: what is left of Pinocchio's cost without the Python work of the foot forces).

The ratios are ``twin / pinocchio``. It also reports the largest twin-vs-Pinocchio error of
every output over ``--samples`` random states.
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

from hexopt.benchmarking import median_time
from hexopt.errors import ConfigError
from hexopt.robot import SymbolicTwin, load_robot
from hexopt.robot.twin_check import max_errors, random_states

DESCRIPTION = "twin foot positions + CoM + RNEA vs Pinocchio (median of >= 1000 calls)"
ROBOTS = ("snake_monster", "solo12", "anymal", "hyq")
MAPPED = 1000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hexopt bench twin``."""
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), help="robots to time")
    parser.add_argument("--calls", type=int, default=2000, help="calls per median (>= 1000)")
    parser.add_argument("--samples", type=int, default=100, help="states for the accuracy check")


def pinocchio_evaluation(robot, data):  # noqa: ANN001, ANN201 - closure factory
    """A function ``(q, v, a, F) -> (feet, com, tau)`` computing it all with Pinocchio."""
    model = robot.model
    feet = [
        (model.frames[f].parentJoint, model.frames[f].placement.translation.copy(), f)
        for f in robot.foot_frame_ids
    ]

    def evaluate(q, v, a, forces):  # noqa: ANN001, ANN202
        com = pin.centerOfMass(model, data, q)
        pin.updateFramePlacements(model, data)
        positions = np.array([data.oMf[f].translation for _, _, f in feet]).T
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for k, (joint, point, _) in enumerate(feet):
            local = data.oMi[joint].rotation.T @ forces[:, k]
            fext[joint] += pin.Force(local, np.cross(point, local))
        tau = pin.rnea(model, data, q, v, a, fext)
        return positions, com, tau

    return evaluate


def time_robot(name: str, calls: int, samples: int) -> dict:
    """Timings and accuracy for one robot."""
    robot = load_robot(name)
    twin = SymbolicTwin(robot)
    q, v, a, forces = next(random_states(robot, 1, seed=11))
    evaluate = pinocchio_evaluation(robot, robot.data())
    got = twin.foot_com_rnea(q, v, a, forces)
    want = evaluate(q, v, a, forces)
    agreement = max(
        float(np.max(np.abs(g.full().reshape(np.shape(w)) - w))) for g, w in zip(got, want)
    )
    mapped = twin.foot_com_rnea.map(MAPPED)
    batch = [np.tile(x.reshape(-1, 1), (1, MAPPED)) for x in (q, v, a)]
    batch_f = np.tile(forces, (1, MAPPED))
    twin_s = median_time(lambda: twin.foot_com_rnea(q, v, a, forces), calls, warmup=20)
    separate_s = median_time(
        lambda: (twin.foot_positions(q), twin.com(q), twin.rnea(q, v, a, forces)), calls, 20
    )
    mapped_s = median_time(lambda: mapped(*batch, batch_f), max(calls // 100, 10), 2) / MAPPED
    pin_s = median_time(lambda: evaluate(q, v, a, forces), calls, warmup=20)
    model, data = robot.model, robot.data()

    def core() -> None:
        pin.centerOfMass(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.rnea(model, data, q, v, a)

    core_s = median_time(core, calls, warmup=20)
    return {
        "nq": robot.nq,
        "feet": len(robot.foot_frame_ids),
        "twin_s": twin_s,
        "twin_separate_s": separate_s,
        "twin_mapped_per_eval_s": mapped_s,
        "pinocchio_s": pin_s,
        "pinocchio_core_no_forces_s": core_s,
        "ratio_twin_over_pinocchio": twin_s / pin_s,
        "ratio_mapped_over_pinocchio": mapped_s / pin_s,
        "benchmark_state_max_abs_error": agreement,
        "max_abs_error_vs_pinocchio": max_errors(robot, samples, seed=0),
    }


def run(args: argparse.Namespace) -> dict:
    """Time every robot of ``--robots``."""
    if args.calls < 1000:
        raise ConfigError("--calls", args.calls, "must be at least 1000 for a stable median")
    return {
        "calls": args.calls,
        "samples": args.samples,
        "robots": {name: time_robot(name, args.calls, args.samples) for name in args.robots},
    }
