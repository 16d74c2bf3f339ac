"""fatrop (structure-exploiting interior point for optimal control) with a manual stage layout.

The stage of knot ``k`` has state ``[δ_k, v_k]`` (``2 nv``) and control ``[a_k, f_k]``; its
rows are ordered ``[gap_k, path_k]`` by the transcription. fatrop differentiates the NLP graph
itself (CasADi AD): CasADi 3.8's fatrop interface rejects ``grad_f``/``jac_g``/``hess_lag``
("Unknown option: grad_f"), although its init would use functions of those names; so the
compiled kernels do not reach it. It needs a stage-wise Hessian, and works on the unscaled
variables (its gap rows must keep the identity on the next state).

Where it stops (measured; machine shared, 2 cores). The layout passes CasADi's structure check
(gap rows ``[I]`` on the next state, no path row reaching another stage), and every stage's
equality rows (path equalities plus the variables fixed by equal bounds, which the interface
turns into equalities) have full rank; but many of them involve the state only — rank in the
controls 15 of 24–57 equality rows per stage, 30 of 72 at the last knot (rest: ``v = a = 0``,
stance feet fixed) — and the dynamics pass only ``a`` on to the next state (forces do not), so
fatrop's Riccati recursion must push those rows back through ``a``, stage after stage.

* 8-step bench (``hexopt bench trajopt --solvers fatrop``, 33 knots, ``nx = 48``,
  ``nu = 78``): no result within 240 s; the log stops after iteration 0. gdb: fatrop 1.1.8 is
  inside one ``IpSearchDirImpl::compute_search_dir`` of iteration 1, calling
  ``AugSystemSolver::solve`` (the stage-wise factorisation; its LUs are small, 108 × 127 of
  which 78 pivots in the controls) about 2000 times in 15 s: the linear solver keeps reporting
  the system indefinite or not of full rank, and that loop has no limit on the
  regularisation (IPOPT stops at ``delta_w_max``). ``delta_c_stripe = 1`` (vs 1e-2) does not
  end it. ``max_iter`` cannot stop it either: the run must be killed (the bench does).
* 2-step flat walk, 4 knot intervals a phase (9 knots), from the initial guess: regularisation
  ``lg(rg)`` 2.0 at iteration 1, 11.3 by iteration 36, tiny steps, then restoration.
* Same NLP started at IPOPT's optimum (IPOPT: 30 iterations): fatrop runs normally
  (``lg(rg)`` down to −4.5, primal infeasibility 1.6e-6 after 21 iterations, the barrier at
  ``mu_init = 0.1`` moving it off the optimum meanwhile): the stage layout is right; what fails
  is the start, where the Hessian is far from convex on the controls left free by the pushed
  rows, which fatrop cannot scale (IPOPT works on scaled variables).
* A one-step walk converges (``tests/test_trajopt.py``).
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
