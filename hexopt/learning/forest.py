"""Random forests on raw patches (the founding report's second learner), with scikit-learn.

The inputs are the ``size²`` heights of a patch relative to its centre (121 for 11 × 11). As in
the report: 1000 trees, a third of the features tried at each split (``max_features = 1/3``),
node size 5 or 1 (``min_samples_leaf``). A **classifier** learns the ±1 labels (cost =
probability of "bad"); a **regressor** learns the oracle's continuous cost. Training grows the
forest ``chunk`` trees at a time (``warm_start``) to show progress; scikit-learn draws each
tree's seed from ``seed`` the same way either way, so the forest is identical to one grown at
once (tested).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from hexopt.errors import ConfigError
from hexopt.learning.datasets import PatchSet
from hexopt.learning.model import FeatureSpec, ForestModel
from hexopt.progress import progress_bar

TASKS = ("classifier", "regressor")
PROGRESS_TREES = 200  # forests of at least this many trees show a progress bar by default


@dataclass(frozen=True)
class ForestConfig:
    """Random-forest settings.

    Attributes:
        n_trees: Number of trees (the report: 1000).
        max_features: Fraction of the inputs tried at each split (the report: 1/3).
        min_samples_leaf: Node size: fewest training patches in a leaf (the report: 5 or 1).
        seed: Seed of the forest (bootstrap samples and split features).
        n_jobs: Parallel jobs for scikit-learn (1: the machine may be shared).
        chunk: Trees grown between two progress updates.

    """

    n_trees: int = 1000
    max_features: float = 1.0 / 3.0
    min_samples_leaf: int = 5
    seed: int = 0
    n_jobs: int = 1
    chunk: int = 50

    def __post_init__(self) -> None:
        for name in ("n_trees", "min_samples_leaf", "chunk", "n_jobs"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ConfigError(name, value, "must be an integer ≥ 1")
        if not 0.0 < float(self.max_features) <= 1.0:
            raise ConfigError("max_features", self.max_features, "must be a fraction in (0, 1]")


def make_estimator(task: str, config: ForestConfig) -> Any:
    """Return an unfitted scikit-learn forest for ``task`` (``classifier`` or ``regressor``)."""
    from sklearn.ensemble import RandomForestClassifier, RandomForestRegressor

    if task not in TASKS:
        raise ConfigError("task", task, f"must be one of {TASKS}")
    cls = RandomForestClassifier if task == "classifier" else RandomForestRegressor
    return cls(
        n_estimators=min(config.chunk, config.n_trees),
        max_features=float(config.max_features),
        min_samples_leaf=int(config.min_samples_leaf),
        random_state=int(config.seed),
        n_jobs=int(config.n_jobs),
        warm_start=True,
    )


def _targets(train: PatchSet, task: str) -> np.ndarray:
    if task == "classifier":
        if np.unique(train.labels).size < 2:
            raise ConfigError("labels", np.unique(train.labels).tolist(), "need good and bad")
        return train.labels
    if not np.all(np.isfinite(train.costs)):
        raise ConfigError(
            "costs",
            "NaN",
            "the regressor learns the oracle's continuous cost; these patches have none",
            hint="label them with the oracle, or train a classifier",
        )
    return train.costs


def train_forest(
    train: PatchSet,
    task: str = "classifier",
    config: ForestConfig | None = None,
    *,
    name: str | None = None,
    progress: bool | None = None,
    info: dict[str, Any] | None = None,
) -> ForestModel:
    """Grow a random forest on the raw patches of ``train``.

    Args:
        train: Training patches with labels (classifier) or oracle costs (regressor).
        task: ``"classifier"`` (±1 labels) or ``"regressor"`` (continuous cost).
        config: Forest settings (default: the report's, node size 5).
        name: Model name (default from the settings).
        progress: Show a tqdm bar (default: for at least 200 trees).
        info: Extra facts to record in the model.

    Raises:
        ConfigError: bad settings, one class only, or no costs for a regressor.

    """
    config = config or ForestConfig()
    y = _targets(train, task)
    x = train.patches.reshape(len(train), -1)
    estimator = make_estimator(task, config)
    show = config.n_trees >= PROGRESS_TREES if progress is None else progress
    with progress_bar(
        total=config.n_trees, desc=f"forest {task}", unit="tree", disable=not show
    ) as bar:
        while len(getattr(estimator, "estimators_", [])) < config.n_trees:
            grown = len(getattr(estimator, "estimators_", []))
            estimator.set_params(n_estimators=min(config.n_trees, grown + config.chunk))
            estimator.fit(x, y)
            bar.update(len(estimator.estimators_) - grown)
    spec = FeatureSpec(
        "raw", train.patches.shape[1], True, float(train.resolution), None, None, None
    )
    model_info = {"task": task, "n_train": len(train), **asdict(config), **(info or {})}
    default = f"forest-{task}-{config.n_trees}t-leaf{config.min_samples_leaf}"
    return ForestModel(name or default, spec, model_info, estimator)
