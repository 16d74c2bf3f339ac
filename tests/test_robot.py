"""The shipped robots load with the Robot API, limits and postures the other stages rely on."""

from __future__ import annotations

import importlib.util
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from hexopt.errors import ConfigError
from hexopt.paths import robots_dir
from hexopt.robot import load_robot
from hexopt.robot.statics import static_stance

ROBOTS = ("snake_monster", "daisy_like", "solo12", "anymal", "hyq")


def _generator(robot="snake_monster"):
    path = robots_dir() / robot / "generate_urdf.py"
    spec = importlib.util.spec_from_file_location(f"{robot}_generator", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need their module registered
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def gen():
    return _generator()


@pytest.fixture(scope="module")
def robots():
    return {name: load_robot(name) for name in ROBOTS}


@pytest.fixture(scope="module")
def hexapod(robots):
    return robots["snake_monster"]


def test_committed_urdf_is_generated(gen):
    """The committed URDF is exactly what generate_urdf.py writes from the parameter set."""
    assert (robots_dir() / "snake_monster" / "snake_monster.urdf").read_text() == gen.urdf_text()


def test_daisy_like_urdf_is_generated_and_torque_tight(robots):
    """The Daisy-like hexapod's URDF is its generator's output: about 20 kg, 0.325 m femur and
    tibia, 9 N·m yaw and 16 N·m pitch and knee joints, and its tripod stance needs most of the
    knee torque (torque-tight)."""
    gen = _generator("daisy_like")
    assert (robots_dir() / "daisy_like" / "daisy_like.urdf").read_text() == gen.urdf_text()
    robot = robots["daisy_like"]
    assert 19.5 < robot.mass < 21.5
    assert gen.DAISY_LIKE.femur == gen.DAISY_LIKE.tibia_down == 0.325
    assert [a.model for a in gen.DAISY_LIKE.actuators] == ["X8-9", "X8-16", "X8-16"]
    np.testing.assert_allclose(sorted(set(np.round(robot.tau_max, 6))), [9.0, 16.0])
    tripod = [leg for leg in robot.leg_names if leg in ("left_front", "left_rear", "right_middle")]
    stance = static_stance(robot, robot.standing_configuration(), tripod)
    assert stance.feasible and 0.75 < stance.torque_ratio.max() < 1.0


def test_hexapod_parameters_are_validated(gen):
    """A non-positive length or mass, or hips out of front-middle-rear order, is refused at
    construction, naming the field."""
    from dataclasses import replace

    with pytest.raises(ValueError, match="femur_mass"):
        replace(gen.SNAKE_MONSTER, femur_mass=0.0)
    with pytest.raises(ValueError, match="hip_x"):
        replace(gen.SNAKE_MONSTER, hip_x=(0.0, 0.125, -0.125))
    with pytest.raises(ValueError, match="X5-4"):
        replace(gen.SNAKE_MONSTER.yaw_actuator, effort=-1.0)


def test_hexapod_sizes_and_names(hexapod):
    """18 actuated joints, 6 legs of 3 joints in model order, feet aligned with legs."""
    assert (hexapod.nq, hexapod.nv, hexapod.nj) == (25, 24, 18)
    assert len(hexapod.leg_names) == 6 == len(hexapod.foot_frames)
    for leg, foot, frame_id in zip(hexapod.leg_names, hexapod.foot_frames, hexapod.foot_frame_ids):
        assert foot.startswith(leg) and hexapod.model.frames[frame_id].name == foot
        joints = hexapod.leg_joints(leg)
        assert len(joints) == 3
        idx = hexapod.leg_q_indices(leg)
        assert [hexapod.joint_names[i - 7] for i in idx] == list(joints)
        assert [hexapod.model.idx_vs[hexapod.model.getJointId(j)] for j in joints] == list(idx - 1)


def test_hexapod_mass_matches_parameter_set(gen, hexapod):
    """Total mass = chassis + 6 x (three actuators, femur, tibia, foot), about 13.8 kg."""
    p = gen.SNAKE_MONSTER
    actuators = sum(a.mass for a in p.actuators)
    leg = actuators + p.femur_mass + p.tibia_mass + p.foot_mass
    assert hexapod.mass == pytest.approx(p.chassis_mass + 6 * leg, abs=1e-9)
    assert hexapod.mass == pytest.approx(13.8, abs=0.05)


def test_hexapod_limits_match_actuators(gen, hexapod):
    """Each joint's position, velocity and effort limits are its HEBI actuator's."""
    p = gen.SNAKE_MONSTER
    for kind, actuator in zip(("j1_yaw", "j2_pitch", "j3_knee"), p.actuators):
        limit, effort, velocity = actuator.limit, actuator.effort, actuator.velocity
        mask = np.array([name.endswith(kind) for name in hexapod.joint_names])
        assert mask.sum() == 6
        assert np.allclose(hexapod.q_upper[mask], limit) and np.allclose(
            hexapod.q_lower[mask], -limit
        )
        assert np.allclose(hexapod.tau_max[mask], effort)
        assert np.allclose(hexapod.v_max[mask], velocity)


def test_hexapod_hips_and_inertia(gen, hexapod):
    """Hips at x in {+-0.125, 0}, y = +-0.0925 at mid-height; chassis inertia as specified."""
    hips = hexapod.hip_positions
    assert set(np.round(hips[:, 0], 6)) == {0.125, 0.0, -0.125}
    assert np.allclose(np.abs(hips[:, 1]), gen.SNAKE_MONSTER.hip_y) and np.allclose(hips[:, 2], 0)
    root = ET.parse(hexapod.urdf_path).getroot()
    inertia = root.find("link[@name='base_link']/inertial/inertia")
    principal = [float(inertia.get(k)) for k in ("ixx", "iyy", "izz")]
    assert principal == list(gen.SNAKE_MONSTER.chassis_inertia)


def test_foot_frame_is_sphere_bottom_in_nominal_posture(hexapod):
    """At the nominal posture each foot frame is the lowest point of its foot sphere."""
    model, data = hexapod.model, hexapod.data()
    pin.framesForwardKinematics(model, data, hexapod.standing_configuration())
    root = ET.parse(hexapod.urdf_path).getroot()
    for foot in hexapod.foot_frames:
        sphere = root.find(f"link[@name='{foot}']/collision")
        centre_local = np.array([float(x) for x in sphere.find("origin").get("xyz").split()])
        radius = float(sphere.find("geometry/sphere").get("radius"))
        frame = data.oMf[model.getFrameId(foot)]
        centre = frame.act(centre_local)
        assert radius == pytest.approx(hexapod.foot_radius)
        assert np.allclose(centre - frame.translation, [0, 0, radius], atol=1e-12)


def test_hexapod_nominal_posture(hexapod):
    """Corner yaws are +-0.4 rad, middles 0; the nominal posture is inside the limits."""
    yaw = hexapod.nominal_joint_angles[[n.endswith("j1_yaw") for n in hexapod.joint_names]]
    assert np.allclose(np.abs(yaw), [0.4, 0, 0.4, 0.4, 0, 0.4])
    margin = np.minimum(
        hexapod.nominal_joint_angles - hexapod.q_lower,
        hexapod.q_upper - hexapod.nominal_joint_angles,
    )
    assert margin.min() > 0.5


@pytest.mark.parametrize("name", ROBOTS)
def test_standing_configuration_puts_feet_on_ground(robots, name):
    """Feet on z = 0 below their nominal spots, base level at the requested height."""
    robot = robots[name]
    q0 = robot.standing_configuration()
    assert np.allclose(q0[7:], robot.nominal_joint_angles, atol=1e-9)
    for height in (robot.nominal_body_height, 0.92 * robot.nominal_body_height):
        q = robot.standing_configuration(height)
        assert q.shape == (robot.nq,) and q[2] == pytest.approx(height)
        assert np.allclose(q[3:7], [0, 0, 0, 1])
        feet = robot.foot_positions(q)
        assert np.allclose(feet[:, 2], 0, atol=1e-9)
        assert np.allclose(feet[:, :2], robot.nominal_feet_in_base[:, :2], atol=1e-9)
        assert np.all(q[7:] >= robot.q_lower) and np.all(q[7:] <= robot.q_upper)


def test_standing_out_of_reach_is_an_error(hexapod):
    """A body height the legs cannot reach is a ConfigError naming a leg and the nominal height."""
    with pytest.raises(ConfigError, match="cannot reach") as info:
        hexapod.standing_configuration(1.0)
    assert "0.2104" in info.value.hint


@pytest.mark.parametrize("name", ("solo12", "anymal", "hyq"))
def test_quadrupeds_have_four_legs_of_three_joints(robots, name):
    """example-robot-data quadrupeds: 4 legs discovered from *_FOOT frames, 12 joints."""
    robot = robots[name]
    assert robot.nj == 12 and len(robot.leg_names) == 4
    assert all(len(robot.leg_joints(leg)) == 3 for leg in robot.leg_names)
    assert robot.mass > 1 and robot.mu > 0
    assert np.all(robot.tau_max > 0) and np.all(robot.v_max > 0)


def test_com_matches_pinocchio(hexapod):
    """Robot.com is Pinocchio's centre of mass; level standing puts it above the foot centroid."""
    q = hexapod.standing_configuration()
    com = hexapod.com(q)
    assert np.allclose(com[:2], hexapod.foot_positions(q)[:, :2].mean(axis=0), atol=1e-9)
    assert 0 < com[2] < q[2] + 0.05


@pytest.mark.parametrize(
    "stance",
    [
        ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"),
        ("left_front", "left_rear", "right_middle"),
        ("right_front", "right_rear", "left_middle"),
    ],
)
def test_hexapod_static_torques_within_limits(hexapod, stance):
    """Standing at the nominal posture on 6 feet or a tripod is balanced within torque limits."""
    result = static_stance(hexapod, hexapod.standing_configuration(), stance)
    assert result.base_residual < 1e-9
    assert result.forces.sum() == pytest.approx(hexapod.mass * 9.81, rel=1e-9)
    assert result.feasible and result.torque_ratio.max() < 0.8


@pytest.mark.parametrize("name", ROBOTS)
def test_standing_height_range_is_tight(robots, name):
    """standing_configuration succeeds at both ends of standing_height_range and fails 2 mm
    above it (also for the Daisy-like legs, which reach beyond twice the nominal height)."""
    robot = robots[name]
    low, high = robot.standing_height_range()
    assert low < robot.nominal_body_height < high
    robot.standing_configuration(low)
    robot.standing_configuration(high)
    with pytest.raises(ConfigError):
        robot.standing_configuration(high + 2e-3)


def test_load_by_description_path_and_folder():
    """A robot loads the same from its name, its robot.toml path and its folder."""
    by_name = load_robot("solo12")
    for spec in (robots_dir() / "solo12" / "robot.toml", robots_dir() / "solo12"):
        robot = load_robot(spec)
        assert robot.name == by_name.name and robot.foot_frames == by_name.foot_frames
        assert np.allclose(robot.tau_max, by_name.tau_max)


def test_spec_reloads_the_same_robot(tmp_path):
    """robot.spec loads the same robot again: shipped names stay names, files stay files."""
    from test_robot_errors import leg_urdf

    urdf = leg_urdf(tmp_path / "r.urdf", [("revolute", "0 0 1")] + [("revolute", "0 1 0")] * 2)
    for spec in ("hyq", str(urdf), str(robots_dir() / "solo12")):
        robot = load_robot(spec)
        again = load_robot(robot.spec)
        assert again.foot_frames == robot.foot_frames and again.name == robot.name
    assert load_robot("hyq").spec == "hyq"


def test_collision_model_loads_with_spheres_for_feet(hexapod):
    """Pinocchio builds the hexapod's collision model: a sphere per foot (r = foot_radius) and
    simple shapes (box, cylinders) for the links; no meshes."""
    geometry = pin.buildGeomFromUrdf(
        hexapod.model, str(hexapod.urdf_path), pin.GeometryType.COLLISION
    )
    kinds = {}
    for obj in geometry.geometryObjects:
        kinds.setdefault(type(obj.geometry).__name__, []).append(obj)
    spheres = kinds.pop("Sphere")
    assert len(spheres) == 6 and all(s.geometry.radius == hexapod.foot_radius for s in spheres)
    assert set(kinds) <= {"Box", "Cylinder"} and len(kinds["Cylinder"]) == 18
