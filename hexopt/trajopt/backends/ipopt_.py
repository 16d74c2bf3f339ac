"""IPOPT (interior point, MUMPS): the default back-end; takes the structured derivatives."""

from __future__ import annotations

from typing import Any

from hexopt.trajopt.backends.backend import Backend, Capabilities
from hexopt.trajopt.options import MUMPS_ORDERINGS, MUMPS_SCALINGS, TrajoptOptions


class IpoptBackend(Backend):
    """IPOPT with the kernels' derivatives, exact / Gauss–Newton / limited-memory Hessian."""

    name = "ipopt"
    plugin = "ipopt"
    capabilities = Capabilities(
        custom_derivatives=True,
        iteration_callback=True,
        stagewise_hessian=False,
        variable_scaling=True,
    )

    def settings(self, nlp: Any, options: TrajoptOptions) -> dict[str, Any]:
        """IPOPT settings: tolerances, MUMPS and its ordering, the Hessian choice."""
        quasi_newton = options.hessian == "limited_memory"
        scaling, permuting_scaling = MUMPS_SCALINGS[options.linear_solver_scaling]
        return (nlp.derivatives or {}) | {
            "ipopt": {
                "hessian_approximation": "limited-memory" if quasi_newton else "exact",
                "print_level": options.print_level,
                "max_iter": options.max_iter,
                "tol": options.tolerance,
                "constr_viol_tol": options.constraint_tolerance,
                "linear_solver": options.linear_solver,
                "mumps_pivot_order": MUMPS_ORDERINGS[options.linear_solver_ordering],
                "mumps_scaling": scaling,
                "mumps_permuting_scaling": permuting_scaling,
                "mu_strategy": "adaptive",
                "sb": "yes",
            }
        }
