"""The sphere-foot diagnosis measures what geometry says a sphere on a surface does."""

from __future__ import annotations

import numpy as np
import pytest

from hexopt.robot import load_robot
from hexopt.sim.sphere_contact import closest_surface_points, sphere_contact_report
from hexopt.terrain import HeightMap, make_terrain
from hexopt.trajopt.static import standing_trajectory

R = 0.0254


@pytest.mark.parametrize("slope_deg", [0.0, 10.0, 25.0])
def test_sphere_above_a_point_of_a_slope_cuts_it_by_r_one_minus_cos(slope_deg):
    """A sphere whose lowest point is pinned on a plane of slope a cuts it by r (1 - cos a)."""
    slope = np.radians(slope_deg)
    x = np.arange(0, 0.5, 0.01)
    heights = np.tile(np.tan(slope) * x, (30, 1))
    terrain = HeightMap(heights, 0.01)
    foot = np.array([0.25, 0.15, np.tan(slope) * 0.25])
    centre = foot + [0, 0, R]
    point, distance = closest_surface_points(terrain, centre[None], R)
    assert distance[0] == pytest.approx(R * np.cos(slope), abs=2e-6)
    normal = (centre - point[0]) / distance[0]
    assert normal == pytest.approx([-np.sin(slope), 0.0, np.cos(slope)], abs=1e-3)


def test_standing_on_flat_ground_is_clean():
    """Standing on flat ground: no penetration, the sphere's normal is the plan's."""
    robot = load_robot("snake_monster")
    trajectory = standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))
    report = sphere_contact_report(trajectory, robot).to_dict()
    assert report["sphere_penetration_max"] < 1e-6
    assert report["sphere_normal_error_max"] < 1e-3
    assert report["sphere_cone_violation_fraction"] == 0.0
