"""The NLP's clearance rows see terrain edges between their checks (the raised surface)."""

import numpy as np
import pytest

from hexopt.robot import load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.formulation.swing import clearance_terrain
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.standard_plans import tripod_walk_plan


@pytest.fixture(scope="module")
def stairs():
    robot = load_robot("snake_monster")
    terrain = make_terrain("stairs", length=2.0, width=1.2, riser=0.04, tread=0.2, start_x=0.5,
                           n_steps=4)  # fmt: skip
    plan = tripod_walk_plan(robot, terrain, 3, 0.1)
    options = TrajoptOptions(knots_per_phase=6, swing_samples=2)
    schedule = knot_schedule(plan, options.knots_per_phase)
    return terrain, schedule, options


def test_surface_is_the_map_raised_and_the_map_at_the_footholds(stairs):
    """The clearance surface is nowhere below the map, rises near risers, and is the map's own
    surface at every foothold (where feet lift off and land)."""
    terrain, schedule, options = stairs
    surface = clearance_terrain(terrain, schedule, options)
    assert np.all(surface.heights >= terrain.heights)
    assert (surface.heights > terrain.heights + 0.01).any()
    holds = schedule.footholds.reshape(-1, 3)
    np.testing.assert_allclose(surface.height(holds[:, 0], holds[:, 1]),
                               terrain.height(holds[:, 0], holds[:, 1]))  # fmt: skip


def test_an_edge_between_two_checks_is_seen_by_one_of_them(stairs):
    """Property: for two clearance checks a swing step apart (away from footholds), the raised
    surface at *both* is at least the map's height anywhere on the segment between them, so a
    foot above it at both checks (and not dipping between) clears the map between them; the
    map itself at the lower check misses a riser between the checks (the stairs failure)."""
    terrain, schedule, options = stairs
    surface = clearance_terrain(terrain, schedule, options)
    swing = ~schedule.contact
    steps = np.linalg.norm((schedule.footholds - schedule.swing_start)[..., :2], axis=-1)
    travel = steps[swing].max() / (options.knots_per_phase * (options.swing_samples + 1))
    rng = np.random.default_rng(0)
    holds = schedule.footholds.reshape(-1, 3)[:, :2]
    missed_on_map = 0
    for _ in range(2000):
        a = np.array([rng.uniform(0.3, 1.4), rng.uniform(-0.3, 0.3)])
        b = a + travel * np.array([1.0, rng.uniform(-0.2, 0.2)]) / np.sqrt(1.04)
        if (
            np.min(np.linalg.norm(holds - a, axis=1)) < 0.08
            or np.min(np.linalg.norm(holds - b, axis=1)) < 0.08
        ):
            continue
        seg = a + np.linspace(0.0, 1.0, 21)[:, None] * (b - a)
        top = terrain.height(seg[:, 0], seg[:, 1]).max()
        assert min(surface.height(*a), surface.height(*b)) >= top - 1e-12
        missed_on_map += min(terrain.height(*a), terrain.height(*b)) < top - 0.005
    assert missed_on_map > 0
