r"""The terrain cost extracted from the value function, as a foothold model file.

The value function's terrain term for one foot is :math:`u(p) = \theta^\top \phi(p)` (on
standardised features, folded back into the weights at the end)
(:mod:`.value_function`): higher is better. A foothold model needs a cost in [0, 1] with 0.5
the line between "a foot may land" and "it may not", so the extraction keeps the direction
``θ`` the learner found and fits only a scale ``a`` and offset ``c`` — a one-dimensional
logistic regression of whether the feet landed in the simulation held
(:class:`~.episodes.EpisodeRecord`) on their ``u``:

.. math::

    \mathrm{cost}(p) = \sigma\bigl(-(a\,u(p) + c)\bigr)
                     = \sigma\bigl(-((a\theta)^\top\phi(p) + c)\bigr)

which is exactly an :class:`~hexopt.learning.model.L1LogisticModel` with weights ``aθ`` and
intercept ``c``: the file loads wherever a foothold model does (``hexopt costmap --model
FILE``, a problem's ``[costmap] model``). ``a`` is kept ≥ 0 (a value that ranks held feet
lower than slipped ones cannot be turned into a useful cost; the fit then says so in the
model's ``info``). Before any foot has been seen, ``a = c = 0``: cost 0.5 everywhere.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from scipy.special import expit

from hexopt.learning.model import FeatureSpec, L1LogisticModel
from hexopt.learning.reinforcement.value_function import LinearValue

#: Ridge on (a, c) of the calibration (keeps the fit finite when the classes separate).
CALIBRATION_RIDGE = 1e-3


def calibrate(terrain_values: ArrayLike, held: ArrayLike) -> tuple[float, float]:
    """Fit ``P(held) = σ(a u + c)`` by maximum likelihood, ``a ≥ 0``; ``(0, 0)`` without data.

    The classes are weighted to equal total weight: feet that fail are rare (most footholds
    hold) but a fall costs far more than a poorer foothold, so the cost crosses 0.5 where the
    terrain value separates held from failed feet, not where failures become the majority.

    Args:
        terrain_values: ``[F]`` terrain values ``u`` of landed feet.
        held: ``[F]`` whether each held.

    """
    u = np.asarray(terrain_values, dtype=np.float64)
    y = np.asarray(held, dtype=np.float64)
    if u.size == 0 or y.min() == y.max():
        return 0.0, 0.0
    scale = float(np.std(u)) or 1.0

    weight = np.where(y > 0.5, 0.5 / y.mean(), 0.5 / (1.0 - y.mean()))  # balanced classes

    def loss(p: np.ndarray) -> tuple[float, np.ndarray]:
        z = p[0] * u / scale + p[1]
        prob = expit(z)
        nll = np.mean(weight * (np.logaddexp(0.0, z) - y * z)) + CALIBRATION_RIDGE * float(p @ p)
        g = weight * (prob - y)
        grad = np.array([np.mean(g * u / scale), np.mean(g)]) + 2 * CALIBRATION_RIDGE * p
        return float(nll), grad

    result = minimize(loss, np.zeros(2), jac=True, bounds=[(0.0, None), (None, None)])
    return float(result.x[0] / scale), float(result.x[1])


def extract_model(
    value: LinearValue,
    spec: FeatureSpec,
    scaling: tuple[NDArray[np.float64], NDArray[np.float64]],
    scale: float,
    offset: float,
    name: str,
    info: dict[str, Any],
) -> L1LogisticModel:
    """The foothold model ``cost = σ(−(scale · u + offset))`` of a value function.

    The value saw standardised features ``(φ − mean) / std`` (``scaling``), so
    ``u = θᵀ(φ − mean)/std``: the model's weights are ``scale · θ / std`` and its intercept
    ``offset − scale · θᵀ(mean / std)``, a model on the raw features of ``spec``.
    """
    mean, std = scaling
    weights = scale * value.theta / std
    intercept = float(offset - scale * value.theta @ (mean / std))
    return L1LogisticModel(name, spec, info, weights, intercept, 0.0)
