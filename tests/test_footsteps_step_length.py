"""Step lengths of the footstep search (hexopt.footsteps.step_length)."""

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.footsteps.step_length import REACH_FRACTION, StepLengths
from hexopt.footsteps.walker import LegGeometry
from hexopt.robot import load_robot


@pytest.fixture(scope="module")
def geom():
    return LegGeometry.from_robot(load_robot("snake_monster"))


def test_longest_steps_follow_each_legs_reach():
    """Each leg's longest step is 80 % of its reachable length, never below nominal, capped by
    max_stride; the levels run evenly from nominal to the longest step."""
    steps = StepLengths.build(0.15, np.array([0.3, 0.4, 0.1]), 2, stretch_levels=2)
    assert steps.longest == pytest.approx([0.24, 0.32, 0.15])
    assert steps.levels == pytest.approx((0.15, 0.235, 0.32))
    capped = StepLengths.build(0.15, np.array([0.3, 0.4, 0.1]), 2, max_stride=0.2)
    assert capped.longest == pytest.approx([0.2, 0.2, 0.15]) and capped.levels[-1] == 0.2
    assert StepLengths.build(0.15, np.array([0.3]), 2, stretch_levels=0).levels == (0.15,)
    assert steps.advance == pytest.approx(0.075) and steps.longest_step == pytest.approx(0.32)


def test_stretch_costs_are_zero_up_to_nominal_then_linear():
    """Steps and advances up to nominal cost nothing; beyond, the cost is the excess per
    nominal length."""
    steps = StepLengths.build(0.2, np.array([0.5]), 2)
    assert steps.step_cost(np.array([0.1, 0.2, 0.3])) == pytest.approx([0.0, 0.0, 0.5])
    assert steps.advance_cost(np.array([0.05, 0.1, 0.15])) == pytest.approx([0.0, 0.0, 0.5])


def test_bad_step_lengths_are_rejected():
    """A non-positive stride, no phases or levels not starting at nominal are ConfigErrors."""
    with pytest.raises(ConfigError):
        StepLengths.build(0.0, np.array([0.3]), 2)
    with pytest.raises(ConfigError):
        StepLengths.build(0.1, np.array([0.3]), 0)
    with pytest.raises(ConfigError):
        StepLengths(0.1, np.array([0.2]), (0.2,), 2)


def test_robot_longest_steps_lie_inside_each_legs_reach(geom):
    """For the Snake Monster every leg's longest step is well beyond the default stride, and a
    foot at the nominal height and lateral position reaches every point of a forward step that
    long centred on its reachable run through the nominal foot, whose length agrees with a
    dense scan of that line through the reach map."""
    lengths = geom.reach_lengths()
    steps = StepLengths.build(geom.default_stride(), lengths, 2)
    assert (steps.longest > geom.default_stride() + 0.1).all()
    assert steps.longest == pytest.approx(REACH_FRACTION * lengths)
    xs = np.arange(-0.45, 0.45, 0.002)
    for leg in range(geom.n_legs):
        y, z = geom.nominal_feet[leg, 1:]
        line = np.column_stack([xs, np.full_like(xs, y), np.full_like(xs, z)])
        reachable = xs[geom.reach.contains(leg, line)]
        centre = 0.5 * (reachable.min() + reachable.max())
        half = steps.longest[leg] / 2
        step = np.column_stack(
            [np.linspace(centre - half, centre + half, 50), np.full(50, y), np.full(50, z)]
        )
        assert geom.reach.contains(leg, step).all()
        assert reachable.max() - reachable.min() == pytest.approx(lengths[leg], abs=0.015)
