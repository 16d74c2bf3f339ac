"""Shared test configuration: headless plots and rendering, reproducible hypothesis settings, a
real walk."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")  # before any test module imports mujoco

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

settings.register_profile("hexopt", deadline=None, max_examples=50, derandomize=True)
settings.load_profile("hexopt")


@pytest.fixture(scope="session")
def robot():
    """The shipped Snake Monster, loaded once per session (tests only read it)."""
    from hexopt.robot import load_robot

    return load_robot("snake_monster")


@pytest.fixture(scope="session")
def flat():
    """Flat ground, 1.5 m × 1.2 m, for the short walks of the optimiser's tests."""
    from hexopt.terrain.registry import make_terrain

    return make_terrain("flat", length=1.5, width=1.2)


@pytest.fixture(scope="session")
def walk():
    """A real two-step tripod walk (swing phases) from the optimiser, solved once per session.

    Returns ``(robot, options, trajectory)``; the trajectory passes every check.
    """
    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.optimize import optimize_plan
    from hexopt.trajopt.options import TrajoptOptions
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.0, width=1.0)
    plan = tripod_walk_plan(robot, terrain, n_steps=2, step_length=0.06, phase_duration=0.8)
    options = TrajoptOptions(knots_per_phase=4)
    result = optimize_plan(plan, terrain, robot, options)
    assert result.converged, result.summary()
    return robot, options, result.trajectory
