"""Terrain families as training data and as a test: oracle-labelled patches, truth, accuracy.

- :func:`family_patches` draws cells of a :class:`~hexopt.terrain.families.FamilyTerrain` —
  half uniformly, half among cells near a height change (edges, walls, rock flanks), where the
  verdicts change — and labels their patches with the oracle.
- :func:`truth_masks` is the family's exact truth, or for DEM crops the oracle's verdict.
- :func:`costmap_accuracy` scores a cost map against that truth: the share of safe cells
  accepted (cost < 0.5) and of hole cells rejected (cost ≥ 0.5), over the cost map's valid
  cells.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.learning.datasets import PatchSet, terrain_patches
from hexopt.learning.oracle import OracleConfig
from hexopt.terrain.families import FamilyTerrain

#: Cells within this distance [m] of a height change of more than EDGE_STEP count as "near".
EDGE_RADIUS = 0.05
EDGE_STEP = 0.005  # [m]


def near_edges(ft: FamilyTerrain) -> NDArray[np.bool_]:
    """``[ny, nx]`` cells within :data:`EDGE_RADIUS` of a height change above :data:`EDGE_STEP`."""
    h = ft.heightmap.heights
    k = max(1, int(round(EDGE_RADIUS / ft.heightmap.resolution)))
    span = ndimage.maximum_filter(h, size=3) - ndimage.minimum_filter(h, size=3)
    return ndimage.binary_dilation(span > EDGE_STEP, iterations=k)


def family_patches(
    ft: FamilyTerrain,
    n: int,
    rng: np.random.Generator,
    patch_size: int,
    config: OracleConfig | None = None,
) -> PatchSet:
    """``n`` oracle-labelled patches of ``ft``: half uniform, half near edges (module doc)."""
    k = patch_size // 2
    inside = np.zeros(ft.heightmap.shape, bool)
    inside[k:-k, k:-k] = True
    everywhere = np.argwhere(inside)
    near = np.argwhere(inside & near_edges(ft))
    n_near = min(n // 2, len(near))
    picks = [near[rng.permutation(len(near))[:n_near]]] if n_near else []
    rest = n - n_near
    picks.append(everywhere[rng.permutation(len(everywhere))[:rest]])
    cells = np.unique(np.concatenate(picks), axis=0)
    source = f"{ft.family}:{ft.seed}"
    return terrain_patches(ft.heightmap, cells, source, patch_size, config)


def truth_masks(
    ft: FamilyTerrain, config: OracleConfig | None = None
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(safe, hole)`` of ``ft``: exact, or the oracle's good / bad cells for DEM crops."""
    if ft.reference == "exact":
        return ft.safe, ft.hole
    from hexopt.learning.costmap import compute_costmap
    from hexopt.learning.model import oracle_model

    oracle = compute_costmap(ft.heightmap, oracle_model(ft.heightmap.resolution, config))
    return oracle.valid & (oracle.cost < 0.5), oracle.valid & (oracle.cost >= 0.5)


def costmap_accuracy(
    cost: NDArray[np.float64],
    valid: NDArray[np.bool_],
    safe: NDArray[np.bool_],
    hole: NDArray[np.bool_],
) -> dict[str, Any]:
    """Safe cells accepted and hole cells rejected by a cost map, over its valid cells.

    Returns:
        ``safe_accepted`` and ``hole_rejected`` (fractions, NaN without such cells) and the
        cell counts ``n_safe``, ``n_hole``.

    """
    safe, hole = safe & valid, hole & valid
    accepted = cost < 0.5
    n_safe, n_hole = int(safe.sum()), int(hole.sum())
    return {
        "safe_accepted": float(accepted[safe].mean()) if n_safe else float("nan"),
        "hole_rejected": float((~accepted[hole]).mean()) if n_hole else float("nan"),
        "n_safe": n_safe,
        "n_hole": n_hole,
    }
