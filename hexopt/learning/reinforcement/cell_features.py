"""The value function's inputs on a whole map: the features of the patch around every cell.

Any :class:`~hexopt.learning.model.FeatureSpec` works (the seed's template features, or another
variant the spec knows): patches are cut in bands of rows (:func:`hexopt.features.extract_patches`)
and turned into features by :meth:`FeatureSpec.features_of`, exactly as a foothold model of that
spec sees them, so the extracted cost model and the learner agree cell by cell.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hexopt.learning.model import FeatureSpec
from hexopt.terrain.heightmap import HeightMap

#: Patches per band (bounds the work memory).
BAND_CELLS = 20_000


def feature_count(spec: FeatureSpec) -> int:
    """Number of features per cell of ``spec``."""
    flat = np.zeros((1, spec.patch_size, spec.patch_size))
    return int(spec.features_of(flat).shape[1])


def cell_features(terrain: HeightMap, spec: FeatureSpec) -> NDArray[np.float32]:
    """``[ny, nx, n]`` features of every cell; NaN where the patch leaves the map.

    Raises:
        ModelMismatchError: the map's resolution is not the spec's.
        TerrainError: the map is smaller than a patch.

    """
    from hexopt.features import extract_patches, patch_valid_mask

    spec.check_resolution(terrain.resolution)
    patch_spec = spec.patch_spec()
    valid = patch_valid_mask(terrain, patch_spec)
    out = np.full((*terrain.shape, feature_count(spec)), np.nan, dtype=np.float32)
    rows = np.flatnonzero(valid.any(axis=1))
    cols = np.flatnonzero(valid.any(axis=0))
    band = max(1, BAND_CELLS // max(1, cols.size))
    for start in range(0, rows.size, band):
        iy, ix = np.meshgrid(rows[start : start + band], cols, indexing="ij")
        cells = np.stack([iy.ravel(), ix.ravel()], axis=1)
        features = spec.features_of(extract_patches(terrain, cells, patch_spec))
        out[iy.ravel(), ix.ravel()] = features
    return out
