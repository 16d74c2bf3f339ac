"""Rewards of the two episode variants, from the simulated stability of each step.

- **goal-directed**: ``r = stability − time_penalty``, ``+ goal_bonus`` on the step that
  reaches the goal, ``− fall_penalty`` on a fall;
- **wander**: ``r = stability + time_bonus − fall_penalty · [fell]``.

``stability`` in ``[−1, 0]`` is :attr:`hexopt.sim.stepping.StepOutcome.stability` (0 for a
step that went as planned; slip, landing error, tilt, support margin and lost contacts cost,
−1 after a fall): a goal-directed walk earns most by reaching the goal soon on steps that
hold, a wander by surviving many steps that hold.

**Per-foot rewards** (:func:`foot_reward`, the ``"foot"`` credit of
:class:`~hexopt.learning.reinforcement.learner.LearnerConfig`): a step's stability is a sum of
terms most of which belong to one foot — its slip, its landing error, whether it is down — so
each foot standing on a foothold is given its own reward ``−min(1, slip/slip_scale +
landing_error/landing_scale + [not down])`` (landing error on the step that put it there only),
and every foot on the ground shares ``− fall_penalty`` on a fall. The foothold's return is the
discounted sum of its foot's rewards while it stands there (:class:`FootCredit`).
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


def foot_reward(
    slip: NDArray[np.float64],
    landing_error: NDArray[np.float64],
    down: NDArray[np.bool_],
    fell: bool,
    slip_scale: float,
    landing_scale: float,
    fall_penalty: float,
) -> NDArray[np.float64]:
    """Per-foot rewards ``[n_legs]`` of one step (module doc).

    Args:
        slip: ``[n_legs]`` slip of each foot [m].
        landing_error: ``[n_legs]`` landing error [m] (0 for feet that did not land this step).
        down: ``[n_legs]`` whether each foot is on the ground at the end.
        fell: Whether the step ended in a fall.
        slip_scale: Slip [m] that costs one unit.
        landing_scale: Landing error [m] that costs one unit.
        fall_penalty: Shared by every foot on a fall.

    """
    penalty = (
        np.asarray(slip, float) / slip_scale + np.asarray(landing_error, float) / landing_scale
    )
    penalty = penalty + (~np.asarray(down, dtype=bool)).astype(float)
    return -np.minimum(1.0, penalty) - (fall_penalty if fell else 0.0)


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
        for leg in np.flatnonzero(swing):
            self._open[int(leg)] = (len(self.returns), 0)
            self.returns.append(0.0)
        for leg, (entry, age) in list(self._open.items()):
            self.returns[entry] += self.gamma**age * float(rewards[leg])
            self._open[leg] = (entry, age + 1)
