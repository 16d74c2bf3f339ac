"""Generate ``snake_monster.urdf`` from the Snake Monster parameter set (issue 2).

Run ``python robots/snake_monster/generate_urdf.py`` after changing a parameter below; the test
suite checks that the committed URDF is what this script writes. Every mass, length and limit
comes from the published Snake Monster kinematics and HEBI X-series actuator data; inertias are
those of the simple shapes named next to each part, combined with the parallel-axis theorem.

Conventions (see README.md): base frame at the chassis centre, x forward, z up. Each leg has a
mount frame at its hip with x pointing outward (sideways), z up. J1 (yaw) turns about +z of the
mount frame; J2 (pitch) and J3 (knee) turn about -y of their frames, so positive J2 lifts the
femur and positive J3 swings the foot outward and up, on both sides of the body.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

# --- parameter set [m, kg, kg m^2, rad, N m, rad/s] -----------------------------------------
CHASSIS_SIZE = (0.30, 0.185, 0.076)
CHASSIS_MASS = 3.4
CHASSIS_INERTIA = (0.0113, 0.0271, 0.0352)
HIP_X = {"front": 0.125, "middle": 0.0, "rear": -0.125}
HIP_Y = 0.0925
COXA = 0.064
FEMUR = 0.127
FEMUR_MASS = 0.323
FEMUR_RADIUS = 0.016
TIBIA_OUT = 0.074
TIBIA_DOWN = 0.185
TIBIA_MASS = 0.20
TIBIA_RADIUS = 0.012  # collision/visual tube radius (not given; typical aluminium tube)
FOOT_RADIUS = 0.0254
FOOT_MASS = 0.03
ACTUATORS = {  # HEBI module: mass, box (x, y, z), limit (+-), effort, velocity
    "X5-4": (0.335, (0.110, 0.074, 0.045), 1.05, 7.0, 3.35),
    "X8-9": (0.48, (0.110, 0.076, 0.045), 1.57, 20.0, 3.14),
    "X5-9": (0.36, (0.110, 0.074, 0.045), 1.57, 13.0, 1.47),
}
LEGS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")


@dataclass(frozen=True)
class Body:
    """Rigid-body inertia: mass [kg], CoM [m] and inertia about the CoM [kg m^2], link frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def box(mass: float, size: tuple[float, float, float], com: tuple[float, float, float]) -> Body:
    """Solid box of the given size centred at ``com``."""
    a, b, c = size
    diag = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    return Body(mass, np.array(com, float), np.diag(diag))


def rod(
    mass: float, length: float, radius: float, start: tuple[float, float, float], direction: str
) -> Body:
    """Solid cylinder from ``start`` along ``direction`` (``"+x"`` or ``"-z"``)."""
    axis = {"+x": 0, "-z": 2}[direction]
    sign = 1.0 if direction[0] == "+" else -1.0
    diag = np.full(3, mass * (3 * radius**2 + length**2) / 12.0)
    diag[axis] = 0.5 * mass * radius**2
    com = np.array(start, float)
    com[axis] += sign * length / 2
    return Body(mass, com, np.diag(diag))


def sphere(mass: float, radius: float, com: tuple[float, float, float]) -> Body:
    """Solid sphere centred at ``com``."""
    return Body(mass, np.array(com, float), np.eye(3) * 0.4 * mass * radius**2)


def combine(*bodies: Body) -> Body:
    """One body equivalent to rigidly joined ``bodies`` (parallel-axis theorem)."""
    mass = sum(b.mass for b in bodies)
    com = sum(b.mass * b.com for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        d = b.com - com
        inertia += b.inertia + b.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Body(mass, com, inertia)


def _f(x: float) -> str:
    return f"{x:.10g}"


def _vec(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(_f(float(x)) for x in v)


def inertial_xml(body: Body) -> str:
    """``<inertial>`` element of ``body``."""
    i = body.inertia
    return (
        f'    <inertial>\n      <origin xyz="{_vec(body.com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(body.mass)}"/>\n'
        f'      <inertia ixx="{_f(i[0, 0])}" ixy="{_f(i[0, 1])}" ixz="{_f(i[0, 2])}" '
        f'iyy="{_f(i[1, 1])}" iyz="{_f(i[1, 2])}" izz="{_f(i[2, 2])}"/>\n    </inertial>\n'
    )


def shape_xml(geometry: str, xyz: tuple[float, ...], rpy: tuple[float, ...] = (0, 0, 0)) -> str:
    """Write matching ``<visual>`` and ``<collision>`` elements of one simple shape."""
    body = (
        f'      <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
        f"      <geometry>{geometry}</geometry>\n"
    )
    return f"    <visual>\n{body}    </visual>\n    <collision>\n{body}    </collision>\n"


def link_xml(name: str, body: Body | None, shapes: str = "") -> str:
    """Write a ``<link>`` with an optional inertial and its shapes."""
    inner = (inertial_xml(body) if body else "") + shapes
    return f'  <link name="{name}">\n{inner}  </link>\n'


def joint_xml(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: tuple[float, ...],
    rpy: tuple[float, ...] = (0, 0, 0),
    axis: tuple[float, ...] | None = None,
    actuator: str | None = None,
) -> str:
    """Write a ``<joint>``; revolute joints take their limits from the actuator table."""
    text = (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
    )
    if axis is not None:
        text += f'    <axis xyz="{_vec(axis)}"/>\n'
    if actuator is not None:
        _, _, limit, effort, velocity = ACTUATORS[actuator]
        text += (
            f'    <limit lower="{_f(-limit)}" upper="{_f(limit)}" effort="{_f(effort)}" '
            f'velocity="{_f(velocity)}"/>\n'
        )
    return text + "  </joint>\n"


def leg_xml(leg: str) -> str:
    """All links and joints of one leg."""
    side, position = leg.split("_")
    sign = 1.0 if side == "left" else -1.0
    hip = (HIP_X[position], sign * HIP_Y, 0.0)
    mount_yaw = sign * math.pi / 2
    m1, size1 = ACTUATORS["X5-4"][:2]
    m2, size2 = ACTUATORS["X8-9"][:2]
    m3, size3 = ACTUATORS["X5-9"][:2]
    pitch_axis = (0.0, -1.0, 0.0)
    coxa = box(m2, size2, (COXA, 0, 0))
    femur = combine(
        rod(FEMUR_MASS, FEMUR, FEMUR_RADIUS, (0, 0, 0), "+x"), box(m3, size3, (FEMUR, 0, 0))
    )
    seg_out = TIBIA_MASS * TIBIA_OUT / (TIBIA_OUT + TIBIA_DOWN)
    tibia = combine(
        rod(seg_out, TIBIA_OUT, TIBIA_RADIUS, (0, 0, 0), "+x"),
        rod(TIBIA_MASS - seg_out, TIBIA_DOWN, TIBIA_RADIUS, (TIBIA_OUT, 0, 0), "-z"),
    )
    foot = sphere(FOOT_MASS, FOOT_RADIUS, (0, 0, FOOT_RADIUS))
    x_rod = (0.0, math.pi / 2, 0.0)
    return "".join(
        [
            f"  <!-- leg {leg} -->\n",
            joint_xml(
                f"{leg}_j1_mount",
                "fixed",
                "base_link",
                f"{leg}_j1_actuator",
                hip,
                (0, 0, mount_yaw),
            ),
            link_xml(
                f"{leg}_j1_actuator",
                box(m1, size1, (-0.02, 0, 0)),
                shape_xml(f'<box size="{_vec(size1)}"/>', (-0.02, 0, 0)),
            ),
            joint_xml(
                f"{leg}_j1_yaw",
                "revolute",
                f"{leg}_j1_actuator",
                f"{leg}_coxa",
                (0, 0, 0),
                axis=(0, 0, 1),
                actuator="X5-4",
            ),
            link_xml(f"{leg}_coxa", coxa, shape_xml(f'<box size="{_vec(size2)}"/>', (COXA, 0, 0))),
            joint_xml(
                f"{leg}_j2_pitch",
                "revolute",
                f"{leg}_coxa",
                f"{leg}_femur",
                (COXA, 0, 0),
                axis=pitch_axis,
                actuator="X8-9",
            ),
            link_xml(
                f"{leg}_femur",
                femur,
                shape_xml(
                    f'<cylinder radius="{_f(FEMUR_RADIUS)}" length="{_f(FEMUR)}"/>',
                    (FEMUR / 2, 0, 0),
                    x_rod,
                )
                + shape_xml(f'<box size="{_vec(size3)}"/>', (FEMUR, 0, 0)),
            ),
            joint_xml(
                f"{leg}_j3_knee",
                "revolute",
                f"{leg}_femur",
                f"{leg}_tibia",
                (FEMUR, 0, 0),
                axis=pitch_axis,
                actuator="X5-9",
            ),
            link_xml(
                f"{leg}_tibia",
                tibia,
                shape_xml(
                    f'<cylinder radius="{_f(TIBIA_RADIUS)}" length="{_f(TIBIA_OUT)}"/>',
                    (TIBIA_OUT / 2, 0, 0),
                    x_rod,
                )
                + shape_xml(
                    f'<cylinder radius="{_f(TIBIA_RADIUS)}" length="{_f(TIBIA_DOWN)}"/>',
                    (TIBIA_OUT, 0, -TIBIA_DOWN / 2),
                ),
            ),
            joint_xml(
                f"{leg}_foot_joint",
                "fixed",
                f"{leg}_tibia",
                f"{leg}_foot",
                (TIBIA_OUT, 0, -TIBIA_DOWN - FOOT_RADIUS),
            ),
            link_xml(
                f"{leg}_foot",
                foot,
                shape_xml(f'<sphere radius="{_f(FOOT_RADIUS)}"/>', (0, 0, FOOT_RADIUS)),
            ),
        ]
    )


def urdf_text() -> str:
    """Write the complete URDF document."""
    chassis = Body(CHASSIS_MASS, np.zeros(3), np.diag(CHASSIS_INERTIA))
    header = (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by generate_urdf.py from the Snake Monster parameter set. -->\n"
        '<robot name="snake_monster">\n'
    )
    base = link_xml(
        "base_link", chassis, shape_xml(f'<box size="{_vec(CHASSIS_SIZE)}"/>', (0, 0, 0))
    )
    return header + base + "".join(leg_xml(leg) for leg in LEGS) + "</robot>\n"


def main() -> int:
    """Write ``snake_monster.urdf`` next to this script (or print it with ``--stdout``)."""
    text = urdf_text()
    if "--stdout" in sys.argv:
        sys.stdout.write(text)
    else:
        (HERE / "snake_monster.urdf").write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
