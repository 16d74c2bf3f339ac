"""Train foothold models on patch sets, and the recipe of the shipped default model.

The default model (``hexopt/learning/models/default.json``) is an L1-LR on the 115 template
features (``h = 50`` m⁻², ``λ = 0.05``) trained on oracle labels of: the 115 templates, 600
patches from each real DEM (jacksboro, topobathy) and 300 from each of the rubble, steps,
stepping-stones, gap, slope and fractal generators (seed 0, 0.01 m/cell), so that it has seen
the terrain kinds the planner meets. Rebuild it with ``hexopt experiments default-model``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hexopt.learning.datasets import PatchSet, sample_cells, template_patches, terrain_patches
from hexopt.learning.l1_logistic import fit_l1_logistic
from hexopt.learning.model import FeatureSpec, L1LogisticModel
from hexopt.learning.oracle import OracleConfig
from hexopt.progress import progress_bar

DEFAULT_BANK = "115"
DEFAULT_H = 50.0
DEFAULT_LAM = 0.05
DEFAULT_RECIPE: dict[str, int] = {
    "jacksboro": 600,
    "topobathy": 600,
    "rubble": 300,
    "steps": 300,
    "stepping_stones": 300,
    "gap": 300,
    "slope": 300,
    "fractal": 300,
}


def accuracy(predicted: np.ndarray, labels: np.ndarray) -> float:
    """Fraction of ``predicted`` equal to ``labels`` (NaN for an empty set)."""
    return float(np.mean(np.asarray(predicted) == np.asarray(labels))) if len(labels) else np.nan


def train_l1_model(
    train: PatchSet,
    bank_name: str = DEFAULT_BANK,
    h: float = DEFAULT_H,
    lam: float = DEFAULT_LAM,
    name: str | None = None,
    info: dict[str, Any] | None = None,
) -> L1LogisticModel:
    """Fit L1-LR on the template features of ``train``'s patches.

    Raises:
        ConfigError: one class only, or invalid λ / h.
        NotConvergedError: the solver failed.

    """
    spec = FeatureSpec.templates(bank_name, h, train.resolution, train.patches.shape[1])
    features = spec.features_of(train.patches)
    fit = fit_l1_logistic(features, train.labels, lam)
    model_info = {
        "n_train": len(train),
        "n_bad": int(np.sum(train.labels == -1)),
        "sources": sorted({str(s) for s in train.sources}),
        "objective": fit.objective,
        "status": fit.status,
        "n_nonzero": fit.n_nonzero,
        "train_accuracy": accuracy(fit.predict(features), train.labels),
        **(info or {}),
    }
    return L1LogisticModel(
        name or f"l1lr-{bank_name}-h{h:g}-lam{lam:g}",
        spec,
        model_info,
        fit.weights,
        fit.intercept,
        float(lam),
    )


def default_training_set(
    seed: int = 0,
    recipe: dict[str, int] | None = None,
    config: OracleConfig | None = None,
    progress: bool = True,
) -> PatchSet:
    """Return the oracle-labelled training set of the default model (see the module doc)."""
    from hexopt.terrain import make_terrain, terrain_parameters

    rng = np.random.default_rng(seed)
    data = template_patches(DEFAULT_BANK, 0.01, config)
    for terrain, n in progress_bar(
        (recipe or DEFAULT_RECIPE).items(), desc="sampling", disable=not progress
    ):
        seeded = "seed" in terrain_parameters(terrain)
        heightmap = make_terrain(terrain, seed=seed) if seeded else make_terrain(terrain)
        cells = sample_cells(heightmap, n, rng)
        data = data + terrain_patches(heightmap, cells, terrain, config=config)
    return data


def build_default_model(seed: int = 0, progress: bool = True) -> L1LogisticModel:
    """Train the shipped default model by :data:`DEFAULT_RECIPE`."""
    train = default_training_set(seed, progress=progress)
    info = {"recipe": DEFAULT_RECIPE, "seed": seed, "labels": "oracle (OracleConfig defaults)"}
    return train_l1_model(train, name="default-l1lr-115-h50", info=info)
