r"""L1-regularised logistic regression (L1-LR) with cvxpy, and its scikit-learn cross-check.

The problem, for features ``X [N, n]`` and labels ``y ∈ {−1, +1}`` (+1 = good foothold):

.. math:: \min_{w, b} \; \sum_i \log\left(1 + e^{-y_i (w^\top x_i + b)}\right) + \lambda \|w\|_1

with an unpenalised intercept ``b``. ``λ`` is a cvxpy ``Parameter``, so :class:`L1LogisticProblem`
compiles the problem once and a λ path re-solves it without re-compiling (the problem is DPP).
The prediction is ``sgn(wᵀx + b)``; the foothold cost is the probability of "bad",
``1 / (1 + exp(wᵀx + b))``.

scikit-learn's liblinear solves ``‖w̃‖₁ + C Σ loss`` with the intercept as an extra, *penalised*
weight on a constant feature ``intercept_scaling``; with ``C = 1/λ`` and a large
``intercept_scaling`` its penalty on ``b`` vanishes and the two objectives agree
(:func:`sklearn_l1_logistic`).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, HexoptError, NotConvergedError, SolverNotFoundError

NONZERO_TOL = 1e-6  # a weight counts as non-zero above this magnitude (interior-point residue)


@dataclass(frozen=True)
class L1Fit:
    """One L1-LR solution.

    Attributes:
        weights: ``[n]`` feature weights ``w``.
        intercept: Unpenalised intercept ``b``.
        lam: Regularisation weight ``λ``.
        objective: Objective value at the solution (the formula of the module docstring).
        status: Solver status: ``"optimal"``, or ``"optimal_inaccurate"`` when the solver stopped
            at reduced accuracy (typical when all weights are exactly zero).
        solver: Which solver produced it.
        solve_time: Wall time of the solve [s] (compilation included).
        compile_time: Part of it spent compiling the problem for the solver [s] (cvxpy only).

    """

    weights: NDArray[np.float64]
    intercept: float
    lam: float
    objective: float
    status: str
    solver: str
    solve_time: float
    compile_time: float = 0.0

    @property
    def n_nonzero(self) -> int:
        """Number of weights with ``|w_j| > 1e-6``."""
        return int(np.count_nonzero(np.abs(self.weights) > NONZERO_TOL))

    def decision(self, features: ArrayLike) -> NDArray[np.float64]:
        """``wᵀx + b`` for each row of ``features [N, n]``."""
        return np.asarray(features, dtype=float) @ self.weights + self.intercept

    def predict(self, features: ArrayLike) -> NDArray[np.int64]:
        """Labels ``sgn(wᵀx + b)`` (+1 good, −1 bad; 0 maps to +1)."""
        return np.where(self.decision(features) >= 0, 1, -1).astype(np.int64)

    def bad_probability(self, features: ArrayLike) -> NDArray[np.float64]:
        """Probability of "bad", ``1 / (1 + exp(wᵀx + b))``: the foothold cost in [0, 1]."""
        from scipy.special import expit

        return expit(-self.decision(features))


def check_training_data(features: ArrayLike, labels: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Validate ``X [N, n]`` (finite) and ``y [N]`` in {−1, +1} with both classes present.

    Raises:
        ConfigError: shapes disagree, values are not finite, labels are not ±1 or one class only.

    """
    x = np.asarray(features, dtype=np.float64)
    y = np.asarray(labels)
    if x.ndim != 2 or y.shape != (x.shape[0],):
        raise ConfigError(
            "features/labels", (x.shape, y.shape), "need X [N, n] and y [N] with the same N"
        )
    if not np.all(np.isfinite(x)):
        raise ConfigError("features", "NaN/inf", "training features must be finite")
    if not np.all(np.isin(y, (-1, 1))):
        raise ConfigError("labels", np.unique(y).tolist(), "labels must be −1 (bad) or +1 (good)")
    if np.unique(y).size < 2:
        raise ConfigError(
            "labels", np.unique(y).tolist(), "need both good and bad examples", hint="label more"
        )
    return x, y.astype(np.float64)


def l1_objective(
    weights: ArrayLike, intercept: float, x: ArrayLike, y: ArrayLike, lam: float
) -> float:
    """``Σ log(1 + exp(−y(wᵀx + b))) + λ‖w‖₁``, evaluated stably with ``logaddexp``."""
    w = np.asarray(weights, dtype=float)
    margins = np.asarray(y, dtype=float) * (np.asarray(x, dtype=float) @ w + intercept)
    return float(np.logaddexp(0.0, -margins).sum() + lam * np.abs(w).sum())


def _check_lam(lam: float) -> float:
    value = float(lam)
    if not np.isfinite(value) or value < 0:
        raise ConfigError("lam", lam, "λ must be a finite number ≥ 0")
    return value


class L1LogisticProblem:
    """The L1-LR problem on fixed data, compiled once; :meth:`solve` for any ``λ``.

    Args:
        features: ``[N, n]`` training features.
        labels: ``[N]`` labels in {−1, +1}.
        solver: cvxpy solver for the exponential cone (``"CLARABEL"`` or ``"SCS"``).

    Raises:
        ConfigError: invalid data (see :func:`check_training_data`).
        SolverNotFoundError: the cvxpy solver is not installed.

    """

    def __init__(self, features: ArrayLike, labels: ArrayLike, solver: str = "CLARABEL") -> None:
        import cvxpy as cp

        if solver not in cp.installed_solvers():
            raise SolverNotFoundError(solver, list(cp.installed_solvers()))
        self.x, self.y = check_training_data(features, labels)
        self.solver = solver
        n = self.x.shape[1]
        self._w = cp.Variable(n, name="w")
        self._b = cp.Variable(name="b")
        self._lam = cp.Parameter(nonneg=True, name="lam")
        margins = cp.multiply(self.y, self.x @ self._w + self._b)
        loss = cp.sum(cp.logistic(-margins))
        self.problem = cp.Problem(cp.Minimize(loss + self._lam * cp.norm1(self._w)))
        assert self.problem.is_dpp(), "the L1-LR problem must be DPP to reuse its compilation"

    def solve(self, lam: float) -> L1Fit:
        """Solve for ``λ = lam`` (re-using the compiled problem).

        Raises:
            NotConvergedError: the solver did not reach an optimal solution.

        """
        import cvxpy as cp

        self._lam.value = _check_lam(lam)
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # cvxpy warns about inaccurate solutions; the status below records it instead.
                warnings.simplefilter("ignore", UserWarning)
                self.problem.solve(solver=self.solver, warm_start=True)
        except cp.SolverError as exc:
            raise NotConvergedError(f"L1-LR with λ={lam}: {self.solver} failed: {exc}") from exc
        elapsed = time.perf_counter() - start
        status = str(self.problem.status)
        if (
            status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
            or self._w.value is None
            or self._b.value is None
        ):
            raise NotConvergedError(
                f"L1-LR with λ={lam}: solver {self.solver} ended with status {status!r}",
                hint="check the features for duplicates or scale, or try solver='SCS'",
            )
        w = np.asarray(self._w.value, dtype=float).copy()
        b = float(np.asarray(self._b.value).item())
        objective = l1_objective(w, b, self.x, self.y, self._lam.value)
        compile_time = float(self.problem.compilation_time or 0.0)
        return L1Fit(
            w, b, float(lam), objective, status, f"cvxpy/{self.solver}", elapsed, compile_time
        )

    def path(self, lams: ArrayLike) -> list[L1Fit]:
        """Solve for each ``λ`` in ``lams`` in turn (one compilation, warm starts)."""
        return [self.solve(lam) for lam in np.asarray(lams, dtype=float).ravel()]


def fit_l1_logistic(
    features: ArrayLike, labels: ArrayLike, lam: float, solver: str = "CLARABEL"
) -> L1Fit:
    """Fit L1-LR once; see :class:`L1LogisticProblem`."""
    return L1LogisticProblem(features, labels, solver).solve(lam)


def sklearn_l1_logistic(
    features: ArrayLike,
    labels: ArrayLike,
    lam: float,
    *,
    intercept_scaling: float = 100.0,
    tol: float = 1e-6,
    max_iter: int = 100_000,
) -> L1Fit:
    """Solve the same problem with scikit-learn's liblinear (``C = 1/λ``), as a reference.

    ``intercept_scaling`` makes liblinear's penalty on the intercept ``λ|b|/scaling`` negligible;
    100 brings the objectives within ~1e-5 relative of the unpenalised-intercept optimum.

    Raises:
        ConfigError: ``λ ≤ 0`` (liblinear needs a finite ``C``) or invalid data.
        NotConvergedError: liblinear stopped at ``max_iter``.

    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.linear_model import LogisticRegression

    x, y = check_training_data(features, labels)
    lam = _check_lam(lam)
    if lam <= 0:
        raise ConfigError("lam", lam, "liblinear needs λ > 0 (C = 1/λ)")
    model = LogisticRegression(
        C=1.0 / lam,
        l1_ratio=1.0,
        solver="liblinear",
        tol=tol,
        max_iter=max_iter,
        intercept_scaling=intercept_scaling,
        random_state=0,  # liblinear shuffles its coordinates: seeded, the fit is reproducible
    )
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        try:
            model.fit(x, y)
        except ConvergenceWarning as exc:
            raise NotConvergedError(f"liblinear L1-LR with λ={lam} did not converge") from exc
    elapsed = time.perf_counter() - start
    # scikit-learn orders classes [-1, +1]: its decision is positive for +1, like ours.
    if list(model.classes_) != [-1.0, 1.0]:
        raise HexoptError(f"unexpected class order {model.classes_} from scikit-learn")
    w = model.coef_[0].astype(float)
    b = float(model.intercept_[0])
    objective = l1_objective(w, b, x, y, lam)
    return L1Fit(w, b, lam, objective, "optimal", "sklearn/liblinear", elapsed)
