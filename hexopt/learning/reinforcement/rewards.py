"""Rewards of the two episode variants, from the simulated stability of each step.

- **goal-directed**: ``r = stability − time_penalty``, ``+ goal_bonus`` on the step that
  reaches the goal, ``− fall_penalty`` on a fall;
- **wander**: ``r = stability + time_bonus − fall_penalty · [fell]``.

``stability`` in ``[−1, 0]`` is :attr:`hexopt.sim.stepping.StepOutcome.stability` (0 for a
step that went as planned; slip, landing error, tilt, support margin and lost contacts cost,
−1 after a fall): a goal-directed walk earns most by reaching the goal soon on steps that
hold, a wander by surviving many steps that hold.

**Per-foot rewards** (:func:`foot_reward`, the ``"foot"`` credit of
:class:`~hexopt.learning.reinforcement.learner.LearnerConfig`): a step's stability is mostly a
sum of terms that belong to one foot — its slip, its landing error, whether it is down — so
each foot on a foothold gets its own reward: 1 if it **held** in that step (landing error and
slip below the hold tolerance, on the ground), else 0. A foothold's return is the sum of its
foot's rewards while it stands there, discounted by ``foot_gamma`` (:class:`FootCredit`).
``foot_gamma = 0`` (default): a foothold is credited with how its foot landed, nothing later.
Chosen on tuning maps (6 target stones maps; footholds of a 40-episode wander run, θ fitted
from zero by 1000 gradient steps): AUC of the terrain value 0.996 with this reward, against
0.983 with a continuous reward ``−min(1, slip/2 cm + landing/3 cm + [not down])`` discounted
by 0.5 with the fall penalty shared by every standing foot — a fall is blamed on feet that
had nothing to do with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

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
        foot_gamma: Discount of the per-foothold returns, in [0, 1) (module doc).

    """

    variant: str = "goal"
    time_penalty: float = 0.1
    goal_bonus: float = 5.0
    time_bonus: float = 1.0
    fall_penalty: float = 5.0
    gamma: float = 0.5
    foot_gamma: float = 0.0

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise ConfigError("variant", self.variant, f"must be one of {', '.join(VARIANTS)}")
        for name in ("time_penalty", "goal_bonus", "time_bonus", "fall_penalty"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(name, value, "must be a finite number >= 0")
        for name in ("gamma", "foot_gamma"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 <= value < 1):
                raise ConfigError(name, value, "the discount must lie in [0, 1)")

    def reward(self, stability: float, fell: bool, at_goal: bool) -> float:
        """Reward of one step with this ``stability`` that fell or reached the goal."""
        if self.variant == "goal":
            r = stability - self.time_penalty + (self.goal_bonus if at_goal and not fell else 0.0)
        else:
            r = stability + self.time_bonus
        return float(r - (self.fall_penalty if fell else 0.0))


def foot_reward(
    slip: NDArray[np.float64],
    landing_error: NDArray[np.float64],
    down: NDArray[np.bool_],
    tolerance: float,
) -> NDArray[np.float64]:
    """Per-foot rewards ``[n_legs]`` of one step: 1 where the foot held, else 0 (module doc).

    Args:
        slip: ``[n_legs]`` slip of each foot [m].
        landing_error: ``[n_legs]`` landing error [m] (0 for feet that did not land this step).
        down: ``[n_legs]`` whether each foot is on the ground at the end.
        tolerance: Slip and landing error [m] below which a foot held.

    """
    held = (np.asarray(slip, float) < tolerance) & (np.asarray(landing_error, float) < tolerance)
    return (held & np.asarray(down, dtype=bool)).astype(np.float64)


@dataclass
class FootCredit:
    """Discounted per-foothold returns, built step by step (module doc).

    Every landed swing foot opens a foothold entry; while its leg stands there, the foot's
    reward of each step ``k`` steps after the landing adds ``gamma**k`` times itself to the
    entry's return. The entry closes when the leg swings again.

    Attributes:
        gamma: Discount per step in ``[0, 1)``.
        returns: The entries' returns, in landing order.

    """

    gamma: float
    returns: list[float] = field(default_factory=list)
    _open: dict[int, tuple[int, int]] = field(default_factory=dict)

    def step(self, swing: NDArray[np.bool_], rewards: NDArray[np.float64]) -> None:
        """Credit one step: ``swing`` legs open new entries, all open entries take rewards."""
        for leg in np.flatnonzero(swing).tolist():
            self._open[leg] = (len(self.returns), 0)
            self.returns.append(0.0)
        for open_leg, (entry, age) in list(self._open.items()):
            self.returns[entry] += self.gamma**age * float(rewards[open_leg])
            self._open[open_leg] = (entry, age + 1)
