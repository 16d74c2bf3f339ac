"""The MuJoCo model of a robot on a terrain: :func:`build_sim_model` → :class:`SimModel`.

Built from the robot's URDF (read by MuJoCo itself, so its masses and inertias are an
independent reading of the file, checked against Pinocchio's by the tests) plus what the robot
description adds: a free joint for the base, a sphere of the description's radius and friction
μ at every foot, joint limits and effort limits (the description's overrides included) as
torque-limited motors. The terrain is the height field of :mod:`hexopt.sim.heightfield`.

Conventions: MuJoCo's free joint is ``qpos = [x y z qw qx qy qz]`` and ``qvel = [world linear
velocity, base-frame angular velocity]``; Pinocchio's (hexopt's) ``q = [x y z qx qy qz qw]`` and
``v = [base-frame linear, base-frame angular]``. :meth:`SimModel.to_mujoco` and
:meth:`SimModel.from_mujoco` convert; joints are matched by name, never by position.

Only the foot spheres touch the terrain and nothing collides with the robot itself: the URDF's
mesh geometry and visuals are dropped (MuJoCo cannot load ``package://`` meshes); its primitive
collision shapes are kept for pictures only. MuJoCo refuses inertia tensors with a
non-positive eigenvalue or breaking the triangle inequality (point masses and 1 mg placeholder
links of example-robot-data's ANYmal and HyQ); their principal moments are lifted to the
nearest valid ones (by at most the largest moment of that link: 3e-6 kg·m² for those
placeholders).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mujoco  # (hexopt.sim's __init__ chose the offscreen GL backend first)
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.errors import RobotModelError
from hexopt.sim.heightfield import height_field
from hexopt.sim.options import SimOptions
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

INERTIA_FLOOR = 1e-9  # [kg m^2]
TERRAIN_GEOM = "terrain"
ROBOT_GROUP = 2  # contype bit of the robot's foot spheres; the terrain has conaffinity 2


def _urdf_without_meshes(robot: Robot) -> str:
    """The robot's URDF as text, without visuals or mesh collisions, with valid inertias."""
    root = ET.parse(robot.urdf_path).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                if tag == "visual" or element.find("geometry/mesh") is not None:
                    link.remove(element)
        inertia = link.find("inertial/inertia")
        if inertia is not None:
            _lift_inertia(inertia)
    return ET.tostring(root, encoding="unicode")


def _lift_inertia(element: ET.Element) -> None:
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    a = {k: float(element.get(k, "0")) for k in keys}
    tensor = np.array(
        [
            [a["ixx"], a["ixy"], a["ixz"]],
            [a["ixy"], a["iyy"], a["iyz"]],
            [a["ixz"], a["iyz"], a["izz"]],
        ]
    )
    values, vectors = np.linalg.eigh(tensor)  # ascending
    if values[0] > INERTIA_FLOOR and values[0] + values[1] >= values[2]:
        return
    low = max(values[0], INERTIA_FLOOR)
    mid = max(values[1], values[2] - low, INERTIA_FLOOR)
    lifted = vectors @ np.diag([low, mid, max(values[2], INERTIA_FLOOR)]) @ vectors.T
    for key, (i, j) in zip(keys, [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
        element.set(key, repr(float(lifted[i, j])))


def sphere_centre_in_foot(robot: Robot, foot_frame_id: int) -> NDArray[np.float64]:
    """Centre of the foot sphere in the foot frame [m].

    The foot frame's origin is the point touching flat ground in the nominal standing posture
    (hexopt's convention), so the centre is one radius above it along world z in that posture.
    """
    data = robot.data()
    pin.framesForwardKinematics(robot.model, data, robot.neutral_with(robot.nominal_joint_angles))
    rotation = data.oMf[foot_frame_id].rotation
    return rotation.T @ np.array([0.0, 0.0, robot.foot_radius])


@dataclass(frozen=True)
class SimModel:
    """A compiled MuJoCo model of a robot on a terrain, with the maps hexopt needs.

    Attributes:
        model: The compiled ``mujoco.MjModel``.
        robot: The hexopt robot it was built from.
        terrain: The height map of the height field.
        options: The contact and integration settings.
        qpos_index: ``[nj]`` MuJoCo qpos address of each joint of ``robot.joint_names``.
        dof_index: ``[nj]`` MuJoCo qvel address of each joint of ``robot.joint_names``.
        actuator_index: ``[nj]`` MuJoCo actuator of each joint of ``robot.joint_names``.
        foot_geoms: ``[nf]`` geom id of each foot sphere (``robot.foot_frames`` order).
        foot_sites: ``[nf]`` site id at each foot frame origin (the planned contact point).
        base_body: Body id of the floating base.
        terrain_geom: Geom id of the height field.

    """

    model: Any
    robot: Robot
    terrain: HeightMap
    options: SimOptions
    qpos_index: NDArray[np.int64]
    dof_index: NDArray[np.int64]
    actuator_index: NDArray[np.int64]
    foot_geoms: NDArray[np.int64]
    foot_sites: NDArray[np.int64]
    base_body: int
    terrain_geom: int

    @property
    def tau_max(self) -> NDArray[np.float64]:
        """Effort limit of each joint [N m] (robot order)."""
        return np.asarray(self.robot.tau_max, dtype=float)

    def make_data(self) -> Any:
        """A fresh ``mujoco.MjData`` of the model."""
        return mujoco.MjData(self.model)

    def to_mujoco(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[Any, Any]:
        """MuJoCo ``(qpos, qvel)`` of Pinocchio ``(q, v)``."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        qpos = np.zeros(self.model.nq)
        qvel = np.zeros(self.model.nv)
        qpos[0:3] = q[0:3]
        qpos[3:7] = (q[6], q[3], q[4], q[5])
        qpos[self.qpos_index] = q[7:]
        rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().matrix()
        qvel[0:3] = rotation @ v[0:3]
        qvel[3:6] = v[3:6]
        qvel[self.dof_index] = v[6:]
        return qpos, qvel

    def from_mujoco(self, qpos: Any, qvel: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Pinocchio ``(q, v)`` of MuJoCo ``(qpos, qvel)``."""
        qpos = np.asarray(qpos, dtype=float)
        qvel = np.asarray(qvel, dtype=float)
        w, x, y, z = qpos[3:7] / np.linalg.norm(qpos[3:7])
        rotation = pin.Quaternion(w, x, y, z).matrix()
        q = np.concatenate([qpos[0:3], [x, y, z, w], qpos[self.qpos_index]])
        v = np.concatenate([rotation.T @ qvel[0:3], qvel[3:6], qvel[self.dof_index]])
        return q, v

    def set_state(self, data: Any, q: NDArray[np.float64], v: NDArray[np.float64]) -> None:
        """Put ``data`` in the Pinocchio state ``(q, v)`` and recompute its kinematics."""
        data.qpos[:], data.qvel[:] = self.to_mujoco(q, v)
        mujoco.mj_forward(self.model, data)


def _add_robot(spec: Any, robot: Robot) -> None:
    spec.compiler.fusestatic = True  # one MuJoCo body per Pinocchio joint
    spec.compiler.discardvisual = False
    base = spec.worldbody.first_body()
    base.add_freejoint()
    for geom in spec.geoms:  # URDF primitives: drawn, never collide
        geom.contype = 0
        geom.conaffinity = 0
        geom.group = 1
    bodies = {body.name: body for body in spec.bodies}
    model = robot.model
    for leg, frame_id in zip(robot.leg_names, robot.foot_frame_ids):
        frame = model.frames[frame_id]
        joint = frame.parentJoint
        body = bodies.get(_child_link(spec, model.names[joint]))
        if body is None:
            raise RobotModelError(robot.name, f"MuJoCo has no body for joint {model.names[joint]}")
        centre = frame.placement.act(sphere_centre_in_foot(robot, frame_id))
        sphere = body.add_geom()
        sphere.name = f"{leg}_foot_sphere"
        sphere.type = mujoco.mjtGeom.mjGEOM_SPHERE
        sphere.size = [robot.foot_radius, 0, 0]
        sphere.pos = centre
        sphere.contype = ROBOT_GROUP
        sphere.conaffinity = 0
        sphere.mass = 0.0
        sphere.rgba = [0.15, 0.15, 0.15, 1]
        site = body.add_site()
        site.name = f"{leg}_foot"
        site.pos = frame.placement.translation
        site.size = [0.005, 0, 0]
    joints = {joint.name: joint for joint in spec.joints}
    limits = zip(robot.joint_names, robot.q_lower, robot.q_upper, robot.tau_max)
    for name, lower, upper, effort in limits:
        if name not in joints:
            raise RobotModelError(robot.name, f"MuJoCo's reading of the URDF lacks joint {name}")
        joints[name].range = [float(lower), float(upper)]
        joints[name].limited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator = spec.add_actuator()
        actuator.name = f"{name}_motor"
        actuator.target = name
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.forcerange = [-float(effort), float(effort)]
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def _child_link(spec: Any, joint_name: str) -> str:
    for body in spec.bodies:
        for joint in body.joints:
            if joint.name == joint_name:
                return str(body.name)
    return ""


def _add_terrain(
    spec: Any, terrain: HeightMap, options: SimOptions, mu: float, near: Any = None
) -> None:
    field = height_field(terrain, options, near)
    hfield = spec.add_hfield()
    hfield.name = TERRAIN_GEOM
    hfield.nrow = field.nrow
    hfield.ncol = field.ncol
    hfield.size = field.size
    hfield.userdata = field.elevation.tolist()
    geom = spec.worldbody.add_geom()
    geom.name = TERRAIN_GEOM
    geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
    geom.hfieldname = TERRAIN_GEOM
    geom.pos = field.position
    geom.contype = 0
    geom.conaffinity = ROBOT_GROUP
    geom.friction = [mu, 0.0, 0.0]
    geom.rgba = [0.55, 0.5, 0.42, 1]
    light = spec.worldbody.add_light()
    light.pos = [field.position[0], field.position[1], 3.0]
    light.dir = [0, 0, -1]
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL


def _apply_options(spec: Any, robot: Robot, options: SimOptions) -> None:
    spec.option.timestep = options.timestep
    spec.option.integrator = {
        "euler": mujoco.mjtIntegrator.mjINT_EULER,
        "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    }[options.integrator]
    spec.option.cone = {
        "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC,
        "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL,
    }[options.cone]
    spec.option.impratio = options.impratio
    spec.option.gravity = [0.0, 0.0, -9.81]
    for geom in spec.geoms:
        geom.condim = options.condim
        geom.solref = list(options.solref)
        geom.solimp = list(options.solimp)
        geom.margin = options.contact_margin
        geom.gap = options.contact_margin  # detected within the margin, pushed only on touch
        if geom.type == mujoco.mjtGeom.mjGEOM_SPHERE and geom.contype == ROBOT_GROUP:
            geom.friction = [robot.mu, 0.0, 0.0]
    for joint in spec.joints:  # the plan's dynamics have no joint friction, damping or armature
        joint.damping = [0.0, 0.0, 0.0]
        joint.armature = 0.0
        joint.frictionloss = 0.0


def build_sim_model(
    robot: Robot,
    terrain: HeightMap,
    options: SimOptions | None = None,
    *,
    footholds: NDArray[np.float64] | None = None,
) -> SimModel:
    """Compile the MuJoCo model of ``robot`` standing on ``terrain``.

    Args:
        robot: The hexopt robot.
        terrain: The height map.
        options: Contact and integration settings (default :class:`SimOptions`).
        footholds: ``[..., 2 or 3]`` footholds [m] the feet will use: the height field must
            represent the map faithfully near them (None: everywhere).

    Raises:
        TerrainError: the terrain cannot be a MuJoCo height field (see
            :func:`hexopt.sim.heightfield.check_representable`).
        RobotModelError: MuJoCo cannot read the robot's URDF or lacks one of its joints.

    """
    options = options or SimOptions()
    try:
        spec = mujoco.MjSpec.from_string(_urdf_without_meshes(robot))
    except Exception as exc:  # mujoco raises ValueError with the parser's message
        raise RobotModelError(robot.name, f"MuJoCo cannot read the URDF: {exc}") from exc
    _add_robot(spec, robot)
    near = None if footholds is None else np.asarray(footholds, dtype=float)[..., :2].reshape(-1, 2)
    _add_terrain(spec, terrain, options, robot.mu, near)
    _apply_options(spec, robot, options)
    try:
        model = spec.compile()
    except Exception as exc:
        raise RobotModelError(robot.name, f"MuJoCo cannot compile the model: {exc}") from exc

    def ids(kind: Any, names: list[str]) -> NDArray[np.int64]:
        return np.array([mujoco.mj_name2id(model, kind, n) for n in names], dtype=np.int64)

    joint_ids = ids(mujoco.mjtObj.mjOBJ_JOINT, list(robot.joint_names))

    return SimModel(
        model=model,
        robot=robot,
        terrain=terrain,
        options=options,
        qpos_index=np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64),
        dof_index=np.array([model.jnt_dofadr[j] for j in joint_ids], dtype=np.int64),
        actuator_index=ids(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"{n}_motor" for n in robot.joint_names]),
        foot_geoms=ids(mujoco.mjtObj.mjOBJ_GEOM, [f"{g}_foot_sphere" for g in robot.leg_names]),
        foot_sites=ids(mujoco.mjtObj.mjOBJ_SITE, [f"{g}_foot" for g in robot.leg_names]),
        base_body=1,
        terrain_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TERRAIN_GEOM),
    )
