import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.guess import initial_guess, static_forces
from hexopt.trajopt.schedule import (
    clearance_fraction,
    interval_swing_fraction,
    knot_schedule,
    touchdown,
)
from hexopt.trajopt.standard_plans import tripod_walk_plan


@pytest.fixture(scope="module")
def plan(robot):
    return tripod_walk_plan(robot, make_terrain("fractal", length=2.0, seed=2), 3, 0.1)


def test_boundary_knots_have_every_foot_down(plan):
    """Knots on phase boundaries have all feet in contact; inner knots lift the swing legs."""
    sched = knot_schedule(plan, 4)
    assert sched.n == 3 * 4 + 1
    assert sched.contact[::4].all()
    for p, phase in enumerate(plan.phases):
        swing = [plan.leg_names.index(leg) for leg in phase.swing_legs]
        inner = sched.contact[p * 4 + 1 : p * 4 + 4]
        assert not inner[:, swing].any()
        assert inner.sum(axis=1).min() == len(plan.leg_names) - len(swing)
    np.testing.assert_allclose(sched.t[-1], plan.duration)


def test_footholds_follow_the_plan(plan):
    """Stance feet keep the foothold they landed on; swing feet head for the new one."""
    sched = knot_schedule(plan, 4)
    np.testing.assert_allclose(sched.footholds[0], plan.initial_footholds)
    np.testing.assert_allclose(sched.footholds[-1], plan.phases[-1].footholds)
    np.testing.assert_allclose(sched.footholds[2], plan.phases[0].footholds)


def test_swing_arc_reaches_the_apex(plan):
    """The reference arc peaks at step_height above the higher end, at mid-swing."""
    sched = knot_schedule(plan, 4)
    i = plan.leg_names.index(plan.phases[0].swing_legs[0])
    start, end = plan.initial_footholds[i], plan.phases[0].footholds[i]
    top = sched.swing_reference[2, i, 2]
    assert top == pytest.approx(max(start[2], end[2]) + plan.phases[0].step_height, abs=1e-12)


def test_reorder_rejects_foreign_legs(plan):
    """Reordering to legs the plan does not have raises a ConfigError naming them."""
    with pytest.raises(ConfigError, match="legs"):
        knot_schedule(plan, 4).in_leg_order(plan.leg_names, ("a", "b"))


def test_clearance_profile_is_zero_at_the_ends_and_full_in_the_middle():
    """The required clearance fraction is 0 at lift-off/touch-down, 1 mid-swing, symmetric."""
    tau = np.linspace(0.0, 1.0, 101)
    frac = clearance_fraction(tau, 0.25)
    assert frac[0] == 0.0 and frac[-1] == 0.0 and frac[50] == 1.0
    np.testing.assert_allclose(frac, frac[::-1])
    assert np.all(np.diff(frac[:26]) >= 0.0)


def test_interval_progress_and_touchdown(plan):
    """Swing progress runs 0 → 1 across a swing's intervals; touch-down knots are detected."""
    sched = knot_schedule(plan, 4)
    i = plan.leg_names.index(plan.phases[0].swing_legs[0])
    assert interval_swing_fraction(sched, 0, i, 0.0) == 0.0
    assert interval_swing_fraction(sched, 3, i, 1.0) == pytest.approx(1.0)
    assert touchdown(sched, 4, i) and not touchdown(sched, 5, i) and touchdown(sched, 0, i)


def test_guess_balances_gravity(robot, plan):
    """Static guess forces sum to the weight and the IK guess puts stance feet on footholds."""
    sched = knot_schedule(plan, 4).in_leg_order(plan.leg_names, robot.leg_names)
    guess = initial_guess(robot, sched)
    weight = robot.mass * 9.81
    np.testing.assert_allclose(guess.forces.sum(axis=1)[:, 2], weight, rtol=1e-9)
    feet = robot.foot_positions(guess.q[0])
    np.testing.assert_allclose(feet, sched.footholds[0], atol=1e-6)
    f = static_forces(sched.footholds[0], robot.com(guess.q[0]), weight)
    moments = np.cross(sched.footholds[0] - robot.com(guess.q[0]), f).sum(axis=0)
    np.testing.assert_allclose(moments, 0.0, atol=1e-9)
