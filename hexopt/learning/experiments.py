"""The founding report's experiments: Table 1 (L1-LR), Table 2 (random forest), Figure 9.

Protocol (every number comes from :func:`run_seed_tables` with one seed):

- **Data.** The two real DEMs (jacksboro, topobathy; 100 × 100 cells at 0.01 m, heights in
  [0, 0.05] m), labelled by the oracle (:mod:`hexopt.learning.oracle`) — our stand-in for the
  report's human expert — and the templates of the bank, also labelled by the oracle.
- **Train/test split.** Each DEM is cut in two halves along x with a gap of one patch between
  them: training patches come from one half and test patches from the other (jacksboro: train
  on the low-x half; topobathy: the high-x half), so no test patch shares even one height with
  a training patch. :func:`check_split` proves it (same source cell, equal patch, or overlapping
  footprint → error) before any model is fitted.
- **Test sets.** 20 patches, like the report, *and* ``test_large`` (default 1000, 500 per DEM)
  patches, disjoint from each other; accuracies carry Wilson 95 % confidence intervals. With 20
  patches an interval is ±20 points wide: it cannot separate the methods.
- **Table 1.** L1-LR (``h = 50``, ``λ = 0.05``) on the 51 or 115 template features, trained on the
  templates plus 20 / 50 / 200 "incoming" patches (nested draws from the training halves).
  Columns: template, incoming, total training and test accuracy; non-zero weights.
- **Table 2.** Random forest (1000 trees, a third of the 121 raw heights per split, node size 5
  or 1) trained on the 51 or 115 templates, and on the templates plus 200 incoming patches.
- **Table 1b (issue 10).** The robust features (:mod:`hexopt.features.robust`, the default
  model's: heights clipped to ±3 cm, two scales, shape statistics) against the seed's, with the
  same incoming draws and test cells but no templates (templates are 11 × 11 shapes; the robust
  features read 31 × 31 patches). Those patches reach 15 cm from their cell, so near the DEM
  border they repeat the edge heights, and their outer cells can reach into the other half's
  strip: the labels never cross the halves, but the context of a test patch may overlap a
  training patch's.
- **Figure 9 (like the report's).** Cost maps of both DEMs by the oracle, the L1-LR and the
  forest trained on 115 templates + 200 incoming patches.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from hexopt.errors import ConfigError, HexoptError
from hexopt.learning.datasets import (
    PatchSet,
    check_disjoint,
    label_with_oracle,
    template_patches,
    terrain_patches,
)
from hexopt.learning.forest import ForestConfig, train_forest
from hexopt.learning.training import accuracy, train_l1_model

DEMS = ("jacksboro", "topobathy")


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of the seed tables (defaults: the report's protocol).

    Attributes:
        seed: Seed of every draw and of the forests.
        h: Kernel bandwidth of the template features [m⁻²].
        lam: L1 weight λ.
        incoming: Numbers of incoming training patches of Table 1.
        banks: Template banks compared.
        test_small: Size of the report-sized test set.
        test_large: Size of the large test set (half from each DEM).
        n_trees: Trees per forest.
        node_sizes: Forest node sizes (``min_samples_leaf``).
        forest_incoming: Incoming patches added to the templates in Table 2's second block.
        n_jobs: scikit-learn jobs (1 on a shared machine).
        figure: Also compute and draw Figure 9.
        robust: Also run Table 1b (robust features vs the seed's).

    """

    seed: int = 0
    h: float = 50.0
    lam: float = 0.05
    incoming: tuple[int, ...] = (20, 50, 200)
    banks: tuple[str, ...] = ("51", "115")
    test_small: int = 20
    test_large: int = 1000
    n_trees: int = 1000
    node_sizes: tuple[int, ...] = (5, 1)
    forest_incoming: int = 200
    n_jobs: int = 1
    figure: bool = True
    robust: bool = True

    def __post_init__(self) -> None:
        if min(self.incoming, default=1) < 1 or self.forest_incoming < 0:
            raise ConfigError("incoming", self.incoming, "numbers of patches must be ≥ 1")
        if self.test_small < 1 or self.test_large < 2 or self.test_large % 2:
            raise ConfigError(
                "test_large", self.test_large, "test sets need ≥ 1 patch; test_large even"
            )
        for bank in self.banks:
            if bank not in ("51", "115"):
                raise ConfigError("banks", self.banks, "banks are '51' and '115'")


@dataclass(frozen=True, eq=False)
class Split:
    """Training pool and test sets of the experiments.

    Attributes:
        incoming: Training-half patches in draw order (prefixes are the incoming sets).
        test_small: The report-sized test set.
        test_large: The large test set.
        heightmaps: The DEMs by name.

    """

    incoming: PatchSet
    test_small: PatchSet
    test_large: PatchSet
    heightmaps: dict[str, Any]


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a proportion (95 % for the default ``z``)."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, float(centre - half)), min(1.0, float(centre + half)))


def _halves(heightmap: Any, name: str, patch: int = 11) -> tuple[np.ndarray, np.ndarray]:
    """Return the valid cells of the training and test halves of a DEM (gap between)."""
    k = patch // 2
    nx = heightmap.nx
    iy, ix = np.meshgrid(np.arange(k, heightmap.ny - k), np.arange(k, nx - k), indexing="ij")
    cells = np.stack([iy.ravel(), ix.ravel()], axis=1)
    cut = nx // 2
    low = cells[cells[:, 1] + k < cut - k // 2]
    high = cells[cells[:, 1] - k > cut + (k - k // 2)]
    return (low, high) if name == DEMS[0] else (high, low)


def make_split(config: ExperimentConfig) -> Split:
    """Draw the incoming pool and the two test sets (see the module doc)."""
    from hexopt.terrain import make_terrain

    rng = np.random.default_rng(config.seed)
    heightmaps = {name: make_terrain(name) for name in DEMS}
    per_dem = config.test_large // 2
    pools, smalls, larges = [], [], []
    for i, (name, hm) in enumerate(heightmaps.items()):
        train_cells, test_cells = _halves(hm, name)
        test_cells = test_cells[rng.permutation(len(test_cells))]
        n_small = config.test_small // 2 + (config.test_small % 2 if i == 0 else 0)
        if per_dem + n_small > len(test_cells):
            raise ConfigError("test_large", config.test_large, "more test patches than cells")
        larges.append(terrain_patches(hm, test_cells[:per_dem], name))
        smalls.append(terrain_patches(hm, test_cells[per_dem : per_dem + n_small], name))
        pools += [(name, cell) for cell in train_cells]
    need = max(max(config.incoming, default=0), config.forest_incoming)
    if need > len(pools):
        raise ConfigError("incoming", need, f"only {len(pools)} training cells")
    drawn = [pools[j] for j in rng.permutation(len(pools))[:need]]
    # Label only the drawn cells, keeping the draw order (its prefixes are the incoming sets).
    from hexopt.features import extract_patches

    patches = np.concatenate(
        [extract_patches(heightmaps[name], np.array([cell])) for name, cell in drawn]
    ).reshape(need, 11, 11)
    cells = np.array([cell for _, cell in drawn], dtype=np.int64).reshape(need, 2)
    incoming = label_with_oracle(patches, [name for name, _ in drawn], cells, 0.01)
    return Split(incoming, smalls[0] + smalls[1], larges[0] + larges[1], heightmaps)


def _footprint(data: PatchSet, source: str, shape: tuple[int, int]) -> np.ndarray:
    mask = np.zeros(shape, dtype=bool)
    k = data.patches.shape[1] // 2
    for iy, ix in data.cells[data.sources == source]:
        mask[iy - k : iy + k + 1, ix - k : ix + k + 1] = True
    return mask


def check_split(train: PatchSet, tests: list[PatchSet], heightmaps: dict[str, Any]) -> None:
    """Raise :class:`HexoptError` if any test patch is, equals, or overlaps a training patch."""
    for test in tests:
        check_disjoint(train, test)
        for name, hm in heightmaps.items():
            overlap = _footprint(train, name, hm.shape) & _footprint(test, name, hm.shape)
            if overlap.any():
                raise HexoptError(
                    f"{int(overlap.sum())} cells of {name} lie under both a training and a "
                    "test patch"
                )


def _test_columns(prefix: str, predicted: np.ndarray, data: PatchSet) -> dict[str, Any]:
    hits = int(np.sum(predicted == data.labels))
    low, high = wilson_interval(hits, len(data))
    return {
        f"{prefix}_acc": hits / len(data),
        f"{prefix}_ci_low": low,
        f"{prefix}_ci_high": high,
        f"{prefix}_n": len(data),
    }


def table1(split: Split, config: ExperimentConfig) -> tuple[list[dict[str, Any]], dict]:
    """Run Table 1 (L1-LR); returns its rows and the models by ``(bank, incoming)``."""
    rows, models = [], {}
    for bank in config.banks:
        templates = template_patches(bank)
        for n in config.incoming:
            incoming = split.incoming.subset(np.arange(n))
            train = templates + incoming
            check_split(train, [split.test_small, split.test_large], split.heightmaps)
            model = train_l1_model(train, bank, config.h, config.lam)
            models[(bank, n)] = model
            rows.append(
                {
                    "features": len(templates),
                    "incoming": n,
                    "n_train": len(train),
                    "template_acc": accuracy(model.predict(templates.patches), templates.labels),
                    "incoming_acc": accuracy(model.predict(incoming.patches), incoming.labels),
                    "train_acc": accuracy(model.predict(train.patches), train.labels),
                    **_test_columns(
                        "test20", model.predict(split.test_small.patches), split.test_small
                    ),
                    **_test_columns(
                        "test_large", model.predict(split.test_large.patches), split.test_large
                    ),
                    "nonzero_weights": model.n_nonzero,
                    "solver_status": model.info["status"],
                }
            )
    return rows, models


def _wide(data: PatchSet, heightmaps: dict[str, Any], size: int) -> PatchSet:
    """The same cells as ``data`` with ``size × size`` patches (edge-padded DEMs), same labels."""
    from hexopt.features import PatchSpec, extract_patches
    from hexopt.terrain.heightmap import HeightMap

    k = (size - data.patches.shape[1]) // 2
    patches = np.empty((len(data), size, size))
    for name, hm in heightmaps.items():
        rows = np.flatnonzero(data.sources == name)
        padded = HeightMap(np.pad(hm.heights, k, mode="edge"), hm.resolution)
        patches[rows] = extract_patches(padded, data.cells[rows] + k, PatchSpec(size=size))
    return PatchSet(patches, data.labels, data.costs, data.sources, data.cells, data.resolution)


def table1_robust(split: Split, config: ExperimentConfig) -> list[dict[str, Any]]:
    """Table 1b: L1-LR on the seed's 115 features vs the robust features, incoming only."""
    from hexopt.learning.model import FeatureSpec

    size = FeatureSpec.robust("115", config.h, split.incoming.resolution).patch_size
    wide_small = _wide(split.test_small, split.heightmaps, size)
    wide_large = _wide(split.test_large, split.heightmaps, size)
    rows = []
    for features in ("templates", "robust"):
        for n in config.incoming:
            incoming = split.incoming.subset(np.arange(n))
            check_split(incoming, [split.test_small, split.test_large], split.heightmaps)
            wide = features == "robust"
            train = _wide(incoming, split.heightmaps, size) if wide else incoming
            tests = (wide_small, wide_large) if wide else (split.test_small, split.test_large)
            model = train_l1_model(train, "115", config.h, config.lam, features=features)
            rows.append(
                {
                    "features": f"{features} ({model.weights.size})",
                    "incoming": n,
                    "n_train": len(train),
                    "train_acc": accuracy(model.predict(train.patches), train.labels),
                    **_test_columns("test20", model.predict(tests[0].patches), tests[0]),
                    **_test_columns("test_large", model.predict(tests[1].patches), tests[1]),
                    "nonzero_weights": model.n_nonzero,
                    "solver_status": model.info["status"],
                }
            )
    return rows


def table2(
    split: Split, config: ExperimentConfig, progress: bool = True
) -> tuple[list[dict[str, Any]], dict]:
    """Run Table 2 (random forests); returns its rows and the models by key.

    The classifier learns the ±1 labels. With incoming patches (which carry the oracle's
    continuous cost) a regressor on that cost is also grown; its label is ``cost > 0.5``.
    """
    rows, models = [], {}
    blocks = [0] + ([config.forest_incoming] if config.forest_incoming else [])
    for n in blocks:
        tasks = ("classifier", "regressor") if n else ("classifier",)
        for task in tasks:
            for leaf in config.node_sizes:
                for bank in config.banks:
                    templates = template_patches(bank)
                    train = templates + split.incoming.subset(np.arange(n)) if n else templates
                    check_split(train, [split.test_small, split.test_large], split.heightmaps)
                    forest = ForestConfig(
                        n_trees=config.n_trees,
                        min_samples_leaf=leaf,
                        seed=config.seed,
                        n_jobs=config.n_jobs,
                    )
                    model = train_forest(train, task, forest, progress=progress)
                    models[(bank, leaf, n) if task == "classifier" else (bank, leaf, n, task)] = (
                        model
                    )
                    rows.append(_forest_row(model, task, leaf, len(templates), n, train, split))
    return rows, models


def _forest_row(
    model: Any, task: str, leaf: int, n_templates: int, n: int, train: PatchSet, split: Split
) -> dict[str, Any]:
    row = {
        "task": task,
        "node_size": leaf,
        "templates": n_templates,
        "incoming": n,
        "n_train": len(train),
        "train_acc": accuracy(model.predict(train.patches), train.labels),
        **_test_columns("test20", model.predict(split.test_small.patches), split.test_small),
        **_test_columns("test_large", model.predict(split.test_large.patches), split.test_large),
    }
    if task == "regressor":
        predicted = model.cost(split.test_large.patches)
        row["test_large_cost_corr"] = float(np.corrcoef(predicted, split.test_large.costs)[0, 1])
    return row


def baselines(split: Split) -> dict[str, Any]:
    """Share of bad patches and the majority-class accuracy of each test set."""
    out = {}
    for name, data in (("test20", split.test_small), ("test_large", split.test_large)):
        bad = float(np.mean(data.labels == -1))
        out[name] = {"n": len(data), "bad_fraction": bad, "majority_acc": max(bad, 1 - bad)}
    return out


def config_dict(config: ExperimentConfig) -> dict[str, Any]:
    """Return the settings as a JSON-ready dict."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(config).items()}
