r"""Returns of an episode: what each visited state is credited with, for the two variants.

Rewards are indexed by the state they were measured in: ``rewards[t]`` is the reward of the
step that brought the robot into state ``s_t`` (its stability there, the time term, the goal
bonus or the fall penalty), so the return of ``s_t`` counts the outcome of reaching ``s_t``
and everything after it.

- **goal-directed** (:func:`goal_returns`): :math:`G_t = \sum_{k \ge t} r_k`; the episode ends at
  the goal or at a fall, so the sum is finite.
- **wander** (:func:`discounted_returns`): :math:`G_t = \sum_{k \ge t} \gamma^{k - t} r_k` with
  :math:`0 \le \gamma < 1`: a late fall is discounted for early states, which are not credited
  for it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError


def _rewards(rewards: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(rewards, dtype=np.float64)
    if array.ndim != 1 or not np.isfinite(array).all():
        raise ConfigError("rewards", rewards, "must be a 1-D sequence of finite numbers")
    return array


def goal_returns(rewards: ArrayLike) -> NDArray[np.float64]:
    """Goal-directed returns ``G_t = Σ_{k ≥ t} r_k`` of rewards ``[T]``.

    Raises:
        ConfigError: ``rewards`` is not a 1-D finite sequence.

    """
    array = _rewards(rewards)
    return np.cumsum(array[::-1])[::-1].copy()


def discounted_returns(rewards: ArrayLike, gamma: float) -> NDArray[np.float64]:
    """Wander returns ``G_t = Σ_{k ≥ t} γ^(k−t) r_k`` of rewards ``[T]``.

    Raises:
        ConfigError: ``gamma`` outside ``[0, 1)`` or bad ``rewards``.

    """
    if not (np.isfinite(gamma) and 0.0 <= gamma < 1.0):
        raise ConfigError("gamma", gamma, "the discount must lie in [0, 1)")
    array = _rewards(rewards)
    out = np.empty_like(array)
    running = 0.0
    for t in range(len(array) - 1, -1, -1):
        running = array[t] + gamma * running
        out[t] = running
    return out
