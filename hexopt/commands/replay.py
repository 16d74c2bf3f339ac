"""``hexopt replay TRAJECTORY.npz``: does it walk? Simulate a trajectory file in MuJoCo.

Writes ``replay.npz``, ``replay.json``, ``replay.png`` and ``replay.gif`` into ``--out``
(default: the trajectory's folder). Exit status: 0 when the robot walks as planned (no fall,
errors within the bounds of :class:`hexopt.sim.metrics.WalkCriteria`), 6 when it does not, 2
for bad input (unreadable file, another robot, a terrain the height field cannot represent).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from hexopt.commands._exit_codes import VERDICT_CODES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt replay``."""
    parser = subparsers.add_parser(
        "replay",
        help="simulate a trajectory file in MuJoCo: does the robot walk?",
        description="Replay a trajectory.npz in MuJoCo (free-floating base, sphere feet, the "
        "terrain as a height field) with the file's torques as feed-forward plus joint PD.",
    )
    parser.add_argument("trajectory", type=Path, help="trajectory file (.npz)")
    parser.add_argument(
        "--controller",
        default="ff+pd",  # checked in run(): naming the choices here would import hexopt.sim
        help="ff+pd (default): torques + PD; pd: PD only (baseline); ff: torques only",
    )
    parser.add_argument("--robot", help="robot to replay on (default: the file's robot)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder")
    parser.add_argument("--no-video", action="store_true", help="skip replay.gif")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def format_replay(metrics: dict) -> str:
    """The lines ``hexopt replay`` prints, from the content of ``replay.json``."""
    video = metrics["video"]
    sphere = metrics.get("plan_sphere_feet") or {}
    lines = [
        f"simulated  {metrics['simulated_time']:.2f} of {metrics['planned_time']:.2f} s "
        f"({metrics['realtime_factor']:.2f}x real time)",
        "fell       " + (f"YES at t = {metrics['fall_time']:.2f} s" if metrics["fell"] else "no"),
        f"body       position error max {metrics['body_position_error_max'] * 100:.2f} cm, "
        f"orientation error max {math.degrees(metrics['body_orientation_error_max']):.2f} deg",
        f"feet       stance slip max {metrics['stance_slip_max'] * 1000:.1f} mm, "
        f"missed footholds {metrics['missed_footholds']} of {metrics['touchdowns']}, "
        f"contact lost {metrics['contact_lost_fraction'] * 100:.1f} % of stance",
        f"torques    saturated {metrics['torque_saturation_fraction'] * 100:.2f} % of samples",
        f"plan       planned sphere feet cut the terrain by up to "
        f"{sphere.get('sphere_penetration_max', 0.0) * 1000:.1f} mm; contact normals off by up to "
        f"{math.degrees(sphere.get('sphere_normal_error_max', 0.0)):.1f} deg",
        f"video      {video + ' rendering' if video else 'none'}",
    ]
    verdict = "walks as planned" if metrics["walks"] else "FAILS: " + "; ".join(metrics["failures"])
    lines.append(f"verdict    {verdict}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``hexopt replay``; returns the exit status."""
    from hexopt.io.trajectory_file import load_trajectory
    from hexopt.robot import load_robot
    from hexopt.sim.controller import check_controller
    from hexopt.sim.replay import check_robot_matches, replay_model, replay_trajectory
    from hexopt.sim.replay_files import write_replay

    check_controller(args.controller)

    trajectory = load_trajectory(args.trajectory)
    robot = load_robot(args.robot or trajectory.robot)
    check_robot_matches(robot, trajectory)
    sim = replay_model(robot, trajectory)
    out = args.out if args.out is not None else args.trajectory.parent
    result = replay_trajectory(
        trajectory, robot, controller=args.controller, sim=sim, progress=not args.quiet
    )
    names, summary = write_replay(out, result, trajectory, sim, video=not args.no_video)
    print(format_replay(summary))
    print(f"output     {out}/ ({', '.join(names)})")
    return VERDICT_CODES[
        "verified-walks" if result.metrics.walks else "verified-fails-in-simulation"
    ]
