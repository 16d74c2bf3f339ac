import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexopt.errors import ConfigError
from hexopt.footsteps.reach import ReachMap
from hexopt.footsteps.walker import LegGeometry


@pytest.fixture(scope="module")
def geom(robot):
    return LegGeometry.from_robot(robot)


def test_nominal_feet_are_reachable(geom):
    """Every leg reaches its own nominal foothold, and no leg reaches a point 1 m away."""
    legs = np.arange(geom.n_legs)
    assert geom.reach.contains(legs, geom.nominal_feet).all()
    assert not geom.reach.contains(legs, geom.nominal_feet + [1.0, 0, 0]).any()


@settings(max_examples=40)
@given(st.integers(0, 5), st.floats(0, 1), st.floats(0, 1), st.floats(0, 1))
def test_reach_map_agrees_with_the_robot_ik(robot, geom, leg, u, v, w):
    """A foot position the reach map accepts is reachable by the robot's own leg IK."""
    reach = geom.reach
    nz, ny, nx = reach.shape
    point = reach.origin[leg] + reach.resolution * np.array([u * nx, v * ny, w * nz])
    if reach.contains(leg, point):
        assert robot.leg_ik(geom.leg_names[leg], point).reachable


def test_reach_map_is_a_conservative_subset(robot, geom):
    """Eroded masks are strict subsets of the IK-reachable voxels (sampled on a grid)."""
    for leg, name in enumerate(geom.leg_names):
        pts = geom.reach.voxel_centres(leg).reshape(-1, 3)
        _, reachable = robot.leg_ik_batch(name, pts)
        mask = geom.reach.masks[leg].reshape(-1)
        assert mask.sum() > 1000
        assert not (mask & ~reachable).any()


@given(
    st.integers(0, 3), st.integers(0, 4), st.integers(0, 5),
    st.floats(-0.1, 0.2), st.floats(-0.1, 0.2), st.floats(-0.1, 0.2),
)  # fmt: skip
def test_voxel_lookup(ix, iy, iz, x, y, z):
    """A one-voxel map accepts exactly the points inside that voxel."""
    res = 0.05
    masks = np.zeros((1, 6, 5, 4), bool)
    masks[0, iz, iy, ix] = True
    reach = ReachMap(("leg",), np.zeros((1, 3)), res, masks, 0.2)
    inside = (ix * res <= x < (ix + 1) * res) and (iy * res <= y < (iy + 1) * res)
    inside = inside and (iz * res <= z < (iz + 1) * res)
    assert bool(reach.contains(0, [x, y, z])) == inside


def test_bad_reach_map_shapes():
    """Masks and origins of the wrong shape are rejected."""
    with pytest.raises(ConfigError):
        ReachMap(("a", "b"), np.zeros((2, 3)), 0.01, np.zeros((1, 2, 2, 2), bool), 0.2)


def test_default_stride_is_within_reach(geom):
    """The default stride is positive and shorter than every leg's reachable x-span."""
    stride = geom.default_stride()
    assert 0.05 < stride
    for leg in range(geom.n_legs):
        x0, x1, _, _ = geom.reach.xy_span(leg, float(geom.nominal_feet[leg, 2]))
        assert stride < x1 - x0
