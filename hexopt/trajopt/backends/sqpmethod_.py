"""CasADi's ``sqpmethod`` (SQP, exact Hessian, regularised) with a QP solver of choice.

``qpoases`` (dense active set: slow at this size), ``osqp`` (first order: its inexact QP
solutions keep SQP from converging) or ``hpipm`` (structure-exploiting interior point, the
OCS2 route). sqpmethod differentiates the NLP graph itself: its Hessian is the full symmetric
one, where the structured ``hess_lag`` is an upper triangle.

HPIPM gets the stage structure like fatrop, and a stage-wise Hessian. CasADi's HPIPM interface
lays HPIPM's variables out with ``nu[N] = 0`` whatever ``nu`` says (a terminal stage without
controls), where this transcription's last knot has accelerations and forces. The layout given
here is therefore one stage longer than the knots: stage ``k < n`` is knot ``k`` (state
``[δ, v]``, controls ``[a, f, g]``, the last knot's dynamics rows among its path rows), and a
terminal stage ``n`` with ``nx = nu = ng = 0`` that no gap row reaches. The NLP is unchanged
(IPOPT and fatrop see the same one).

Where it stops (measured; machine shared, 2 cores): started at IPOPT's optimum of the one-step
walk it stays there (primal infeasibility 1e-16, the point moved by 2e-5 in 20 iterations):
HPIPM gets the right blocks. From the initial guess it does not converge: on the 8-step bench
(``hexopt bench trajopt --solvers sqpmethod/hpipm``, 33 knots) 30 SQP iterations in 165 s
(92 s CPU, of which 4 s in the NLP functions) end at the iteration limit, the trajectory failing
verification; on the one-step walk the primal infeasibility stalls at 1.0e-5 with the dual
infeasibility at 1e11–1e13 and the line search failing. HPIPM's QPs are not solved there:
CasADi's interface passes the path equalities as two-sided inequalities ``lg = ug`` and every
variable as a box (infinite bounds replaced by 1e8), without HPIPM's equality mask. On the QP
of the one-step walk at the guess (cost Hessian + 1e-6 I, the linearised constraints) HPIPM
stops at its iteration limit (status 1 after 100 iterations, rows still violated by 0.55;
``mu0 = 1e3`` reaches a feasible point, still at the limit), where OSQP gets within 3e-5 of
feasibility (so the QP is not infeasible). sqpmethod's ``elastic_mode`` adds slack variables
that break the stage layout (CasADi: "sum(nx)+sum(nu) = must equal total size of variables
(2292)").
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hexopt.trajopt.backends.backend import Backend, Capabilities
from hexopt.trajopt.options import TrajoptOptions


class SqpmethodBackend(Backend):
    """sqpmethod with ``options.qp_solver``."""

    name = "sqpmethod"
    plugin = "sqpmethod"
    capabilities = Capabilities(
        custom_derivatives=False, iteration_callback=True, stagewise_hessian=False
    )

    def capabilities_for(self, options: TrajoptOptions) -> Capabilities:
        """HPIPM's Riccati recursion needs a stage-wise Hessian."""
        if options.qp_solver == "hpipm":
            return replace(self.capabilities, stagewise_hessian=True)
        return self.capabilities

    def display_name(self, options: TrajoptOptions) -> str:
        """``sqpmethod/<qp solver>``."""
        return f"sqpmethod/{options.qp_solver}"

    def available(self, options: TrajoptOptions) -> bool:
        """Sqpmethod and the QP solver both load."""
        import casadi as ca

        return bool(ca.has_nlpsol(self.plugin) and ca.has_conic(options.qp_solver))

    def settings(self, nlp: Any, options: TrajoptOptions) -> dict[str, Any]:
        """SQP tolerances and the QP solver's settings."""
        qp: dict[str, Any] = {"error_on_fail": False}
        if options.qp_solver == "qpoases":
            qp |= {"printLevel": "none", "sparse": True}
        elif options.qp_solver == "osqp":
            qp |= {
                "osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 50000,
                         "polishing": True, "adaptive_rho": True},
                "warm_start_primal": True,
            }  # fmt: skip
        else:  # hpipm: the knots' stage structure and an empty terminal stage (see above)
            qp |= hpipm_structure(nlp)
        return {
            "qpsol": options.qp_solver,
            "qpsol_options": qp,
            "max_iter": options.max_iter,
            "tol_pr": options.constraint_tolerance,
            "tol_du": options.tolerance,
            "convexify_strategy": "regularize",
            "print_header": options.print_level > 0,
            "print_iteration": options.print_level > 0,
            "print_status": options.print_level > 0,
            "error_on_fail": False,
        }


def hpipm_structure(nlp: Any) -> dict[str, Any]:
    """``N``, ``nx``, ``nu``, ``ng`` of the knots plus an empty terminal stage.

    Knot ``k`` is stage ``k`` (``nx = 2 nv``, ``nu = stage_size - 2 nv``, ``ng`` its path
    rows); stage ``n`` has no variables and no rows, so the last knot keeps its controls.
    """
    n, nv = len(nlp.path_rows), nlp.nv
    return {
        "N": n,
        "nx": [2 * nv] * n + [0],
        "nu": [nlp.stage_size - 2 * nv] * n + [0],
        "ng": [*nlp.path_rows, 0],
    }
