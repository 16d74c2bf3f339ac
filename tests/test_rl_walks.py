"""Planned walks in MuJoCo: a plan on flat ground walks; the same plan over a pit fails."""

import dataclasses

import numpy as np
import pytest

from hexopt.learning.reinforcement.walks import plan_and_walk, simulate_walk
from hexopt.sim.stepping import SteppingEnv
from hexopt.terrain import generators

pytestmark = pytest.mark.slow  # two plans walked in MuJoCo: ~30 s


@pytest.fixture(scope="module")
def flat_walk(robot):
    terrain = generators.flat(length=1.3, width=1.0, origin=(-0.45, -0.5))
    cost = np.zeros(terrain.shape)
    plan, outcome, reason = plan_and_walk(robot, terrain, cost, None, 0.35)
    return terrain, plan, outcome, reason


def test_flat_plan_walks(flat_walk):
    """A plan on flat ground is walked to its end in simulation without a failing step."""
    _, plan, outcome, reason = flat_walk
    assert plan is not None and outcome is not None
    assert outcome.success, reason
    assert outcome.steps == outcome.planned_steps == len(plan.phases)
    assert outcome.worst_slip < 0.02


def test_same_plan_over_a_hole_fails(robot, flat_walk):
    """The flat plan replayed on ground with a 30 cm deep pit under its third phase's footholds
    is reported failed at or before that phase, never as a success."""
    _, plan, _, _ = flat_walk
    phase = plan.phases[2]
    moved = [leg for leg in phase.swing_legs]
    k = list(plan.leg_names).index(moved[0])
    x, y, _ = phase.footholds[k]
    terrain = generators.flat(length=1.3, width=1.0, origin=(-0.45, -0.5))
    X, Y = np.meshgrid(terrain.x_coords, terrain.y_coords)
    pit = (np.abs(X - x) < 0.06) & (np.abs(Y - y) < 0.06)
    holed = terrain.with_heights(np.where(pit, -0.3, terrain.heights))
    outcome = simulate_walk(SteppingEnv(robot, holed), plan)
    assert not outcome.success
    assert outcome.steps <= 3 and outcome.failure in ("fell", "lost contact", "slipped")
    assert dataclasses.asdict(outcome)["planned_steps"] == len(plan.phases)
