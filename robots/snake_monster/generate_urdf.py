"""Generate ``snake_monster.urdf`` from the Snake Monster parameter set (issue 2).

Run ``python robots/snake_monster/generate_urdf.py`` after changing a parameter of
:data:`SNAKE_MONSTER` below; the test suite checks that the committed URDF is what this script
writes. Other hexapods of the same layout call :func:`urdf_text` with their own
:class:`HexapodParameters`, robot name and provenance (``robots/daisy_like/generate_urdf.py``).
Every mass, length and limit of the Snake Monster comes from the published Snake Monster
kinematics and HEBI X-series actuator data; inertias are those of the simple shapes named next to
each part, combined with the parallel-axis theorem.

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

LEGS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")


@dataclass(frozen=True)
class Actuator:
    """One HEBI actuator module driving a joint.

    Attributes:
        model: HEBI model name (``"X5-4"``, ``"X8-16"``, ...), for the reader only.
        mass: Module mass [kg].
        size: Module housing box (x, y, z) [m]; its inertia is that of a solid box.
        limit: Joint position limit, symmetric about zero (+-) [rad].
        effort: Continuous torque limit [N m].
        velocity: Velocity limit [rad/s].
    """

    model: str
    mass: float
    size: tuple[float, float, float]
    limit: float
    effort: float
    velocity: float

    def __post_init__(self) -> None:
        values = (self.mass, *self.size, self.limit, self.effort, self.velocity)
        if min(values) <= 0:
            raise ValueError(f"actuator {self.model}: mass, size and limits must be > 0")


@dataclass(frozen=True)
class HexapodParameters:
    """The parameter set of a hexapod of the Snake Monster's layout [m, kg, kg m^2].

    Attributes:
        chassis_size: Chassis box (x, y, z) [m].
        chassis_mass: Chassis mass [kg].
        chassis_inertia: Chassis principal inertia (ixx, iyy, izz) about its centre [kg m^2].
        hip_x: x of the front, middle and rear hips in the base frame [m].
        hip_y: Lateral offset of every hip (left +, right -) [m].
        coxa: Yaw axis to pitch axis along the leg [m].
        femur: Pitch axis to knee axis [m].
        femur_mass: Femur tube mass [kg] (the knee actuator is added to it).
        femur_radius: Femur tube radius [m].
        tibia_out: Tibia segment outward from the knee [m].
        tibia_down: Tibia segment down to the foot sphere [m].
        tibia_mass: Tibia mass [kg], split between its two segments by length.
        tibia_radius: Tibia tube radius [m].
        foot_radius: Foot sphere radius [m].
        foot_mass: Foot sphere mass [kg].
        yaw_actuator: Actuator of J1 (yaw), housed at the hip.
        pitch_actuator: Actuator of J2 (pitch), carried by the coxa.
        knee_actuator: Actuator of J3 (knee), carried at the femur's end.
    """

    chassis_size: tuple[float, float, float]
    chassis_mass: float
    chassis_inertia: tuple[float, float, float]
    hip_x: tuple[float, float, float]
    hip_y: float
    coxa: float
    femur: float
    femur_mass: float
    femur_radius: float
    tibia_out: float
    tibia_down: float
    tibia_mass: float
    tibia_radius: float
    foot_radius: float
    foot_mass: float
    yaw_actuator: Actuator
    pitch_actuator: Actuator
    knee_actuator: Actuator

    def __post_init__(self) -> None:
        positive = {
            "chassis_size": min(self.chassis_size),
            "chassis_mass": self.chassis_mass,
            "chassis_inertia": min(self.chassis_inertia),
            "hip_y": self.hip_y,
            "coxa": self.coxa,
            "femur": self.femur,
            "femur_mass": self.femur_mass,
            "femur_radius": self.femur_radius,
            "tibia_out": self.tibia_out,
            "tibia_down": self.tibia_down,
            "tibia_mass": self.tibia_mass,
            "tibia_radius": self.tibia_radius,
            "foot_radius": self.foot_radius,
            "foot_mass": self.foot_mass,
        }
        bad = [name for name, value in positive.items() if value <= 0]
        if bad:
            raise ValueError(f"hexapod parameters must be > 0: {', '.join(bad)}")
        front, middle, rear = self.hip_x
        if not front > middle > rear:
            raise ValueError(f"hip_x must be (front, middle, rear), decreasing; got {self.hip_x}")

    @property
    def actuators(self) -> tuple[Actuator, Actuator, Actuator]:
        """The yaw, pitch and knee actuators of one leg."""
        return (self.yaw_actuator, self.pitch_actuator, self.knee_actuator)

    def hip_position(self, leg: str) -> tuple[float, float, float]:
        """Hip (leg mount) of ``leg`` (``"left_front"``, ...) in the base frame [m]."""
        side, position = leg.split("_")
        sign = 1.0 if side == "left" else -1.0
        x = dict(zip(("front", "middle", "rear"), self.hip_x))[position]
        return (x, sign * self.hip_y, 0.0)


# --- the Snake Monster's parameter set (issue 2) ---------------------------------------------
SNAKE_MONSTER = HexapodParameters(
    chassis_size=(0.30, 0.185, 0.076),
    chassis_mass=3.4,
    chassis_inertia=(0.0113, 0.0271, 0.0352),
    hip_x=(0.125, 0.0, -0.125),
    hip_y=0.0925,
    coxa=0.064,
    femur=0.127,
    femur_mass=0.323,
    femur_radius=0.016,
    tibia_out=0.074,
    tibia_down=0.185,
    tibia_mass=0.20,
    tibia_radius=0.012,  # collision/visual tube radius (not given; typical aluminium tube)
    foot_radius=0.0254,
    foot_mass=0.03,
    yaw_actuator=Actuator("X5-4", 0.335, (0.110, 0.074, 0.045), 1.05, 7.0, 3.35),
    pitch_actuator=Actuator("X8-9", 0.48, (0.110, 0.076, 0.045), 1.57, 20.0, 3.14),
    knee_actuator=Actuator("X5-9", 0.36, (0.110, 0.074, 0.045), 1.57, 13.0, 1.47),
)
SNAKE_MONSTER_PROVENANCE = "from the Snake Monster parameter set"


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
    actuator: Actuator | None = None,
) -> str:
    """Write a ``<joint>``; revolute joints take their limits from their actuator."""
    text = (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
    )
    if axis is not None:
        text += f'    <axis xyz="{_vec(axis)}"/>\n'
    if actuator is not None:
        text += (
            f'    <limit lower="{_f(-actuator.limit)}" upper="{_f(actuator.limit)}" '
            f'effort="{_f(actuator.effort)}" velocity="{_f(actuator.velocity)}"/>\n'
        )
    return text + "  </joint>\n"


def leg_xml(leg: str, p: HexapodParameters) -> str:
    """All links and joints of one leg of the hexapod ``p``."""
    sign = 1.0 if leg.startswith("left") else -1.0
    mount_yaw = sign * math.pi / 2
    yaw, pitch, knee = p.actuators
    pitch_axis = (0.0, -1.0, 0.0)
    coxa = box(pitch.mass, pitch.size, (p.coxa, 0, 0))
    femur = combine(
        rod(p.femur_mass, p.femur, p.femur_radius, (0, 0, 0), "+x"),
        box(knee.mass, knee.size, (p.femur, 0, 0)),
    )
    seg_out = p.tibia_mass * p.tibia_out / (p.tibia_out + p.tibia_down)
    tibia = combine(
        rod(seg_out, p.tibia_out, p.tibia_radius, (0, 0, 0), "+x"),
        rod(p.tibia_mass - seg_out, p.tibia_down, p.tibia_radius, (p.tibia_out, 0, 0), "-z"),
    )
    foot = sphere(p.foot_mass, p.foot_radius, (0, 0, p.foot_radius))
    x_rod = (0.0, math.pi / 2, 0.0)
    return "".join(
        [
            f"  <!-- leg {leg} -->\n",
            joint_xml(
                f"{leg}_j1_mount",
                "fixed",
                "base_link",
                f"{leg}_j1_actuator",
                p.hip_position(leg),
                (0, 0, mount_yaw),
            ),
            link_xml(
                f"{leg}_j1_actuator",
                box(yaw.mass, yaw.size, (-0.02, 0, 0)),
                shape_xml(f'<box size="{_vec(yaw.size)}"/>', (-0.02, 0, 0)),
            ),
            joint_xml(
                f"{leg}_j1_yaw",
                "revolute",
                f"{leg}_j1_actuator",
                f"{leg}_coxa",
                (0, 0, 0),
                axis=(0, 0, 1),
                actuator=yaw,
            ),
            link_xml(
                f"{leg}_coxa", coxa, shape_xml(f'<box size="{_vec(pitch.size)}"/>', (p.coxa, 0, 0))
            ),
            joint_xml(
                f"{leg}_j2_pitch",
                "revolute",
                f"{leg}_coxa",
                f"{leg}_femur",
                (p.coxa, 0, 0),
                axis=pitch_axis,
                actuator=pitch,
            ),
            link_xml(
                f"{leg}_femur",
                femur,
                shape_xml(
                    f'<cylinder radius="{_f(p.femur_radius)}" length="{_f(p.femur)}"/>',
                    (p.femur / 2, 0, 0),
                    x_rod,
                )
                + shape_xml(f'<box size="{_vec(knee.size)}"/>', (p.femur, 0, 0)),
            ),
            joint_xml(
                f"{leg}_j3_knee",
                "revolute",
                f"{leg}_femur",
                f"{leg}_tibia",
                (p.femur, 0, 0),
                axis=pitch_axis,
                actuator=knee,
            ),
            link_xml(
                f"{leg}_tibia",
                tibia,
                shape_xml(
                    f'<cylinder radius="{_f(p.tibia_radius)}" length="{_f(p.tibia_out)}"/>',
                    (p.tibia_out / 2, 0, 0),
                    x_rod,
                )
                + shape_xml(
                    f'<cylinder radius="{_f(p.tibia_radius)}" length="{_f(p.tibia_down)}"/>',
                    (p.tibia_out, 0, -p.tibia_down / 2),
                ),
            ),
            joint_xml(
                f"{leg}_foot_joint",
                "fixed",
                f"{leg}_tibia",
                f"{leg}_foot",
                (p.tibia_out, 0, -p.tibia_down - p.foot_radius),
            ),
            link_xml(
                f"{leg}_foot",
                foot,
                shape_xml(f'<sphere radius="{_f(p.foot_radius)}"/>', (0, 0, p.foot_radius)),
            ),
        ]
    )


def urdf_text(
    parameters: HexapodParameters = SNAKE_MONSTER,
    robot_name: str = "snake_monster",
    provenance: str = SNAKE_MONSTER_PROVENANCE,
) -> str:
    """Write the complete URDF document of a hexapod.

    Args:
        parameters: The hexapod's parameter set.
        robot_name: The URDF ``<robot name>``.
        provenance: Where the parameters come from, completing the header comment
            "Generated by generate_urdf.py <provenance>."
    """
    p = parameters
    chassis = Body(p.chassis_mass, np.zeros(3), np.diag(p.chassis_inertia))
    header = (
        '<?xml version="1.0"?>\n'
        f"<!-- Generated by generate_urdf.py {provenance}. -->\n"
        f'<robot name="{robot_name}">\n'
    )
    base = link_xml(
        "base_link", chassis, shape_xml(f'<box size="{_vec(p.chassis_size)}"/>', (0, 0, 0))
    )
    return header + base + "".join(leg_xml(leg, p) for leg in LEGS) + "</robot>\n"


def write_or_print(text: str, path: Path) -> int:
    """Write ``text`` to ``path`` (or print it with ``--stdout``): a generator's command line."""
    if "--stdout" in sys.argv:
        sys.stdout.write(text)
    else:
        path.write_text(text)
    return 0


def main() -> int:
    """Write ``snake_monster.urdf`` next to this script (or print it with ``--stdout``)."""
    return write_or_print(urdf_text(), HERE / "snake_monster.urdf")


if __name__ == "__main__":
    sys.exit(main())
