r"""The value function: linear in the template features of the patch under each foot.

.. math::

    V(s) = w_{goal}\,\mathrm{closeness}(s) + \sum_{i \in \mathrm{feet}} \theta^\top \phi(p_i) + b

where :math:`\phi(p_i)` are the template features (:class:`~hexopt.learning.model.FeatureSpec`)
of the patch under foot ``i``, ``closeness = −(distance of the body from the goal) [m]`` (the
goal-directed variant; the wander variant has no goal term, ``w_goal`` stays 0) and ``b`` a
bias. :math:`\theta^\top \phi(p)` is the terrain's contribution to the value of a foot standing
at ``p``: the terrain cost is its negative (:mod:`hexopt.learning.reinforcement.extraction`).

A state is summarised by its :func:`state_vector` ``x(s) = [closeness, Σ_i φ(p_i), 1]``, so
``V(s) = wᵀ x(s)`` with ``w = [w_goal, θ, b]``. :meth:`LinearValue.fitted` moves ``w`` by
gradient descent on the mean squared error between ``V(s_t)`` and the returns ``G_t`` of the
states of an episode, with the step normalised by the mean squared norm of the state vectors
(so one ``α`` in (0, 2) is stable whatever the feature scale):

.. math::

    w \leftarrow w + \frac{\alpha}{\overline{\|x\|^2}} \frac{1}{T}
    \sum_t \bigl(G_t - w^\top x(s_t)\bigr)\, x(s_t),
    \qquad \overline{\|x\|^2} = \frac{1}{T} \sum_t \|x(s_t)\|^2

With per-foot credit (the learner's default) ``θ`` is instead fitted to the returns of single
footholds (:meth:`LinearValue.terrain_fitted`) and only ``w_goal`` and ``b`` to the states'
(``fitted`` with a ``free`` mask).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError


def state_vector(closeness: float, foot_features: ArrayLike, use_goal: bool) -> NDArray:
    """``x(s) = [closeness, Σ_feet φ, 1]`` of a state.

    Args:
        closeness: Minus the body's distance from the goal [m] (ignored unless ``use_goal``).
        foot_features: ``[n_feet, n]`` features of the patch under each foot.
        use_goal: Whether the value has a goal term (goal-directed variant).

    """
    phi = np.asarray(foot_features, dtype=np.float64)
    goal = float(closeness) if use_goal else 0.0
    return np.concatenate([[goal], phi.sum(axis=0), [1.0]])


@dataclass(frozen=True, eq=False)
class LinearValue:
    """Weights ``w = [w_goal, θ (n), b]`` of the linear value function (module doc).

    Attributes:
        weights: ``[n + 2]`` weights.

    """

    weights: NDArray[np.float64]

    def __post_init__(self) -> None:
        w = np.asarray(self.weights, dtype=np.float64).ravel().copy()
        if w.size < 3 or not np.isfinite(w).all():
            raise ConfigError("weights", self.weights, "need [w_goal, θ..., b], all finite")
        w.setflags(write=False)
        object.__setattr__(self, "weights", w)

    @classmethod
    def zeros(cls, n_features: int) -> LinearValue:
        """The value function that knows nothing: all weights 0."""
        return cls(np.zeros(int(n_features) + 2))

    @property
    def n_features(self) -> int:
        """Number of template features per foot."""
        return int(self.weights.size - 2)

    @property
    def w_goal(self) -> float:
        """Weight of closeness to the goal [1/m]."""
        return float(self.weights[0])

    @property
    def theta(self) -> NDArray[np.float64]:
        """``[n]`` per-foot terrain weights ``θ``."""
        return self.weights[1:-1]

    @property
    def bias(self) -> float:
        """The bias ``b``."""
        return float(self.weights[-1])

    def value(self, states: ArrayLike) -> NDArray[np.float64]:
        """``V`` of state vectors ``[T, n + 2]`` (:func:`state_vector`)."""
        return np.asarray(states, dtype=np.float64) @ self.weights

    def terrain_value(self, features: ArrayLike) -> NDArray[np.float64]:
        """``θᵀφ`` of foot features ``[..., n]``: the terrain's value for one foot."""
        return np.asarray(features, dtype=np.float64) @ self.theta

    def fitted(
        self,
        states: ArrayLike,
        returns: ArrayLike,
        learning_rate: float,
        epochs: int = 1,
        free: ArrayLike | None = None,
    ) -> LinearValue:
        """The weights after ``epochs`` full-batch gradient steps towards the returns.

        Args:
            states: ``[T, n + 2]`` state vectors of the episode.
            returns: ``[T]`` their returns.
            learning_rate: Normalised step ``α`` in (0, 2) (module doc).
            epochs: Gradient steps.
            free: ``[n + 2]`` mask of the weights that move (default all); the step is
                normalised by the mean squared norm of those components of the states.

        Raises:
            ConfigError: shapes disagree or ``learning_rate`` / ``epochs`` are not positive.

        """
        X = np.asarray(states, dtype=np.float64)
        G = np.asarray(returns, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.weights.size or G.shape != (X.shape[0],):
            raise ConfigError("states/returns", (X.shape, G.shape), "need [T, n+2] and [T]")
        if not (np.isfinite(learning_rate) and 0 < learning_rate < 2):
            raise ConfigError("learning_rate", learning_rate, "must lie in (0, 2)")
        if int(epochs) != epochs or epochs < 1:
            raise ConfigError("epochs", epochs, "must be a positive integer")
        w = self.weights.copy()
        mask = np.ones(w.size, bool) if free is None else np.asarray(free, dtype=bool)
        if len(G) == 0 or not mask.any():
            return LinearValue(w)
        Xf = X[:, mask]
        norm = float(np.mean(np.sum(Xf * Xf, axis=1)))
        if norm == 0.0:
            return LinearValue(w)
        step = learning_rate / norm
        for _ in range(int(epochs)):
            w[mask] += step * Xf.T @ (G - X @ w) / len(G)
        return LinearValue(w)

    def terrain_fitted(
        self, foot_features: ArrayLike, foot_returns: ArrayLike, learning_rate: float, epochs: int
    ) -> LinearValue:
        r"""``θ`` after ``epochs`` gradient steps towards per-foothold returns (per-foot credit).

        The terrain value of one foot, ``θᵀφ(p) + c``, is regressed on the returns ``G_f`` of
        the footholds (:class:`~.rewards.FootCredit`) by full-batch gradient descent on the
        mean squared error, with the intercept ``c`` at its optimum for every ``θ`` — the
        same as regressing the centred returns on the centred features:

        .. math::

            \theta \leftarrow \theta + \frac{\alpha}{\overline{\|\tilde\phi\|^2}}
            \frac{1}{F} \sum_f \bigl(\tilde G_f - \theta^\top \tilde\phi_f\bigr)\,
            \tilde\phi_f, \qquad \tilde\phi_f = \phi_f - \bar\phi,\;
            \tilde G_f = G_f - \bar G

        ``w_goal`` and ``b`` are kept (``c`` is not part of a state's value: the state bias
        and the calibration absorb constants).

        Raises:
            ConfigError: shapes disagree or ``learning_rate`` / ``epochs`` are not positive.

        """
        Phi = np.asarray(foot_features, dtype=np.float64)
        G = np.asarray(foot_returns, dtype=np.float64)
        if Phi.ndim != 2 or Phi.shape[1] != self.n_features or G.shape != (Phi.shape[0],):
            raise ConfigError("features/returns", (Phi.shape, G.shape), "need [F, n] and [F]")
        w = self.weights.copy()
        if len(G) < 2:
            return LinearValue(w)
        states = np.concatenate(
            [np.zeros((len(G), 1)), Phi - Phi.mean(0), np.zeros((len(G), 1))], 1
        )
        free = np.r_[False, np.ones(self.n_features, bool), False]
        value = LinearValue(w).fitted(states, G - G.mean(), learning_rate, epochs, free)
        return value
