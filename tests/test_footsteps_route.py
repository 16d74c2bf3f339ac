"""The body route that guides the footstep search around blocked ground (footsteps.route)."""

import numpy as np
import pytest

from hexopt.footsteps.crossings import bridged_trench
from hexopt.footsteps.route import HEADINGS, find_route, heading_index, passability
from hexopt.footsteps.step_length import StepLengths
from hexopt.footsteps.walker import LegGeometry
from hexopt.robot import load_robot
from hexopt.terrain import make_terrain


@pytest.fixture(scope="module")
def geom():
    return LegGeometry.from_robot(load_robot("snake_monster"))


def passable_map(geom, hm, safe):
    steps = StepLengths.build(geom.default_stride(), geom.reach_lengths(), 2)
    return passability(hm, safe, geom.nominal_feet[:, :2], steps.longest / 2)


def test_heading_index_picks_the_nearest_heading():
    """Directions map to the nearest of the 8 headings, angles wrapping around ±π."""
    angles = np.array(HEADINGS) + 0.1
    delta = np.column_stack([np.cos(angles), np.sin(angles)])
    assert heading_index(delta).tolist() == list(range(len(HEADINGS)))
    assert int(heading_index(np.array([-1.0, -1e-6]))) == int(heading_index(np.array([-1.0, 0])))


def test_open_ground_needs_no_route(geom):
    """On flat ground the body may stand anywhere a leg span from the edge, facing any way, and
    the straight way to the goal is open: no route."""
    hm = make_terrain("flat", length=2.5, width=2.4)
    passable = passable_map(geom, hm, np.ones(hm.shape, bool))
    iy, ix = hm.cell_of(np.array([0.5]), np.array([0.3]))
    assert passable[:, iy[0], ix[0]].all()
    assert find_route(hm, passable, (0.0, 0.0), (1.6, 0.0)) is None


def test_route_goes_over_the_bridge(geom):
    """With the straight way blocked by a trench too wide to cross, the route crosses the trench
    where the bridge is, ends at the goal, and the guide's distance to go is never shorter
    than the straight distance, equal to it where the goal is in sight."""
    hm, cost = bridged_trench(bridge_y=0.2)
    passable = passable_map(geom, hm, cost < 0.5)
    route = find_route(hm, passable, (0.0, 0.0), (1.6, 0.0))
    assert route is not None
    assert route.waypoints[-1] == pytest.approx([1.6, 0.0]) and route.remaining[-1] == 0.0
    assert (np.diff(route.remaining) < 0).all()
    over = np.linspace(route.waypoints[:-1], route.waypoints[1:], 50).reshape(-1, 2)
    over = over[(over[:, 0] > 0.6) & (over[:, 0] < 1.1)]
    assert len(over) and (over[:, 1] > 0.2 + 0.15).all()  # the body keeps its legs on it
    points = np.array([[0.0, 0.0], [0.3, 0.5], [1.4, 0.1], [1.3, -0.4]])
    dist, direction = route.guide(points)
    straight = np.hypot(1.6 - points[:, 0], 0.0 - points[:, 1])
    assert (dist >= straight - 1e-9).all()
    assert dist[0] > straight[0] + 0.1  # the detour is longer
    assert dist[2] == pytest.approx(straight[2])
    assert np.linalg.norm(direction, axis=1) == pytest.approx(np.ones(4))


def test_no_route_across_a_trench_with_no_way_round(geom):
    """A 50 cm trench across the whole map leaves no passable route."""
    hm, cost = bridged_trench(bridge_y=10.0)
    assert find_route(hm, passable_map(geom, hm, cost < 0.5), (0.0, 0.0), (1.6, 0.0)) is None
