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
FILE``, a problem's ``[costmap] model``). ``a`` is kept ≥ 0 (a value that ranks the positive
class lower cannot be turned into a useful cost). Before any data, ``a = c = 0``: cost 0.5
everywhere.

**What the two numbers are fitted to** (:attr:`~.learner.LearnerConfig.calibration`), both
from the training episodes only:

- ``"held"`` — whether the feet landed in the simulation held: the learner's own signal, and
  what the search of the next episodes uses. Measured (seed 0, 30 wander episodes, 8 tuning
  maps of each family's whole range): it puts the 0.5 line among the stone tops — 35 % of
  their safe cells accepted while trenches reach 98 % / 100 %: few feet fail (1.3 % of
  1716), and the balanced fit puts the line where the value of the failed feet lies, above
  that of much of a stone top.
- ``"truth"`` (default for the written model) — the exact ``safe`` and ``hole`` cells
  (:mod:`hexopt.terrain.families`) of the maps the training episodes walked, sampled per map
  (:func:`calibrate_truth`): the slope ``a`` of the balanced fit of safe against hole, and the
  0.5 line at the value above which ``1 − TRUTH_SAFE_QUANTILE`` of those safe cells lie —
  issue 12's target is asymmetric (accept ≥ 90 % of safe cells, reject ≥ 95 % of holes), so
  the line is put as high as the safe cells allow, with a margin. Two numbers come from
  geometry; the direction ``θ`` — which features make a foothold good — is the RL's alone.
  Never fitted on tuning or held-out maps (:mod:`.terrain_sets`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from scipy.special import expit

from hexopt.learning.model import FeatureSpec, L1LogisticModel
from hexopt.learning.reinforcement.value_function import LinearValue

#: Share of the training maps' safe cells the ``"truth"`` calibration leaves on the rejected
#: side of its 0.5 line (it accepts the other 95 %). Chosen on the tuning maps (seed 0, 40 wander
#: episodes; accepted / rejected on 10 target stones maps): 0.01 → 100 % / 85 %, 0.03 →
#: 99.4 % / 88.5 %, 0.05 → 97.3 % / 90.8 %, 0.10 → 85.6 % / 93.8 % — 0.05 is the highest
#: line that keeps the stones' acceptance above 90 % with a margin (trenches: 100 % / 100 % at
#: every one); the balanced fit's own line gives 99.9 % / 85.8 %.
#: (Chosen for the earlier state-credit model; kept for the per-foot-credit one, whose shipped
#: 40-episode model accepts 95.5 % and rejects 97.8 % on 8 tuning target stones maps at it.)
TRUTH_SAFE_QUANTILE = 0.05
#: Ridge on (a, c) of the calibration (keeps the fit finite when the classes separate).
CALIBRATION_RIDGE = 1e-3


def calibrate(terrain_values: ArrayLike, positive: ArrayLike) -> tuple[float, float]:
    """Fit ``P(positive) = σ(a u + c)`` by maximum likelihood, ``a ≥ 0``; ``(0, 0)`` without both.

    The classes are weighted to equal total weight, so the cost crosses 0.5 where the terrain
    value separates the two classes, not where one becomes the majority (failed feet are
    rare; hole cells are fewer than safe ones on most maps).

    Args:
        terrain_values: ``[F]`` terrain values ``u`` (landed feet, or cells).
        positive: ``[F]`` whether each foot held (``"held"``) or cell is safe (``"truth"``).

    """
    u = np.asarray(terrain_values, dtype=np.float64)
    y = np.asarray(positive, dtype=np.float64)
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


def calibrate_truth(
    terrain_values: ArrayLike, safe: ArrayLike, quantile: float = TRUTH_SAFE_QUANTILE
) -> tuple[float, float]:
    """``(a, c)`` of the ``"truth"`` calibration (module doc); ``(0, 0)`` without both kinds.

    Args:
        terrain_values: ``[F]`` terrain values ``u`` of training cells.
        safe: ``[F]`` whether each cell is safe (else a hole).
        quantile: Share of the safe cells left below the 0.5 line.

    """
    u = np.asarray(terrain_values, dtype=np.float64)
    y = np.asarray(safe, dtype=bool)
    scale, _ = calibrate(u, y)
    if scale == 0.0:
        return 0.0, 0.0
    return scale, float(-scale * np.quantile(u[y], quantile))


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
