"""A planned walk executed in MuJoCo: every phase of a footstep plan through the step simulator.

The robot stands at the plan's initial footholds and body pose, then takes each phase as a
:class:`~hexopt.sim.stepping.StepCommand` (the phase's swing legs go to its footholds, the
body to its pose). A walk **succeeds** when no step falls and every step ends with all feet
on the ground (``contacts_lost == 0``) and slip below ``max_slip``; the first failing step ends
it. The same judge serves every cost map compared in ``hexopt experiments rl``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.footsteps.plan import BodyPose, FootstepPlan
from hexopt.sim.stepping import StepCommand, SteppingEnv

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

#: Largest slip [m] of a step in a successful walk.
MAX_SLIP = 0.02


@dataclass(frozen=True)
class WalkOutcome:
    """How a simulated walk went.

    Attributes:
        success: Every step held (module doc).
        steps: Steps simulated.
        planned_steps: Steps in the plan.
        failure: Why it stopped (``""``, ``"fell"``, ``"lost contact"``, ``"slipped"``).
        worst_slip: Largest slip of any step [m].

    """

    success: bool
    steps: int
    planned_steps: int
    failure: str
    worst_slip: float


def _pose(body: BodyPose) -> np.ndarray:
    roll, pitch, yaw = body.rpy
    return np.array([*body.position, yaw, roll, pitch], dtype=float)


def simulate_walk(env: SteppingEnv, plan: FootstepPlan, max_slip: float = MAX_SLIP) -> WalkOutcome:
    """Execute ``plan`` in ``env`` from its initial stance (module doc)."""
    legs = list(plan.leg_names)
    body = _pose(plan.initial_body)
    env.reset(body, plan.initial_footholds)
    worst = 0.0
    for k, phase in enumerate(plan.phases):
        swing = np.array([leg in phase.swing_legs for leg in legs])
        after = _pose(phase.body)
        command = StepCommand(swing, phase.footholds, body, after, phase.duration,
                              phase.step_height)  # fmt: skip
        outcome = env.step(command)
        worst = max(worst, outcome.slip)
        failure = ""
        if outcome.fell:
            failure = "fell"
        elif outcome.contacts_lost:
            failure = "lost contact"
        elif outcome.slip > max_slip:
            failure = "slipped"
        if failure:
            return WalkOutcome(False, k + 1, len(plan.phases), failure, worst)
        body = after
    return WalkOutcome(True, len(plan.phases), len(plan.phases), "", worst)


def plan_and_walk(
    robot: Robot, terrain: Any, cost: Any, valid: Any, goal_x: float, options: Any = None
) -> tuple[Any, WalkOutcome | None, str]:
    """Plan footsteps from (0, 0) to ``(goal_x, 0)`` over ``cost``, then walk the plan.

    Returns:
        ``(plan or None, outcome or None, reason)``: a failed search gives no plan and the
        search's message as the reason.

    """
    from hexopt.errors import PlanningError
    from hexopt.footsteps.planner import plan_footsteps
    from hexopt.footsteps.search import Goal
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait.options import GaitOptions
    from hexopt.gait.schedule import make_gait

    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(), robot.leg_names, robot.hip_positions)
    try:
        plan = plan_footsteps(terrain, cost, valid, geom, gait, (0.0, 0.0, 0.0),
                              Goal(goal_x, 0.0, 0.1), options)  # fmt: skip
    except PlanningError as exc:
        return None, None, "no plan: " + exc.message.split(":")[0]
    env = SteppingEnv(robot, terrain)
    outcome = simulate_walk(env, plan)
    return plan, outcome, outcome.failure
