"""NLP solver back-ends behind one small adapter returning one result type.

``ipopt`` (default; exact Hessian, MUMPS), ``fatrop`` (structure-exploiting interior point;
stage structure detected from the stage-wise variable and constraint order) and
``sqpmethod`` (CasADi's SQP with ``qpoases`` or ``osqp`` as QP solver). A back-end whose
plugin is missing raises :class:`~hexopt.errors.SolverNotFoundError` naming the available ones.

Known behaviour on the walking NLP (measured, see ``tests/benchmarks/bench_trajopt.py``): IPOPT
gets the structured derivatives of :mod:`hexopt.trajopt.derivatives` (compiled kernels by
default, the ``hessian`` option choosing exact, Gauss–Newton or limited-memory second
derivatives; its values f and g come from the SX graph) and converges; fatrop
gets CasADi's own derivatives (it accepts no custom ``hess_lag``), a manual stage structure
(``nx = 2 nv``, ``nu = nv + 3 nf`` per knot) and no force-rate cost (it couples two stages);
sqpmethod runs on the same problem but qpOASES is slow at this size (dense active-set) and the
OSQP variant does not converge (the regularised QPs are solved too inexactly); both report
their status, never a false success.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import SolverNotFoundError
from hexopt.trajopt.options import MUMPS_ORDERINGS, SOLVERS, TrajoptOptions
from hexopt.trajopt.progress import iteration_callback
from hexopt.trajopt.transcription import WalkingNLP

SUCCESS_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level", "SUCCESS", "Success"}


@dataclass(frozen=True)
class SolverOutput:
    """What one solver run returned.

    Attributes:
        solver: Back-end name (``"sqpmethod/osqp"`` for SQP).
        status: The back-end's return status.
        success: The back-end's own success flag.
        iterations: Iterations taken.
        w: Final decision vector.
        objective: Final cost.
        setup_time: Time to create the solver [s] (CasADi code generation, expansion).
        solve_time: Wall time of the solve [s].
        stats: The back-end's statistics (JSON-ready subset).

    """

    solver: str
    status: str
    success: bool
    iterations: int
    w: NDArray[np.float64]
    objective: float
    setup_time: float
    solve_time: float
    stats: dict[str, Any] = field(default_factory=dict)


def available_solvers() -> list[str]:
    """List the NLP back-ends (and SQP QP solvers) whose CasADi plugins load here."""
    found = [name for name in SOLVERS if ca.has_nlpsol(name)]
    if "sqpmethod" in found:
        found += [f"sqpmethod/{qp}" for qp in ("qpoases", "osqp") if ca.has_conic(qp)]
    return found


def _plugin_options(nlp: WalkingNLP, options: TrajoptOptions) -> tuple[str, dict[str, Any]]:
    common: dict[str, Any] = {"expand": options.expand, "print_time": False}
    if options.solver == "ipopt":
        custom = nlp.derivatives or {}
        quasi_newton = options.hessian == "limited_memory"
        return "ipopt", common | custom | {
            "ipopt": {
                "hessian_approximation": "limited-memory" if quasi_newton else "exact",
                "print_level": options.print_level,
                "max_iter": options.max_iter,
                "tol": options.tolerance,
                "constr_viol_tol": options.constraint_tolerance,
                "linear_solver": options.linear_solver,
                "mumps_pivot_order": MUMPS_ORDERINGS[options.linear_solver_ordering],
                "mu_strategy": "adaptive",
                "sb": "yes",
            }
        }
    if options.solver == "fatrop":
        n = len(nlp.path_rows)
        nv = nlp.nv
        return "fatrop", common | {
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
    qp_options: dict[str, Any] = {"error_on_fail": False}
    if options.qp_solver == "qpoases":
        qp_options |= {"printLevel": "none", "sparse": True}
    else:
        qp_options |= {
            "osqp": {
                "verbose": False,
                "eps_abs": 1e-7,
                "eps_rel": 1e-7,
                "max_iter": 50000,
                "polishing": True,
                "adaptive_rho": True,
            },
            "warm_start_primal": True,
        }
    return "sqpmethod", common | {
        "qpsol": options.qp_solver,
        "qpsol_options": qp_options,
        "max_iter": options.max_iter,
        "tol_pr": options.constraint_tolerance,
        "tol_du": options.tolerance,
        "convexify_strategy": "regularize",
        "print_header": options.print_level > 0,
        "print_iteration": options.print_level > 0,
        "print_status": options.print_level > 0,
        "error_on_fail": False,
    }


def make_solver(
    nlp: WalkingNLP,
    options: TrajoptOptions,
    on_iteration: Callable[[int], None] | None = None,
) -> tuple[ca.Function, float]:
    """Create the CasADi solver for ``nlp``; returns it and the setup time [s].

    ``on_iteration(k)``, if given, is called after every iteration of IPOPT or sqpmethod (fatrop
    has no such hook).

    Raises:
        SolverNotFoundError: the back-end (or the QP solver of sqpmethod) is not available.

    """
    plugin, plugin_options = _plugin_options(nlp, options)
    if not ca.has_nlpsol(plugin) or (plugin == "sqpmethod" and not ca.has_conic(options.qp_solver)):
        raise SolverNotFoundError(
            plugin if plugin != "sqpmethod" else f"sqpmethod/{options.qp_solver}",
            available_solvers(),
        )
    callback = None
    if on_iteration is not None and plugin != "fatrop":
        callback = iteration_callback(nlp.w0.size, nlp.lbg.size, on_iteration)
        plugin_options = plugin_options | {"iteration_callback": callback}
    problem = nlp.nlp
    start = time.perf_counter()
    solver = ca.nlpsol("walking_nlp", plugin, problem, plugin_options)
    setattr(solver, "hexopt_iteration_callback", callback)  # CasADi keeps no Python reference
    return solver, time.perf_counter() - start


def run_solver(
    solver: ca.Function, nlp: WalkingNLP, options: TrajoptOptions, setup_time: float = 0.0
) -> SolverOutput:
    """Solve ``nlp`` from its initial guess with a solver made by :func:`make_solver`."""
    start = time.perf_counter()
    try:
        sol = solver(x0=nlp.w0, lbx=nlp.lbw, ubx=nlp.ubw, lbg=nlp.lbg, ubg=nlp.ubg)
        w = np.asarray(sol["x"]).ravel()
        objective = float(sol["f"])
    except RuntimeError as error:  # a back-end that throws instead of returning a status
        w = np.full(nlp.w0.shape, np.nan)
        objective = float("nan")
        status_error = str(error).splitlines()[0]
    else:
        status_error = ""
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    status = status_error or str(stats.get("return_status", "unknown"))
    success = bool(stats.get("success", False)) and not status_error
    if status.lstrip("-").isdigit():  # fatrop reports a bare return code
        status = f"{'Success' if success else 'Failure'} (return code {status})"
    iterations = int(stats.get("iter_count", -1))
    name = options.solver if options.solver != "sqpmethod" else f"sqpmethod/{options.qp_solver}"
    keep = {k: v for k, v in stats.items() if isinstance(v, (bool, int, float, str))}
    return SolverOutput(name, status, success, iterations, w, objective, setup_time, elapsed, keep)
