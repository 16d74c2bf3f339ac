"""Terrain-template features of height patches (the founding report's 115 templates).

``extract_patch(es)`` cut ``size × size`` patches (:class:`PatchSpec`), ``template_bank`` builds
the 115- or 51-template bank (:mod:`hexopt.features.templates` documents every template),
``patch_features`` and ``feature_map`` evaluate ``exp(-h Σ (t − c)²)`` (vectorised, tiled),
``plot_templates`` draws a bank in one figure.
"""

from hexopt.features.feature_map import feature_bands, feature_map, patch_features
from hexopt.features.patches import PatchSpec, extract_patch, extract_patches, patch_valid_mask
from hexopt.features.plot import plot_templates
from hexopt.features.templates import TemplateBank, template_bank

__all__ = [
    "PatchSpec",
    "TemplateBank",
    "extract_patch",
    "extract_patches",
    "feature_bands",
    "feature_map",
    "patch_features",
    "patch_valid_mask",
    "plot_templates",
    "template_bank",
]
