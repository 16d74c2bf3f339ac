"""Train foothold models on patch sets, and the recipe of the shipped default model.

The default model (``hexopt/learning/models/default.json``) is an L1-LR (``λ = 1``, solved
by liblinear; the cvxpy solution of the same objective agrees to 0.2 % but takes minutes on
this many patches) on the **robust** features of 31 × 31 patches
(:mod:`hexopt.features.robust`: the 115 templates at ``h = 50`` m⁻² on heights clipped to
±3 cm at 1 cm and 3 cm per cell, plus 9 shape statistics), trained on oracle labels
(:mod:`hexopt.learning.oracle`, Snake Monster's foot) of:

- 600 patches from each real DEM (jacksboro, topobathy, 0.01 m/cell);
- :data:`PATCHES_PER_MAP` patches from each of the training maps of every terrain family
  (:mod:`hexopt.terrain.families`): seeds ``0 … n − 1`` with ``n`` from
  :data:`FAMILY_MAPS` (the seeds from :data:`HELD_OUT_SEED` on are never trained on).

``hexopt experiments default-model`` rebuilds it (seeded: the same file every time);
``leave_out`` trains the same recipe without some families, to measure generalisation to a
family never seen. The seed's variant (the 115 template features of 11 × 11 patches) stays
available: ``train_l1_model(..., features="templates")`` and :data:`SEED_RECIPE`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hexopt.learning.datasets import PatchSet, sample_cells, template_patches, terrain_patches
from hexopt.learning.l1_logistic import fit_l1_logistic, sklearn_l1_logistic
from hexopt.learning.model import FeatureSpec, L1LogisticModel
from hexopt.learning.oracle import OracleConfig
from hexopt.progress import progress_bar

DEFAULT_BANK = "115"
DEFAULT_H = 50.0
DEFAULT_LAM = 0.05
#: λ of the default (robust) model: its shape statistics separate the data nearly, so a weak
#: penalty lets the weights grow without bound (and the interior-point solver fail).
DEFAULT_ROBUST_LAM = 1.0
DEFAULT_FEATURES = "robust"
FEATURE_KINDS = ("robust", "templates")
#: Training maps per terrain family (seeds 0 … n − 1).
FAMILY_MAPS: dict[str, int] = {
    "stones": 10,
    "trench": 8,
    "stairs": 5,
    "rubble": 5,
    "slope": 4,
    "blocks": 5,
    "dem": 4,
}
PATCHES_PER_MAP = 250
DEM_PATCHES: dict[str, int] = {"jacksboro": 600, "topobathy": 600}
#: Family maps with seeds from here on are held out of every training set; ``hexopt bench
#: terrains`` scores models from here on.
HELD_OUT_SEED = 1000
#: The seed model's recipe (115 templates + generator patches, 11 × 11), for comparisons.
SEED_RECIPE: dict[str, int] = {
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


def feature_spec(
    features: str, bank_name: str, h: float, resolution: float, patch_size: int
) -> FeatureSpec:
    """The spec of ``features`` (``"robust"`` or ``"templates"``) for patches of ``patch_size``.

    Raises:
        ConfigError: unknown kind, or a patch size that does not fit the robust features.

    """
    from hexopt.errors import ConfigError

    if features == "templates":
        return FeatureSpec.templates(bank_name, h, resolution, patch_size)
    if features != "robust":
        raise ConfigError("features", features, f"must be one of {FEATURE_KINDS}")
    spec = FeatureSpec.robust(bank_name, h, resolution)
    if spec.patch_size != patch_size:
        raise ConfigError(
            "patch size",
            patch_size,
            f"robust features read {spec.patch_size} × {spec.patch_size} patches",
        )
    return spec


def train_l1_model(
    train: PatchSet,
    bank_name: str = DEFAULT_BANK,
    h: float = DEFAULT_H,
    lam: float = DEFAULT_LAM,
    name: str | None = None,
    info: dict[str, Any] | None = None,
    features: str = "templates",
    solver: str = "CLARABEL",
) -> L1LogisticModel:
    """Fit L1-LR on the ``features`` (``"templates"`` or ``"robust"``) of ``train``'s patches.

    ``solver`` is a cvxpy solver (``"CLARABEL"``), or ``"liblinear"`` for scikit-learn's
    solution of the same objective (:func:`~hexopt.learning.l1_logistic.sklearn_l1_logistic`,
    much faster on ten thousand patches).

    Raises:
        ConfigError: one class only, invalid λ / h, or patches unfit for the features.
        NotConvergedError: the solver failed.

    """
    spec = feature_spec(features, bank_name, h, train.resolution, train.patches.shape[1])
    inputs = spec.features_of(train.patches)
    if solver == "liblinear":
        fit = sklearn_l1_logistic(inputs, train.labels, lam, tol=1e-4)
    else:
        fit = fit_l1_logistic(inputs, train.labels, lam, solver)
    model_info = {
        "solver": fit.solver,
        "n_train": len(train),
        "n_bad": int(np.sum(train.labels == -1)),
        "sources": sorted({str(s).split(":")[0] for s in train.sources}),
        "objective": fit.objective,
        "status": fit.status,
        "n_nonzero": fit.n_nonzero,
        "train_accuracy": accuracy(fit.predict(inputs), train.labels),
        **(info or {}),
    }
    prefix = "l1lr" if features == "templates" else f"l1lr-{features}"
    return L1LogisticModel(
        name or f"{prefix}-{bank_name}-h{h:g}-lam{lam:g}",
        spec,
        model_info,
        fit.weights,
        fit.intercept,
        float(lam),
    )


def seed_training_set(
    seed: int = 0, config: OracleConfig | None = None, progress: bool = True
) -> PatchSet:
    """The seed model's training set: the 115 templates + :data:`SEED_RECIPE` patches (11²)."""
    from hexopt.terrain import make_terrain, terrain_parameters

    rng = np.random.default_rng(seed)
    data = template_patches(DEFAULT_BANK, 0.01, config)
    for terrain, n in progress_bar(SEED_RECIPE.items(), desc="sampling", disable=not progress):
        seeded = "seed" in terrain_parameters(terrain)
        heightmap = make_terrain(terrain, seed=seed) if seeded else make_terrain(terrain)
        cells = sample_cells(heightmap, n, rng)
        data = data + terrain_patches(heightmap, cells, terrain, config=config)
    return data


def default_training_set(
    seed: int = 0,
    config: OracleConfig | None = None,
    progress: bool = True,
    leave_out: Sequence[str] = (),
) -> PatchSet:
    """Return the oracle-labelled training set of the default model (see the module doc).

    Raises:
        ConfigError: ``leave_out`` names an unknown family.

    """
    from hexopt.errors import ConfigError
    from hexopt.learning.family_data import family_patches
    from hexopt.terrain import make_terrain
    from hexopt.terrain.families import make_family

    unknown = sorted(set(leave_out) - set(FAMILY_MAPS))
    if unknown:
        raise ConfigError("leave_out", unknown, f"families are {', '.join(FAMILY_MAPS)}")
    size = FeatureSpec.robust(DEFAULT_BANK, DEFAULT_H, 0.01).patch_size
    rng = np.random.default_rng(seed)
    parts = []
    for name, n in DEM_PATCHES.items():
        heightmap = make_terrain(name)
        parts.append(
            terrain_patches(heightmap, sample_cells(heightmap, n, rng, size), name, size, config)
        )
    maps = [(f, s) for f, n in FAMILY_MAPS.items() if f not in leave_out for s in range(n)]
    for family, map_seed in progress_bar(maps, desc="family maps", disable=not progress):
        terrain = make_family(family, map_seed)
        parts.append(family_patches(terrain, PATCHES_PER_MAP, rng, size, config))
    data = parts[0]
    for part in parts[1:]:
        data = data + part
    return data


def build_default_model(
    seed: int = 0,
    progress: bool = True,
    leave_out: Sequence[str] = (),
    solver: str = "liblinear",
) -> L1LogisticModel:
    """Train the shipped default model by the module doc's recipe (``leave_out``: families)."""
    train = default_training_set(seed, progress=progress, leave_out=leave_out)
    info = {
        "recipe": {
            "features": DEFAULT_FEATURES,
            "dem_patches": DEM_PATCHES,
            "family_maps": {f: n for f, n in FAMILY_MAPS.items() if f not in leave_out},
            "patches_per_map": PATCHES_PER_MAP,
        },
        "seed": seed,
        "left_out": sorted(leave_out),
        "labels": "oracle (OracleConfig defaults)",
    }
    name = "default-l1lr-robust-115-h50" + "".join(f"-no-{f}" for f in sorted(leave_out))
    return train_l1_model(
        train,
        lam=DEFAULT_ROBUST_LAM,
        name=name,
        info=info,
        features=DEFAULT_FEATURES,
        solver=solver,
    )
