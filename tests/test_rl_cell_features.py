"""The learner's per-cell features equal the feature map a foothold model of the same spec uses."""

import numpy as np

from hexopt.features import feature_map, template_bank
from hexopt.learning.model import FeatureSpec
from hexopt.learning.reinforcement.cell_features import cell_features, feature_count
from hexopt.terrain import generators


def test_cell_features_match_the_feature_map():
    """On stepping stones, every cell's features equal hexopt.features.feature_map's (float32),
    and cells within half a patch of the edge are NaN in both."""
    terrain = generators.stepping_stones(length=0.5, width=0.4, seed=1)
    spec = FeatureSpec.templates("115", 50.0, 0.01)
    ours = cell_features(terrain, spec)
    reference = feature_map(terrain, template_bank("115"), 50.0)
    assert ours.shape == reference.shape and feature_count(spec) == 115
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(reference))
    finite = np.isfinite(reference)
    np.testing.assert_allclose(ours[finite], reference[finite], atol=1e-5)
