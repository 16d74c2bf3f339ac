"""``hexopt robot info NAME|URDF`` and ``hexopt robot check URDF``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from hexopt.paths import relative_to_repo

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt robot`` with its ``info`` and ``check`` sub-commands."""
    parser = subparsers.add_parser("robot", help="robot models: info, check")
    sub = parser.add_subparsers(dest="robot_command", metavar="ACTION")
    info = sub.add_parser("info", help="DoF, mass, legs and feet, limits, nominal posture")
    info.add_argument("robot", help="shipped robot name, robot.toml or .urdf path")
    info.add_argument("--json", help="also write the information to this JSON file")
    info.set_defaults(func=run_info)
    check = sub.add_parser("check", help="report what hexopt needs that the URDF lacks")
    check.add_argument("robot", help="URDF path (or robot.toml / shipped name)")
    check.set_defaults(func=run_check)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def tripods(robot: Robot) -> list[tuple[str, ...]]:
    """Return the two alternating tripods of a six-legged robot (by hip side and x), else []."""
    if len(robot.leg_names) != 6:
        return []
    hips = robot.hip_positions
    left = sorted((i for i in range(6) if hips[i, 1] > 0), key=lambda i: -hips[i, 0])
    right = sorted((i for i in range(6) if hips[i, 1] <= 0), key=lambda i: -hips[i, 0])
    if len(left) != 3:
        return []
    names = robot.leg_names
    first = (names[left[0]], names[left[2]], names[right[1]])
    second = (names[right[0]], names[right[2]], names[left[1]])
    return [first, second]


def robot_info(robot: Robot) -> dict[str, Any]:
    """Everything ``hexopt robot info`` prints, as a plain dict."""
    import numpy as np

    from hexopt.robot.statics import static_stance

    q = robot.standing_configuration()
    stances = {"all feet": robot.leg_names}
    stances.update({f"tripod {i + 1}": t for i, t in enumerate(tripods(robot))})
    statics = {}
    for label, stance in stances.items():
        result = static_stance(robot, q, stance)
        worst = int(np.argmax(result.torque_ratio))
        statics[label] = {
            "legs": list(stance),
            "forces_N": result.forces.round(3).tolist(),
            "max_torque_ratio": float(result.torque_ratio[worst]),
            "worst_joint": robot.joint_names[worst],
            "torques_Nm": result.torques.round(4).tolist(),
            "feasible": result.feasible,
        }
    return {
        "name": robot.name,
        "spec": robot.spec,
        "urdf": relative_to_repo(robot.urdf_path),
        "nq": robot.nq,
        "nv": robot.nv,
        "nj": robot.nj,
        "mass_kg": robot.mass,
        "mu": robot.mu,
        "foot_radius_m": robot.foot_radius,
        "nominal_body_height_m": robot.nominal_body_height,
        "standing_height_range_m": list(robot.standing_height_range()),
        "legs": [
            {
                "name": leg,
                "foot": foot,
                "joints": list(robot.leg_joints(leg)),
                "ik": robot.ik_method(leg),
                "hip_m": hip.round(6).tolist(),
            }
            for leg, foot, hip in zip(robot.leg_names, robot.foot_frames, robot.hip_positions)
        ],
        "joints": [
            {
                "name": name,
                "lower_rad": lo,
                "upper_rad": hi,
                "v_max_rad_s": vm,
                "tau_max_Nm": tm,
                "nominal_rad": nom,
            }
            for name, lo, hi, vm, tm, nom in zip(
                robot.joint_names,
                robot.q_lower.tolist(),
                robot.q_upper.tolist(),
                robot.v_max.tolist(),
                robot.tau_max.tolist(),
                robot.nominal_joint_angles.tolist(),
            )
        ],
        "static_stance": statics,
    }


def format_info(info: dict) -> str:
    """Human-readable text of :func:`robot_info`."""
    lines = [
        f"robot {info['name']}  ({info['urdf']})",
        f"  DoF: nq={info['nq']} nv={info['nv']} actuated={info['nj']}"
        f"   mass {info['mass_kg']:.3f} kg   mu {info['mu']:g}"
        f"   foot radius {info['foot_radius_m']:.4f} m",
        f"  nominal body height {info['nominal_body_height_m']:.4f} m; feet reach their nominal"
        " spots on flat ground for body heights {:.3f}..{:.3f} m (joint limits only)".format(
            *info["standing_height_range_m"]
        ),
        "  legs:",
    ]
    for leg in info["legs"]:
        hip = ", ".join(f"{x:+.4f}" for x in leg["hip_m"])
        lines.append(
            f"    {leg['name']:<14} foot {leg['foot']:<20} hip ({hip}) m  {leg['ik']} IK"
            f"  joints {', '.join(leg['joints'])}"
        )
    lines.append(
        f"  {'joint':<24}{'lower':>9}{'upper':>9}{'v_max':>9}{'tau_max':>9}{'nominal':>9}"
        "   [rad, rad/s, N m]"
    )
    for j in info["joints"]:
        lines.append(
            f"  {j['name']:<24}{j['lower_rad']:>9.3f}{j['upper_rad']:>9.3f}"
            f"{j['v_max_rad_s']:>9.3f}{j['tau_max_Nm']:>9.2f}{j['nominal_rad']:>9.3f}"
        )
    lines.append("  static torques at the nominal posture (vertical foot forces):")
    for label, s in info["static_stance"].items():
        verdict = "within limits" if s["feasible"] else "NOT FEASIBLE"
        lines.append(
            f"    {label:<10} feet {', '.join(s['legs'])}: max |tau|/tau_max = "
            f"{s['max_torque_ratio']:.3f} at {s['worst_joint']} ({verdict})"
        )
    return "\n".join(lines)


def run_info(args: argparse.Namespace) -> int:
    """Print the robot's information (and write it to ``--json``)."""
    from hexopt.io.atomic import write_json_atomic
    from hexopt.robot import load_robot

    info = robot_info(load_robot(args.robot))
    print(format_info(info))
    if args.json:
        write_json_atomic(args.json, info)
    return 0


def run_check(args: argparse.Namespace) -> int:
    """Print every finding; exit 1 when something hexopt needs is missing."""
    from hexopt.robot.check import check_robot

    findings = check_robot(args.robot)
    for finding in findings:
        print(f"{finding.level:>8}  {finding.item:<12} {finding.message}")
    missing = [f for f in findings if f.level == "missing"]
    print(f"{len(missing)} missing, {sum(f.level == 'warning' for f in findings)} warning(s)")
    return 1 if missing else 0
