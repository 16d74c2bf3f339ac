"""Rewards of the two episode variants, from the simulated stability of each step.

- **goal-directed**: ``r = stability − time_penalty``, ``+ goal_bonus`` on the step that
  reaches the goal, ``− fall_penalty`` on a fall;
- **wander**: ``r = stability + time_bonus − fall_penalty · [fell]``.

``stability`` in ``[−1, 0]`` is :attr:`hexopt.sim.stepping.StepOutcome.stability` (0 for a
step that went as planned; slip, landing error, tilt, support margin and lost contacts cost,
−1 after a fall): a goal-directed walk earns most by reaching the goal soon on steps that
hold, a wander by surviving many steps that hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hexopt.errors import ConfigError

VARIANTS = ("goal", "wander")


@dataclass(frozen=True)
class RewardConfig:
    """Reward terms of both variants (module doc).

    Attributes:
        variant: ``"goal"`` (goal-directed) or ``"wander"``.
        time_penalty: Cost of one step, goal-directed variant.
        goal_bonus: Reward on reaching the goal, goal-directed variant.
        time_bonus: Reward of one step survived, wander variant (1: a step that holds earns
            about 1, a step that loses a foot about 0, so surviving is what pays).
        fall_penalty: Penalty on a fall (both variants).
        gamma: Discount of the wander returns, in [0, 1) (0.5: a state is credited mostly
            for the next two steps, so the end of an episode does not colour the early states).

    """

    variant: str = "goal"
    time_penalty: float = 0.1
    goal_bonus: float = 5.0
    time_bonus: float = 1.0
    fall_penalty: float = 5.0
    gamma: float = 0.5

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ConfigError("variant", self.variant, f"must be one of {', '.join(VARIANTS)}")
        for name in ("time_penalty", "goal_bonus", "time_bonus", "fall_penalty"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(name, value, "must be a finite number >= 0")
        if not (math.isfinite(self.gamma) and 0 <= self.gamma < 1):
            raise ConfigError("gamma", self.gamma, "the discount must lie in [0, 1)")

    def reward(self, stability: float, fell: bool, at_goal: bool) -> float:
        """Reward of one step with this ``stability`` that fell or reached the goal."""
        if self.variant == "goal":
            r = stability - self.time_penalty + (self.goal_bonus if at_goal and not fell else 0.0)
        else:
            r = stability + self.time_bonus
        return float(r - (self.fall_penalty if fell else 0.0))
