"""``hexopt bench l1lr``: a 20-value λ path of L1-LR, cvxpy (one compiled problem) vs liblinear.

Data: template features (bank ``--bank``, ``h = --h``) of ``--patches`` oracle-labelled patches
drawn from the two real DEMs plus the templates themselves (the experiments' training data).
λ runs over ``--lams`` values log-spaced in ``[--lam-min, --lam-max]``. Timed in one process:

- ``cvxpy_path_s``: :class:`~hexopt.learning.l1_logistic.L1LogisticProblem` built once and solved
  for every λ (the parameter re-uses the compilation), including the build;
- ``cvxpy_fresh_s``: a new problem per λ (compiled each time), to show what the reuse saves;
- ``sklearn_path_s``: scikit-learn liblinear, ``C = 1/λ``, one fit per λ.

``cvxpy_compile_first_s`` / ``cvxpy_compile_later_mean_s`` show the compilation the λ parameter
saves; on these sizes the interior-point solve dominates, so the saving is small.

Per λ it reports both objectives (the module's formula), their relative difference (the issue
asks ≤ 1e-4) and the non-zero weights of each solution. Best of ``--repeats`` runs for times.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hexopt.learning.l1_logistic import L1LogisticProblem, fit_l1_logistic, sklearn_l1_logistic

DESCRIPTION = "20-value λ path of L1-LR: cvxpy (compiled once) vs scikit-learn liblinear"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hexopt bench l1lr``."""
    parser.add_argument("--patches", type=int, default=1000, help="DEM patches [1000]")
    parser.add_argument("--bank", choices=("115", "51"), default="115")
    parser.add_argument("--h", type=float, default=50.0, help="kernel bandwidth [1/m²] [50]")
    parser.add_argument("--lams", type=int, default=20, help="λ values [20]")
    parser.add_argument("--lam-min", type=float, default=0.05)
    parser.add_argument("--lam-max", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=1, help="best-of repeats for times [1]")
    parser.add_argument("--seed", type=int, default=0)


def training_data(patches: int, bank: str, h: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Features and oracle labels of DEM patches plus the templates."""
    from hexopt.learning.datasets import sample_cells, template_patches, terrain_patches
    from hexopt.learning.model import FeatureSpec
    from hexopt.terrain import make_terrain

    rng = np.random.default_rng(seed)
    data = template_patches(bank)
    for name in ("jacksboro", "topobathy"):
        hm = make_terrain(name)
        data = data + terrain_patches(hm, sample_cells(hm, patches // 2, rng), name)
    spec = FeatureSpec.templates(bank, h, 0.01)
    return spec.features_of(data.patches), data.labels


def _best(fn, repeats: int) -> tuple[float, object]:  # noqa: ANN001 - a zero-argument callable
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def run(args: argparse.Namespace) -> dict:
    """Time the three λ paths and compare their solutions."""
    x, y = training_data(args.patches, args.bank, args.h, args.seed)
    lams = np.geomspace(args.lam_min, args.lam_max, args.lams)
    cvx_time, cvx = _best(lambda: L1LogisticProblem(x, y).path(lams), args.repeats)
    fresh_time, _ = _best(lambda: [fit_l1_logistic(x, y, lam) for lam in lams], 1)
    skl_time, skl = _best(lambda: [sklearn_l1_logistic(x, y, lam) for lam in lams], args.repeats)
    rows = []
    for lam, ours, ref in zip(lams, cvx, skl):
        rows.append(
            {
                "lam": float(lam),
                "cvxpy_objective": ours.objective,
                "sklearn_objective": ref.objective,
                "relative_difference": (ref.objective - ours.objective) / abs(ours.objective),
                "cvxpy_status": ours.status,
                "cvxpy_s": ours.solve_time,
                "cvxpy_compile_s": ours.compile_time,
                "sklearn_s": ref.solve_time,
                "cvxpy_nonzero": ours.n_nonzero,
                "sklearn_nonzero": ref.n_nonzero,
            }
        )
    worst = max(abs(r["relative_difference"]) for r in rows)
    return {
        "data": {"patches": len(y), "features": x.shape[1], "bad": int(np.sum(y == -1))},
        "lams": len(lams),
        "cvxpy_path_s": cvx_time,
        "cvxpy_fresh_s": fresh_time,
        "sklearn_path_s": skl_time,
        "cvxpy_over_sklearn": cvx_time / skl_time,
        "reuse_speedup": fresh_time / cvx_time,
        "cvxpy_compile_first_s": cvx[0].compile_time,
        "cvxpy_compile_later_mean_s": float(np.mean([f.compile_time for f in cvx[1:]])),
        "max_relative_objective_difference": worst,
        "objectives_agree_1e-4": bool(worst <= 1e-4),
        "path": rows,
    }
