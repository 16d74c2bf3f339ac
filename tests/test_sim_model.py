"""The MuJoCo model agrees with Pinocchio and the height map it was built from."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from hexopt.errors import TerrainError
from hexopt.robot import load_robot
from hexopt.sim import SimOptions, build_sim_model
from hexopt.sim.heightfield import bilinear_twist, height_field
from hexopt.terrain import HeightMap, make_terrain

ROBOTS = ("snake_monster", "solo12", "anymal", "hyq")
#: ANYmal and HyQ carry 1 mg placeholder links with a degenerate 3e-6 kg m^2 "rod" inertia that
#: MuJoCo refuses; hexopt.sim.model lifts it to the nearest valid tensor (see its docstring).
INERTIA_TOL = {"snake_monster": 1e-6, "solo12": 1e-6, "anymal": 4e-6, "hyq": 4e-6}


@pytest.fixture(scope="module")
def terrain() -> HeightMap:
    return make_terrain("fractal", amplitude=0.03, seed=3)


@pytest.fixture(scope="module", params=ROBOTS)
def sim(request, terrain):
    return build_sim_model(load_robot(request.param), terrain)


def random_configuration(robot, rng) -> np.ndarray:
    q = robot.neutral_with(rng.uniform(robot.q_lower, robot.q_upper))
    q[:3] = rng.uniform(-0.3, 0.3, 3) + [0.5, 0.0, 0.3]
    q[3:7] = pin.Quaternion(pin.exp3(rng.normal(0, 0.4, 3))).coeffs()  # x y z w
    return q


def test_total_mass_equals_pinocchio(sim):
    """MuJoCo's total mass (its own reading of the URDF) equals Pinocchio's to 1e-6 kg."""
    assert abs(float(np.sum(sim.model.body_mass)) - sim.robot.mass) < 1e-6


def test_body_inertias_equal_pinocchio(sim):
    """Every body's mass, centre of mass and inertia equal Pinocchio's joint inertia."""
    model, robot = sim.model, sim.robot
    tol = INERTIA_TOL[robot.name]
    for j in range(1, robot.model.njoints):
        if j == 1:
            body = sim.base_body
        else:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, robot.model.names[j])
            body = int(model.jnt_bodyid[jid])
        inertia = robot.model.inertias[j]
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, model.body_iquat[body])
        rotation = rotation.reshape(3, 3)
        tensor = rotation @ np.diag(model.body_inertia[body]) @ rotation.T
        assert abs(model.body_mass[body] - inertia.mass) < 1e-6, robot.model.names[j]
        np.testing.assert_allclose(model.body_ipos[body], inertia.lever, atol=1e-6)
        np.testing.assert_allclose(tensor, inertia.inertia, atol=tol)


def test_feet_forward_kinematics_agree(sim):
    """Foot points (position and velocity) agree with Pinocchio at random states."""
    robot = sim.robot
    data = sim.make_data()
    pdata = robot.data()
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = random_configuration(robot, rng)
        v = rng.normal(0, 1, robot.nv)
        sim.set_state(data, q, v)
        np.testing.assert_allclose(
            data.site_xpos[sim.foot_sites], robot.foot_positions(q), atol=1e-9
        )
        pin.forwardKinematics(robot.model, pdata, q, v)
        for site, frame in zip(sim.foot_sites, robot.foot_frame_ids):
            want = pin.getFrameVelocity(robot.model, pdata, frame, pin.LOCAL_WORLD_ALIGNED).linear
            got = np.zeros(6)
            mujoco.mj_objectVelocity(sim.model, data, mujoco.mjtObj.mjOBJ_SITE, site, got, 0)
            np.testing.assert_allclose(got[3:], want, atol=1e-9)
        back_q, back_v = sim.from_mujoco(data.qpos, data.qvel)
        np.testing.assert_allclose(back_v, v, atol=1e-12)
        assert np.allclose(back_q[:3], q[:3]) and abs(abs(back_q[3:7] @ q[3:7]) - 1) < 1e-12


def test_height_field_equals_the_map_at_its_nodes(terrain):
    """A vertical ray hits MuJoCo's height field at the map's height at every sampled node."""
    sim = build_sim_model(load_robot("solo12"), terrain)
    data = sim.make_data()
    mujoco.mj_forward(sim.model, data)
    rng = np.random.default_rng(1)
    iy = rng.integers(0, terrain.ny, 300)
    ix = rng.integers(0, terrain.nx, 300)
    iy[:4], ix[:4] = [0, 0, terrain.ny - 1, terrain.ny - 1], [0, terrain.nx - 1, 0, terrain.nx - 1]
    x, y = terrain.position_of(iy, ix)
    geomid = np.zeros(1, dtype=np.int32)
    for xi, yi, want in zip(x, y, terrain.heights[iy, ix]):
        start = np.array([xi, yi, 5.0])
        dist = mujoco.mj_ray(sim.model, data, start, np.array([0, 0, -1.0]), None, 1, -1, geomid)
        assert geomid[0] == sim.terrain_geom
        assert abs(5.0 - dist - want) < 1e-6


def test_height_field_has_the_map_extent_and_resolution(terrain):
    """The height field has one sample per node and spans exactly the map's extent."""
    field = height_field(terrain, SimOptions())
    x0, x1, y0, y1 = terrain.extent
    assert (field.nrow, field.ncol) == terrain.shape
    assert np.isclose(2 * field.size[0], x1 - x0) and np.isclose(2 * field.size[1], y1 - y0)
    assert np.isclose(field.position[2], terrain.heights.min())


def test_twisted_cells_are_refined_to_follow_the_bilinear_surface():
    """A map whose cells twist 1.5 cm (over max_twist 1 cm) gets a field on a 2x finer grid
    that keeps every map node and follows the bilinear surface at the cell centres."""
    heights = np.indices((20, 20)).sum(axis=0) % 2 * 0.015
    terrain = HeightMap(heights, 0.01, name="mild checkerboard")
    field = height_field(terrain, SimOptions())
    assert (field.nrow, field.ncol) == (39, 39)
    refined = field.elevation.reshape(39, 39) * field.size[2] + field.position[2]
    assert np.allclose(refined[::2, ::2], heights, atol=1e-6)
    x0, _, y0, _ = terrain.extent
    centre = terrain.height(x0 + 0.005, y0 + 0.005)
    assert np.isclose(refined[1, 1], centre, atol=1e-6)
    with pytest.raises(TerrainError, match="cannot be represented"):
        height_field(terrain, SimOptions(max_refinement=1))


def test_twisted_terrain_is_refused():
    """A checkerboard whose cells twist more than max_twist cannot become a height field."""
    heights = np.indices((20, 20)).sum(axis=0) % 2 * 0.05
    terrain = HeightMap(heights, 0.01, name="checkerboard")
    assert bilinear_twist(terrain).max() == pytest.approx(0.05)
    with pytest.raises(TerrainError, match="cannot be represented as a MuJoCo height field"):
        build_sim_model(load_robot("solo12"), terrain)


def test_huge_height_range_is_refused():
    """A plane rising 180 m loses float32 precision (> 10 µm steps) and is refused."""
    heights = np.tile(2000.0 * 0.01 * np.arange(10), (10, 1))
    with pytest.raises(TerrainError, match="float32"):
        height_field(HeightMap(heights, 0.01), SimOptions())


def test_options_are_validated():
    """A solref time constant below two timesteps is refused at construction."""
    with pytest.raises(ValueError, match="solref"):
        SimOptions(timestep=0.004, solref=(0.004, 1.0))


def test_offscreen_gl_backend_is_chosen_before_mujoco_is_imported():
    """Importing any hexopt.sim module first makes MuJoCo use EGL (no display needed)."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    code = "import hexopt.sim.controller, os; print(os.environ['MUJOCO_GL'])"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "egl", out.stderr
