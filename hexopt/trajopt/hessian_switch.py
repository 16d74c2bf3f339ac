"""The Hessian that is Gauss–Newton for the solver's first iterations, then exact.

``hessian = "gauss_newton_then_exact"`` (the default): the first ``gauss_newton_iterations``
evaluations of ``hess_lag`` (IPOPT evaluates it once per iteration) return the Gauss–Newton
Hessian ``2 σ JᵣᵀJᵣ`` of the cost residuals, every later one the exact Hessian of the
Lagrangian. Both are assembled from compiled kernels (:mod:`hexopt.trajopt.derivatives`); the
switch only counts and picks. It changes the steps, never the problem: the KKT conditions IPOPT
converges to, its tolerances and the verification are those of the exact Hessian, and the
last iterations are exact Newton steps.

Why: far from the solution the exact Hessian has directions of strong negative curvature (from
the integration rows of the base rotation, see tutorial 5), so IPOPT regularises it with a
``δ·I`` of 1 to 50 at first and lowers ``δ`` by only a factor 3 per iteration: a dozen
iterations of damped, gradient-like steps, each with about two factorisations of the KKT
matrix (the first, unregularised one has the wrong inertia). The Gauss–Newton Hessian is
positive semi-definite: its steps are not damped and take one factorisation. Alone it converges
only linearly near the solution (the bench walk stopped at 300 iterations); switching to the
exact Hessian there keeps the fast local convergence.

When the Gauss–Newton steps have not brought the iterate near feasibility by the switch
(IPOPT's primal infeasibility ``inf_pr``, which includes its slacks of the inequality rows,
above ``gauss_newton_violation`` after ``gauss_newton_iterations`` iterations: on stepping
stones and gaps the steps that ignore the constraints' curvature wander), continuing from
there with the exact Hessian took 2–3.5 times the iterations of the exact Hessian alone. The
solver is then stopped and the solve starts again from the initial guess with the exact
Hessian throughout (:func:`hexopt.trajopt.solvers.run_solver`): at most
``gauss_newton_iterations`` cheap iterations lost. Measured over the shipped problems and
terrains outside them by ``hexopt bench problems --baseline hessian=exact``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca

NAMES_IN = ("x", "p", "lam_f", "lam_g")


class SwitchedHessian(ca.Callback):
    """``hess_lag`` that evaluates ``gauss_newton`` for the first calls, then ``exact``.

    Args:
        gauss_newton: ``(x, p, lam_f, lam_g) -> triu H``, the Gauss–Newton Hessian.
        exact: The same signature, the exact Hessian of the Lagrangian.
        gauss_newton_calls: Evaluations that take ``gauss_newton`` after each :meth:`reset`.
        violation: The largest primal infeasibility at the switch that lets the solve go on
            with the exact Hessian (:meth:`stop_after_iteration`).

    Attributes:
        solver_stats: The solver's ``stats`` method, set once the solver exists
            (:func:`hexopt.trajopt.solvers.make_solver`): IPOPT's per-iteration statistics
            so far, read at the switch.

    The output has the union of the two sparsities (the exact one holds the other: the cost's
    residual Jacobian products are part of the Lagrangian's Hessian). CasADi keeps no reference
    to this Python object: whoever holds the solver must hold it
    (:attr:`hexopt.trajopt.transcription.WalkingNLP.hessian_switch`).
    """

    def __init__(
        self,
        gauss_newton: ca.Function,
        exact: ca.Function,
        gauss_newton_calls: int,
        violation: float,
    ) -> None:
        ca.Callback.__init__(self)
        self.gauss_newton, self.exact = gauss_newton, exact
        self.gauss_newton_calls = gauss_newton_calls
        self.violation = violation
        self.solver_stats: Callable[[], dict[str, Any]] | None = None
        self.calls = 0
        self.exact_only = False
        self.restart_requested = False
        self.violation_at_switch: float | None = None
        self.sparsity = exact.sparsity_out(0) + gauss_newton.sparsity_out(0)
        self.construct("hexopt_switched_hess_l", {})

    def reset(self, *, exact_only: bool = False) -> None:
        """Start a solve: Gauss–Newton first, or (``exact_only``, the restart) exact throughout.

        A restart keeps :attr:`violation_at_switch` of the solve it replaces; a new solve clears
        it (a solve that converges before the switch has none).
        """
        self.calls = 0
        self.exact_only = exact_only
        self.restart_requested = False
        if not exact_only:
            self.violation_at_switch = None

    @property
    def exact_now(self) -> bool:
        """Whether the next evaluation takes the exact Hessian."""
        return self.exact_only or self.calls >= self.gauss_newton_calls

    def stop_after_iteration(self, iteration: int) -> bool:
        """Called after every iteration: True asks the solver to stop.

        At the iteration where the exact Hessian takes over, IPOPT's primal infeasibility
        must be at most :attr:`violation`; otherwise :attr:`restart_requested` is set.
        """
        if self.exact_only or iteration != self.gauss_newton_calls or self.solver_stats is None:
            return False
        inf_pr = self.solver_stats().get("iterations", {}).get("inf_pr", [])
        if not inf_pr:
            return False
        self.violation_at_switch = float(inf_pr[-1])
        self.restart_requested = self.violation_at_switch > self.violation
        return self.restart_requested

    def get_n_in(self) -> int:  # noqa: D102 - CasADi's Callback interface
        return len(NAMES_IN)

    def get_n_out(self) -> int:  # noqa: D102
        return 1

    def get_name_in(self, i: int) -> str:  # noqa: D102
        return NAMES_IN[i]

    def get_name_out(self, i: int) -> str:  # noqa: D102
        return "triu_hess_gamma_x_x"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:  # noqa: D102
        return self.exact.sparsity_in(i)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:  # noqa: D102
        return self.sparsity

    def eval(self, args: list[Any]) -> list[Any]:  # noqa: D102
        fn = self.exact if self.exact_now else self.gauss_newton
        self.calls += 1
        return [ca.project(fn(*args), self.sparsity)]


def switched_hessian_function(switch: SwitchedHessian) -> ca.Function:
    """The ``hess_lag`` Function nlpsol takes (named inputs and output), calling ``switch``.

    The Function holds ``switch`` (attribute ``hexopt_switch``): CasADi does not, and a call
    into a collected callback fails.
    """
    symbols = [ca.MX.sym(name, switch.get_sparsity_in(i)) for i, name in enumerate(NAMES_IN)]
    fn = ca.Function(
        "nlp_hess_l", symbols, [switch(*symbols)], list(NAMES_IN), ["triu_hess_gamma_x_x"]
    )
    setattr(fn, "hexopt_switch", switch)
    return fn
