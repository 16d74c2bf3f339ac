"""fatrop (structure-exploiting interior point for optimal control) with a manual stage layout.

The stage of knot ``k`` has state ``[δ_k, v_k]`` (``2 nv``) and control ``[a_k, f_k]``; its
rows are ordered ``[gap_k, path_k]`` by the transcription. fatrop differentiates the NLP graph
itself (CasADi AD): CasADi 3.8's fatrop interface rejects ``grad_f``/``jac_g``/``hess_lag``
("Unknown option: grad_f"), although its init would use functions of those names; so the
compiled kernels do not reach it. It needs a stage-wise Hessian, and works on the unscaled
variables (its gap rows must keep the identity on the next state).

With stance positions as equalities (``stance_position_tolerance = 0``) it does not converge.
Those rows involve a knot's state only — rank in the controls 15 of 24–57 equality rows per
stage, 30 of 72 at the last knot — and the dynamics pass only ``a`` on to the next state
(forces do not), so fatrop's Riccati recursion must push them back through ``a``, stage after
stage (measured; machine shared, 2 cores):

* 8-step bench (33 knots, ``nx = 48``, ``nu = 78``): no result within 240 s; the log stops
  after iteration 0. gdb: fatrop 1.1.8 is inside one ``IpSearchDirImpl::compute_search_dir``
  of iteration 1, calling ``AugSystemSolver::solve`` (the stage-wise factorisation; its LUs
  are small, 108 × 127 with 78 pivots in the controls) about 2000 times in 15 s: the linear
  solver keeps reporting the system indefinite or rank deficient, and that loop has no limit
  on the regularisation (IPOPT stops at ``delta_w_max``); ``max_iter`` cannot stop it, and
  neither ``delta_c_stripe = 1`` nor dropping ``rest_at_ends`` ends it.
* 2-step flat walk, 4 knot intervals a phase (9 knots): regularisation ``lg(rg)`` 2.0 at
  iteration 1, 11.3 by iteration 36, then restoration; started at IPOPT's optimum it runs
  normally (``lg(rg)`` down to −4.5).

So fatrop gets the stance positions as a band of ±``STANCE_BAND`` about the footholds
(:attr:`Capabilities.stance_band`; inequality rows go to its barrier, not its recursion): the
2-step walk (4 knot intervals a phase) then converges in 75 iterations (9.6 s) and verifies,
the 8-step bench in 92 iterations (39 s of solve) and verifies, and 12 of the 13 shipped
problems converge and verify (``docs/solver-comparison.md``). Not every walk: the same 2-step
walk with the default 6 knot intervals a phase (tutorial 5) stops at 301 iterations and fails
``stance_foot_velocity``. IPOPT keeps the equalities (the option's default).

It also needs two dynamics samples per interval (:attr:`Capabilities.min_dynamics_samples`):
with one (the default since the sample at Δt/2 was dropped for IPOPT), the one-step flat walk
(4 knot intervals a phase) stops at 301 iterations without converging (6.3 s), with two it
converges in 50 (1.5 s) — measured on main, 2026-12-15; why the end-of-interval sample alone
upsets fatrop was not found.
"""

from __future__ import annotations

from typing import Any

from hexopt.trajopt.backends.backend import Backend, Capabilities
from hexopt.trajopt.options import TrajoptOptions

#: Stance feet within ±0.1 mm of their footholds [m]: inequality rows, which fatrop takes.
STANCE_BAND = 1e-4


class FatropBackend(Backend):
    """fatrop on the stage structure ``nx = 2 nv``, ``nu = nv + 3 nf`` per knot."""

    name = "fatrop"
    plugin = "fatrop"
    capabilities = Capabilities(
        custom_derivatives=False,
        iteration_callback=False,
        stagewise_hessian=True,
        stance_band=STANCE_BAND,
        min_dynamics_samples=2,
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
