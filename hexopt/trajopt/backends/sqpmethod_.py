"""CasADi's ``sqpmethod`` (SQP, exact Hessian, regularised) with a QP solver of choice.

``qpoases`` (dense active set: slow at this size), ``osqp`` (first order: its inexact QP
solutions keep SQP from converging) or ``hpipm`` (structure-exploiting interior point, the
OCS2 route: given the stage structure like fatrop, and a stage-wise Hessian; CasADi's HPIPM
interface then accepts the Jacobian and Hessian blocks but wants a terminal stage without
controls, where this transcription's last knot has accelerations and forces, so its set-up
stops with "total.nnz() == nx_" failed: the interface lays HPIPM's variables out with
``nu[N] = 0`` whatever ``nu`` says, leaving the last knot's ``[a, f]`` without a place;
reordering the variables cannot help, since the last knot's dynamics rows use both its state
and those). sqpmethod
differentiates the NLP graph itself: its Hessian is the full symmetric one, where the structured
``hess_lag`` is an upper triangle.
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
        else:  # hpipm: the OCP stage structure (as for fatrop; its auto-detection fails here)
            n, nv = len(nlp.path_rows), nlp.nv
            qp |= {"N": n - 1, "nx": [2 * nv] * n, "nu": [nlp.stage_size - 2 * nv] * n,
                   "ng": list(nlp.path_rows)}  # fmt: skip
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
