"""Tests of the cvxpy L1-regularised logistic regression against scikit-learn and theory."""

import numpy as np
import pytest

from hexopt.errors import ConfigError, SolverNotFoundError
from hexopt.learning.l1_logistic import (
    L1LogisticProblem,
    fit_l1_logistic,
    l1_objective,
    sklearn_l1_logistic,
)


def synthetic(n=200, d=30, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.random((n, d))
    w = np.zeros(d)
    w[: min(4, d)] = rng.normal(0.0, 3.0, min(4, d))
    score = x @ w
    y = np.where(score - np.median(score) + rng.normal(0.0, 0.5, n) > 0, 1, -1)
    return x, y


@pytest.mark.parametrize("lam", [0.05, 1.0, 5.0])
def test_objective_matches_sklearn_liblinear_within_1e_4(lam):
    """cvxpy and liblinear (C = 1/λ) reach the same objective within 1e-4 relative."""
    x, y = synthetic()
    ours = fit_l1_logistic(x, y, lam)
    ref = sklearn_l1_logistic(x, y, lam)
    assert ours.status == "optimal"
    assert abs(ours.objective - ref.objective) <= 1e-4 * abs(ref.objective)
    # The optimum is the minimum: liblinear's point can never be clearly better.
    assert ours.objective <= ref.objective * (1 + 1e-7)


def test_lambda_path_reuses_one_problem_and_equals_fresh_solves():
    """A λ path on one compiled problem gives the same solutions as separate problems."""
    x, y = synthetic(seed=1)
    problem = L1LogisticProblem(x, y)
    lams = [5.0, 0.5, 0.05]
    path = problem.path(lams)
    assert problem.problem.is_dpp()
    for fit, lam in zip(path, lams):
        fresh = fit_l1_logistic(x, y, lam)
        assert fit.objective == pytest.approx(fresh.objective, rel=1e-6)


def test_more_regularisation_gives_fewer_nonzero_weights():
    """The number of non-zero weights falls as λ grows, to zero beyond ‖Xᵀ(y01 − p)‖∞."""
    x, y = synthetic(seed=2)
    fits = L1LogisticProblem(x, y).path(np.geomspace(0.01, 20.0, 6))
    counts = [f.n_nonzero for f in fits]
    assert counts[0] > counts[-1]
    # With w = 0 the optimal b is the log-odds; w = 0 stays optimal when
    # λ ≥ ‖Xᵀ(t − p̄)‖∞ with t = (y + 1)/2 and p̄ the fraction of +1.
    t = (y + 1) / 2
    lam_max = np.abs(x.T @ (t - t.mean())).max()
    big = fit_l1_logistic(x, y, 1.01 * lam_max)
    assert big.n_nonzero == 0
    assert big.intercept == pytest.approx(np.log(t.mean() / (1 - t.mean())), abs=1e-4)


def test_predictions_follow_the_sign_of_the_decision_and_cost_is_bad_probability():
    """predict = sgn(wᵀx + b); the cost is 1/(1+exp(wᵀx + b)), in [0, 1], 0.5 at the boundary."""
    x, y = synthetic(seed=3)
    fit = fit_l1_logistic(x, y, 0.1)
    decision = fit.decision(x)
    assert np.all(fit.predict(x) == np.where(decision >= 0, 1, -1))
    cost = fit.bad_probability(x)
    np.testing.assert_allclose(cost, 1 / (1 + np.exp(decision)), rtol=1e-12)
    assert np.mean(fit.predict(x) == y) > 0.8


def test_objective_helper_is_the_formula():
    """l1_objective is Σ log(1 + exp(−y(wᵀx + b))) + λ‖w‖₁."""
    x, y = synthetic(n=20, d=3)
    w, b, lam = np.array([0.3, -1.0, 2.0]), 0.25, 0.7
    expected = sum(np.log1p(np.exp(-yi * (xi @ w + b))) for xi, yi in zip(x, y))
    assert l1_objective(w, b, x, y, lam) == pytest.approx(expected + lam * 3.3)


def test_bad_training_data_raises_clear_errors():
    """One class only, labels other than ±1, NaN features, negative λ or no solver are errors."""
    x, y = synthetic(n=20, d=3)
    with pytest.raises(ConfigError, match="both good and bad"):
        fit_l1_logistic(x, np.ones(20), 0.1)
    with pytest.raises(ConfigError, match="−1"):
        fit_l1_logistic(x, np.arange(20), 0.1)
    bad = x.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ConfigError, match="finite"):
        fit_l1_logistic(bad, y, 0.1)
    with pytest.raises(ConfigError, match="λ"):
        fit_l1_logistic(x, y, -1.0)
    with pytest.raises(SolverNotFoundError):
        L1LogisticProblem(x, y, solver="NO_SUCH_SOLVER")


@pytest.mark.benchmark
def test_l1lr_benchmark_runs_and_its_objectives_agree():
    """`hexopt bench l1lr` (tiny sizes) times three paths and its objectives agree to 1e-4."""
    import argparse

    from hexopt.commands.bench import _benchmark_files, _load

    module = _load("l1lr", _benchmark_files()["l1lr"])
    parser = argparse.ArgumentParser()
    module.add_arguments(parser)
    result = module.run(parser.parse_args(["--patches", "100", "--lams", "3"]))
    assert result["objectives_agree_1e-4"] and len(result["path"]) == 3
    assert result["cvxpy_path_s"] > 0 and result["sklearn_path_s"] > 0
