"""How well a cost map separates safe cells from holes, on family maps with exact truth.

Issue 12's measure, on the cells beyond the level start platform (``x > EVAL_FROM_X``: stone
tops and gaps, the ground around a trench and its floor) where the cost map is valid:

- **safe accepted**: fraction of the family's ``safe`` cells
  (:class:`~hexopt.terrain.families.FamilyTerrain`: every point within the foot radius + 1 cm
  on one level face) with cost < 0.5;
- **holes rejected**: fraction of its ``hole`` cells (a floor between stones or of a trench)
  with cost ≥ 0.5;
- **AUC**: probability that a random hole cell costs more than a random safe cell (ties
  half) — whether the cost *ranks* them right, whatever the threshold.

Over several maps (:func:`pooled`) the fractions are pooled over all their cells with a 95 %
Wilson interval — cells of one map are not independent, so the interval is optimistic — and,
more conservatively, the maps that meet the target by themselves are counted, with a Wilson
interval over maps.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.learning.experiments import wilson_interval
from hexopt.terrain.families import FamilyTerrain

#: Accuracy is measured beyond the start platform (which ends at 0.45 m) [m].
EVAL_FROM_X = 0.5
#: Issue 12's targets: safe cells accepted, hole cells rejected.
TARGET_ACCEPTED, TARGET_REJECTED = 0.90, 0.95


def judged_cells(
    ft: FamilyTerrain, valid: NDArray[np.bool_]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(safe, hole)`` cells of ``ft`` judged by the measure: beyond the platform, valid."""
    beyond = (ft.heightmap.x_coords > EVAL_FROM_X)[None, :] & valid
    return ft.safe & beyond, ft.hole & beyond


def auc(cost: NDArray, safe: NDArray[np.bool_], hole: NDArray[np.bool_]) -> float:
    """P(cost of a random hole cell > cost of a random safe cell), ties half; NaN if empty."""
    if not safe.any() or not hole.any():
        return float("nan")
    from scipy.stats import mannwhitneyu

    statistic = mannwhitneyu(cost[hole], cost[safe], alternative="two-sided").statistic
    return float(statistic / (hole.sum() * safe.sum()))


def map_accuracy(ft: FamilyTerrain, cost: NDArray, valid: NDArray[np.bool_]) -> dict[str, Any]:
    """Counts and fractions of one map (module doc); fractions NaN without such cells."""
    safe, hole = judged_cells(ft, valid)
    n_safe, n_hole = int(safe.sum()), int(hole.sum())
    accepted = int((cost[safe] < 0.5).sum())
    rejected = int((cost[hole] >= 0.5).sum())
    return {
        "n_safe": n_safe,
        "n_hole": n_hole,
        "accepted": accepted,
        "rejected": rejected,
        "safe_accepted": accepted / n_safe if n_safe else float("nan"),
        "holes_rejected": rejected / n_hole if n_hole else float("nan"),
        "auc": auc(cost, safe, hole),
    }


def pooled(maps: list[dict[str, Any]]) -> dict[str, Any]:
    """Pool :func:`map_accuracy` results of several maps (module doc)."""
    n_safe = sum(m["n_safe"] for m in maps)
    n_hole = sum(m["n_hole"] for m in maps)
    accepted = sum(m["accepted"] for m in maps)
    rejected = sum(m["rejected"] for m in maps)
    judged = [m for m in maps if m["n_safe"] and m["n_hole"]]
    meeting = sum(
        m["safe_accepted"] >= TARGET_ACCEPTED and m["holes_rejected"] >= TARGET_REJECTED
        for m in judged
    )
    aucs = [m["auc"] for m in judged if np.isfinite(m["auc"])]
    return {
        "maps": len(maps),
        "safe_accepted": accepted / n_safe if n_safe else float("nan"),
        "safe_accepted_wilson95": list(wilson_interval(accepted, n_safe)),
        "holes_rejected": rejected / n_hole if n_hole else float("nan"),
        "holes_rejected_wilson95": list(wilson_interval(rejected, n_hole)),
        "safe_accepted_worst_map": min((m["safe_accepted"] for m in judged), default=None),
        "holes_rejected_worst_map": min((m["holes_rejected"] for m in judged), default=None),
        "maps_meeting_target": meeting,
        "maps_meeting_target_wilson95": list(wilson_interval(meeting, len(judged))),
        "auc_mean": float(np.mean(aucs)) if aucs else None,
        "n_safe": n_safe,
        "n_hole": n_hole,
    }
