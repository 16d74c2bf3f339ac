"""``check_robot``: what hexopt needs from a URDF, item by item, instead of the first error.

Each finding is ``ok``, ``warning`` (usable, but probably not what the user wants: placeholder
limits, no foot sphere, numerical IK) or ``missing`` (hexopt cannot use the robot).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hexopt.errors import HexoptError
from hexopt.robot.description import RobotDescription, find_description
from hexopt.robot.loading import robot_from_description
from hexopt.robot.robot import Robot
from hexopt.robot.urdf import foot_sphere, parse_urdf_xml

PLACEHOLDER_LIMIT = 999.0  # effort [N m] or velocity [rad/s] at or above this is a placeholder
LEVELS = ("ok", "warning", "missing")


@dataclass(frozen=True)
class Finding:
    """One item of a robot check.

    Args:
        level: ``"ok"``, ``"warning"`` or ``"missing"``.
        item: What was checked (``"urdf"``, ``"feet"``, ``"limits"``, ...).
        message: What was found, and for problems how to fix it.

    """

    level: str
    item: str
    message: str


def _limit_findings(robot: Robot) -> list[Finding]:
    findings = []
    for label, values, unit in (
        ("effort", robot.tau_max, "N m"),
        ("velocity", robot.v_max, "rad/s"),
    ):
        bad = [n for n, x in zip(robot.joint_names, values) if not np.isfinite(x) or x <= 0]
        fake = [
            n
            for n, x in zip(robot.joint_names, values)
            if np.isfinite(x) and x >= PLACEHOLDER_LIMIT
        ]
        if bad:
            findings.append(Finding("missing", "limits", f"no {label} limit on {', '.join(bad)}"))
        elif fake:
            findings.append(
                Finding(
                    "warning",
                    "limits",
                    f"{label} limits >= {PLACEHOLDER_LIMIT:g} {unit} look like placeholders "
                    f"({len(fake)} joints); override them under [limits] in a robot.toml",
                )
            )
        else:
            findings.append(
                Finding("ok", "limits", f"{label} {values.min():g}..{values.max():g} {unit}")
            )
    span = robot.q_upper - robot.q_lower
    if np.any(~np.isfinite(span)) or np.any(span <= 0):
        findings.append(Finding("missing", "limits", "some joints have no position limits"))
    elif np.any(span > 2 * np.pi + 1e-9):
        wide = [n for n, x in zip(robot.joint_names, span) if x > 2 * np.pi + 1e-9]
        findings.append(
            Finding(
                "warning",
                "limits",
                f"position limits wider than a full turn look like placeholders ({len(wide)} "
                "joints); the footstep planner will accept any pose of these joints",
            )
        )
    else:
        findings.append(Finding("ok", "limits", "position limits on every joint"))
    return findings


def _foot_frame_findings(description: RobotDescription, robot: Robot) -> list[Finding]:
    if description.foot_frame != "contact":
        return []
    root = parse_urdf_xml(description.urdf)
    centred = []
    for frame in robot.foot_frames:
        sphere = foot_sphere(root, frame)
        if sphere is not None and np.linalg.norm(sphere[1]) < 1e-9 and sphere[0] > 0:
            centred.append(frame)
    if not centred:
        return []
    return [
        Finding(
            "warning",
            "feet",
            f"{', '.join(centred)} sit at the centre of their collision spheres, not at the "
            "ground contact point; set foot_frame = 'sphere_center' in a robot.toml",
        )
    ]


def _leg_findings(robot: Robot) -> list[Finding]:
    findings = [
        Finding("ok", "feet", f"{len(robot.leg_names)} feet: {', '.join(robot.foot_frames)}")
    ]
    for leg in robot.leg_names:
        method = robot.ik_method(leg)
        level = "ok" if method == "analytic" else "warning"
        note = "" if method == "analytic" else " (slower: about 2 ms per target)"
        findings.append(
            Finding(
                level, "ik", f"leg {leg}: {len(robot.leg_joints(leg))} joints, {method} IK{note}"
            )
        )
    if robot.foot_radius == 0:
        findings.append(
            Finding("warning", "feet", "no foot collision sphere: foot radius taken as 0 m")
        )
    return findings


def uneven_sides(robot: Robot) -> str:
    """Why the tripod and ripple gaits cannot walk this robot, or ``""`` when they can.

    Both pair the legs across the body, so they need as many left as right legs (a five-legged
    robot's tripod would leave two feet down, which no footstep plan can balance on).
    """
    from hexopt.gait.schedule import leg_layout, swing_groups

    left, right = leg_layout(robot.leg_names, robot.hip_positions)
    if len(left) == len(right):
        return ""
    groups = swing_groups("tripod", robot.leg_names, robot.hip_positions)
    down = len(robot.leg_names) - max(len(g) for g in groups)
    return (
        f"{len(robot.leg_names)} legs, {len(left)} left and {len(right)} right: the tripod gait "
        f"would leave {down} feet down and the ripple gait needs as many left as right legs; "
        "walk it with gait type 'wave'"
    )


def check_gait(robot: Robot, gait_type: str) -> None:
    """Fail early when a problem's gait cannot walk the robot (see :func:`uneven_sides`).

    Raises:
        ConfigError: a tripod or ripple gait on a robot with unequal sides.

    """
    from hexopt.errors import ConfigError

    reason = uneven_sides(robot) if gait_type in ("tripod", "ripple") else ""
    if reason:
        raise ConfigError(
            "gait.type", gait_type, reason, hint="set [gait] type = 'wave' in the problem file"
        )


def check_robot(name_or_path: str | Path) -> list[Finding]:
    """Check a robot name, ``robot.toml`` or URDF; returns every finding (never raises)."""
    try:
        description = find_description(name_or_path)
        robot = robot_from_description(description)
    except HexoptError as error:
        message = error.message + (f" ({error.hint})" if error.hint else "")
        return [Finding("missing", "model", message)]
    findings = [
        Finding(
            "ok",
            "model",
            f"{robot.name}: nq={robot.nq}, nv={robot.nv}, {robot.nj} actuated joints, "
            f"{robot.mass:.3f} kg",
        )
    ]
    if robot.mass <= 0:
        findings.append(Finding("missing", "inertia", "total mass is zero"))
    findings += _leg_findings(robot) + _foot_frame_findings(description, robot)
    try:
        uneven = uneven_sides(robot)
    except HexoptError as error:
        uneven = error.message
    if uneven:
        findings.append(Finding("warning", "gait", uneven))
    findings += _limit_findings(robot)
    try:
        robot.standing_configuration()
        findings.append(
            Finding("ok", "posture", f"nominal standing height {robot.nominal_body_height:.4f} m")
        )
    except HexoptError as error:
        findings.append(Finding("missing", "posture", error.message))
    if description.source is None:
        findings.append(
            Finding(
                "warning",
                "description",
                f"no robot.toml: friction coefficient defaults to {robot.mu}, nominal posture "
                "to zero angles",
            )
        )
    return findings
