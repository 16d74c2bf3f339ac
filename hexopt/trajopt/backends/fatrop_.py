"""fatrop (structure-exploiting interior point for optimal control) with a manual stage layout.

The stage of knot ``k`` has state ``[δ_k, v_k]`` (``2 nv``) and control ``[a_k, f_k]``; its
rows are ordered ``[gap_k, path_k]`` by the transcription. fatrop differentiates the NLP graph
itself (CasADi AD): CasADi 3.8's fatrop interface rejects ``grad_f``/``jac_g``/``hess_lag``
("Unknown option: grad_f"), although its init would use functions of those names; so the
compiled kernels do not reach it. It needs a stage-wise Hessian, and works on the unscaled
variables (its gap rows must keep the identity on the next state).

Where it stops (measured on the 2-step walk, 9 knots): the layout passes CasADi's structure
check (gap rows ``[I]`` on the next state, no path row reaching another stage), and every
stage's equality rows (path equalities plus the variables fixed by equal bounds, which the
interface turns into equalities) have full rank; but many of them involve the state only —
rank in the controls 15 of 24–57 equality rows per stage, 30 of 72 at the last knot (rest:
``v = a = 0``, stance feet fixed) and 15 of 57 at the first — so fatrop must push them back
through the dynamics, stage after stage. Its first iteration then did not return within
minutes, the stack inside ``fatrop_lu_fact_transposed`` of ``AugSystemSolver::solve`` (the
stage-wise elimination of those rows). A one-step walk converges (``tests/test_trajopt.py``).
"""

from __future__ import annotations

from typing import Any

from hexopt.trajopt.backends.backend import Backend, Capabilities
from hexopt.trajopt.options import TrajoptOptions


class FatropBackend(Backend):
    """fatrop on the stage structure ``nx = 2 nv``, ``nu = nv + 3 nf`` per knot."""

    name = "fatrop"
    plugin = "fatrop"
    capabilities = Capabilities(
        custom_derivatives=False, iteration_callback=False, stagewise_hessian=True
    )

    def settings(self, nlp: Any, options: TrajoptOptions) -> dict[str, Any]:
        """The manual structure and fatrop's own tolerances."""
        n = len(nlp.path_rows)
        nv = nlp.nv
        return {
            "structure_detection": "manual",
            "N": n - 1,
            "nx": [2 * nv] * n,
            "nu": [nlp.stage_size - 2 * nv] * n,
            "ng": list(nlp.path_rows),
            "equality": nlp.equality,
            "debug": False,
            "fatrop": {
                "print_level": options.print_level,
                "max_iter": options.max_iter,
                "tol": options.tolerance,
                "mu_init": 1e-1,
            },
        }
