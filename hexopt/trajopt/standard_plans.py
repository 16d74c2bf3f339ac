"""Standard footstep plans, as named factories used alike by tests, docs and benchmarks.

These plans are built directly (not searched): footholds sit at the robot's nominal foot
offsets from the planned body, on the terrain surface. They give the trajectory optimiser
well-posed problems independent of the footstep planner.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase
from hexopt.gait import swing_groups
from hexopt.terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def _on_terrain(terrain: HeightMap, points: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.array(points, dtype=float)
    out[:, 2] = terrain.height(out[:, 0], out[:, 1])
    return out


def tripod_walk_plan(
    robot: Robot,
    terrain: HeightMap,
    n_steps: int = 2,
    step_length: float = 0.08,
    *,
    phase_duration: float = 0.8,
    step_height: float = 0.04,
    start_x: float = 0.0,
    body_height: float | None = None,
) -> FootstepPlan:
    """Build a straight tripod walk along +x.

    The body advances ``step_length / 2`` per phase (linear in time); each swing foot lands
    ``step_length / 4`` ahead of its nominal offset from the body at touch-down, so in steady
    state every stance foot sweeps ``±step_length / 4`` about its nominal offset and every step
    is ``step_length`` long (the first step of each tripod is shorter or longer by a quarter).

    Args:
        robot: Loaded robot (leg names, hip positions, nominal feet, nominal body height).
        terrain: Height map; footholds get its bilinear height, the body rides at
            ``body_height`` above the mean foothold height.
        n_steps: Number of phases (tripod swings), >= 1.
        step_length: Steady-state length of a step [m], >= 0.
        phase_duration: Duration of each phase [s], > 0.
        step_height: Swing apex above the higher of lift-off and touch-down [m], >= 0.
        start_x: Initial body x [m].
        body_height: Base height above the mean foothold height [m]; default the robot's
            nominal body height.

    Raises:
        ConfigError: a bad argument.
        OutOfMapError: a foothold falls outside the terrain.

    """
    if n_steps < 1:
        raise ConfigError("n_steps", n_steps, "must be >= 1")
    if step_length < 0.0 or phase_duration <= 0.0 or step_height < 0.0:
        raise ConfigError(
            "step_length/phase_duration/step_height",
            (step_length, phase_duration, step_height),
            "step_length and step_height must be >= 0, phase_duration > 0",
        )
    legs = tuple(robot.leg_names)
    groups = swing_groups("tripod", legs, robot.hip_positions)
    nominal = np.asarray(robot.nominal_feet_in_base, dtype=float)
    height = robot.nominal_body_height if body_height is None else float(body_height)
    advance = step_length / 2.0

    def body_at(x: float, feet: NDArray[np.float64]) -> BodyPose:
        return BodyPose((x, 0.0, float(feet[:, 2].mean()) + height))

    feet = _on_terrain(terrain, nominal + np.array([start_x, 0.0, 0.0]))
    initial_feet, initial_body = feet.copy(), body_at(start_x, feet)
    phases = []
    x = start_x
    for p in range(n_steps):
        swing = groups[p % len(groups)]
        x += advance
        feet = feet.copy()
        for i, leg in enumerate(legs):
            if leg in swing:
                target = nominal[i] + np.array([x + step_length / 4.0, 0.0, 0.0])
                feet[i] = _on_terrain(terrain, target[None])[0]
        phases.append(
            Phase(
                duration=phase_duration,
                swing_legs=tuple(swing),
                footholds=feet,
                foothold_costs=np.zeros(len(legs)),
                body=body_at(x, feet),
                step_height=step_height,
            )
        )
    return FootstepPlan(
        robot=robot.name,
        leg_names=legs,
        initial_footholds=initial_feet,
        initial_body=initial_body,
        phases=tuple(phases),
        terrain=terrain.name or "<memory>",
        mu=float(robot.mu),
        meta={
            "generator": "tripod_walk_plan",
            "n_steps": n_steps,
            "step_length": step_length,
            "phase_duration": phase_duration,
            "step_height": step_height,
        },
    )
