"""Make and run an NLP solver: one entry for every back-end, returning one result type.

The back-ends live one per module in :mod:`hexopt.trajopt.backends` (``ipopt``, the default;
``fatrop``; ``sqpmethod`` with a QP solver) and declare their capabilities; nothing here or in
the transcription tests a solver's name. A back-end whose plugin is missing raises
:class:`~hexopt.errors.SolverNotFoundError` naming the available ones.

Known behaviour on the walking NLP (measured, see ``tests/benchmarks/bench_trajopt.py``): IPOPT
gets the structured derivatives of :mod:`hexopt.trajopt.derivatives` (compiled kernels by
default, the ``hessian`` option choosing exact, Gauss–Newton or limited-memory second
derivatives; its values f and g come from the SX graph), works on scaled variables
(:mod:`hexopt.trajopt.scaling`) and converges; fatrop
gets CasADi's own derivatives (it accepts no custom ``hess_lag``), a manual stage structure
(``nx = 2 nv``, ``nu`` the rest of a knot), no force-rate cost (it couples two stages) and the
stance positions as a ±0.1 mm band (it cannot take equality rows on the state alone), and
converges; sqpmethod runs on the same problem but qpOASES is slow at this size (dense
active-set), the OSQP variant does not converge (the regularised QPs are solved too inexactly)
and HPIPM, given the stage structure, does not solve its QPs from the initial guess; all report
their status, never a false success.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import resource
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import HexoptError, SolverNotFoundError
from hexopt.interrupt import deferred_interrupt, interrupt_requested
from hexopt.trajopt.backends import BACKENDS, backend_for
from hexopt.trajopt.blas import set_solver_blas_threads
from hexopt.trajopt.options import QP_SOLVERS, SOLVERS, TrajoptOptions
from hexopt.trajopt.progress import iteration_callback
from hexopt.trajopt.scaling import scale_vector, scaled_nlp
from hexopt.trajopt.transcription import WalkingNLP


class SolverSetupError(HexoptError):
    """A back-end loads but cannot be set up for this NLP (e.g. a structure it cannot handle)."""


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
        solve_cpu_time: CPU time of the solve [s], user + system, of this process and of the
            child process a back-end without iteration callback solves in.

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
    solve_cpu_time: float = float("nan")


def available_solvers() -> list[str]:
    """List the NLP back-ends (and SQP QP solvers) whose CasADi plugins load here."""
    found = [name for name in SOLVERS if ca.has_nlpsol(BACKENDS[name].plugin)]
    if "sqpmethod" in found:
        found += [f"sqpmethod/{qp}" for qp in QP_SOLVERS if ca.has_conic(qp)]
    return found


def make_solver(
    nlp: WalkingNLP,
    options: TrajoptOptions,
    on_iteration: Callable[[int], None] | None = None,
) -> tuple[ca.Function, float]:
    """Create the CasADi solver for ``nlp``; returns it and the setup time [s].

    ``on_iteration(k)``, if given, is called after every iteration by back-ends that declare
    an iteration callback (IPOPT, sqpmethod; not fatrop). With ``variable_scaling`` (and a
    back-end that declares it) the solver works on ``w / scale``
    (:mod:`hexopt.trajopt.scaling`); :func:`run_solver` translates.

    Raises:
        SolverNotFoundError: the back-end (or the QP solver of sqpmethod) is not available.
        SolverSetupError: the back-end refuses the NLP's structure (CasADi's message).

    """
    backend = backend_for(options)
    if not backend.available(options):
        raise SolverNotFoundError(backend.display_name(options), available_solvers())
    capabilities = backend.capabilities_for(options)
    scale = _variable_scale(nlp, options, capabilities.variable_scaling)
    if scale is not None:
        nlp = scaled_nlp(nlp, scale)
    settings: dict[str, Any] = {"expand": expands_graph(nlp, options), "print_time": False}
    settings |= backend.settings(nlp, options)
    callback = None
    # the Hessian switch serves back-ends given hexopt's Hessian (IPOPT)
    switch = nlp.hessian_switch if capabilities.custom_derivatives else None
    if capabilities.iteration_callback:
        # also without on_iteration: the callback is how Ctrl-C stops a solve
        stop = None if switch is None else switch.stop_after_iteration
        callback = iteration_callback(nlp.w0.size, nlp.lbg.size, on_iteration or _no_progress, stop)
        settings |= {"iteration_callback": callback}
    start = time.perf_counter()
    try:
        solver = ca.nlpsol("walking_nlp", backend.plugin, nlp.nlp, settings)
    except RuntimeError as error:  # the back-end refuses this NLP's structure
        lines = [line for line in str(error).splitlines() if line.strip()]
        reason = next((line for line in lines if "Assertion" in line), lines[-1])
        raise SolverSetupError(
            f"{backend.display_name(options)} cannot take this NLP: {reason[:300]}",
            hint=f"use another solver (available: {', '.join(available_solvers())})",
        ) from error
    setattr(solver, "hexopt_iteration_callback", callback)  # CasADi keeps no Python reference
    setattr(solver, "hexopt_hessian_switch", switch)  # nor to this one
    if switch is not None:
        switch.solver_stats = solver.stats  # IPOPT's inf_pr, read at the switch
    setattr(solver, "hexopt_name", backend.display_name(options))
    setattr(solver, "hexopt_scale", scale)  # the solver's variables are w / scale
    return solver, time.perf_counter() - start


def expands_graph(nlp: WalkingNLP, options: TrajoptOptions) -> bool:
    """Whether the solver gets the NLP's MX graph expanded into SX (the ``expand`` option).

    Only for back-ends that differentiate the graph: one given the structured derivatives
    (IPOPT) evaluates just ``f`` and ``g`` from it, where expanding every knot's rigid-body
    dynamics into one SX graph buys nothing and costs most of the solver's set-up.
    """
    custom = backend_for(options).capabilities_for(options).custom_derivatives
    return options.expand and not (custom and nlp.derivatives is not None)


def _variable_scale(
    nlp: WalkingNLP, options: TrajoptOptions, supported: bool
) -> NDArray[np.float64] | None:
    """The divisors of the solver's variables, or None for no scaling.

    None when not asked, not supported by the back-end, or for an NLP that is not the knot
    layout (such as the elastic one of the diagnosis).
    """
    knots = len(nlp.path_rows)
    layout = knots > 0 and nlp.nv > 0 and knots * nlp.stage_size == nlp.w0.size
    if not (options.variable_scaling and supported and layout):
        return None
    return scale_vector(options.variable_scales, nlp.nv, nlp.stage_size, knots)


def _no_progress(iteration: int) -> None:
    """An ``on_iteration`` that shows nothing."""


def run_solver(
    solver: ca.Function, nlp: WalkingNLP, options: TrajoptOptions, setup_time: float = 0.0
) -> SolverOutput:
    """Solve ``nlp`` from its initial guess with a solver made by :func:`make_solver`.

    Raises:
        KeyboardInterrupt: Ctrl-C was pressed during the solve; the solver stopped after its
            current iteration (:mod:`hexopt.interrupt`) and nothing of the run is returned.

    """
    set_solver_blas_threads(options.linear_solver_threads)
    switch = getattr(solver, "hexopt_hessian_switch", None)  # set by make_solver (IPOPT only)
    if switch is not None:
        switch.reset()  # the first iterations of every solve are Gauss–Newton ones
    scale = getattr(solver, "hexopt_scale", None)
    s = np.ones(nlp.w0.size) if scale is None else scale
    args = {"x0": nlp.w0 / s, "lbx": nlp.lbw / s, "ubx": nlp.ubw / s, "lbg": nlp.lbg,
            "ubg": nlp.ubg}  # fmt: skip
    backend = backend_for(options)
    # a back-end that never calls back cannot be asked to stop: it runs in a child process
    stoppable = backend.capabilities_for(options).iteration_callback
    solve = _solve_here if stoppable or not _can_fork() else _solve_in_child
    start, cpu_start = time.perf_counter(), _cpu_time()
    restarted_after = 0
    with deferred_interrupt():
        x, objective, stats, status_error = solve(solver, args)
        if switch is not None and switch.restart_requested and not interrupt_requested():
            # the Gauss–Newton iterations left the rows far from feasible: start again from
            # the guess with the exact Hessian throughout (hexopt.trajopt.hessian_switch)
            restarted_after = int(stats.get("iter_count", 0))
            switch.reset(exact_only=True)
            x, objective, stats, status_error = solve(solver, args)
    elapsed, cpu = time.perf_counter() - start, _cpu_time() - cpu_start
    w = np.full(nlp.w0.shape, np.nan) if x is None else x * s
    status = status_error or str(stats.get("return_status", "unknown"))
    success = bool(stats.get("success", False)) and not status_error
    if status.lstrip("-").isdigit():  # fatrop reports a bare return code
        status = f"{'Success' if success else 'Failure'} (return code {status})"
    iterations = int(stats.get("iter_count", -1))
    if switch is not None:
        stats = dict(stats) | {
            "gauss_newton_violation_at_switch": switch.violation_at_switch,
            "gauss_newton_restarted_after": restarted_after,
        }
        iterations += restarted_after
    return SolverOutput(backend.display_name(options), status, success, iterations, w,
                        objective, setup_time, elapsed, _plain(stats), cpu)  # fmt: skip


def _cpu_of(who: int) -> float:
    """User + system CPU time [s] of ``resource.RUSAGE_SELF`` or ``RUSAGE_CHILDREN``."""
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def _cpu_time() -> float:
    """CPU time of this process and its waited-for children [s]."""
    return _cpu_of(resource.RUSAGE_SELF) + _cpu_of(resource.RUSAGE_CHILDREN)


#: ``(x or None, objective, stats, error)`` of one solve; ``error`` is "" unless it threw.
Solved = tuple[NDArray[np.float64] | None, float, dict[str, Any], str]


def _plain(stats: dict[str, Any]) -> dict[str, Any]:
    """The JSON-ready part of a solver's statistics."""
    return {k: v for k, v in stats.items() if isinstance(v, (bool, int, float, str))}


def _solve_here(solver: ca.Function, args: dict[str, Any]) -> Solved:
    """Solve in this process (a back-end that throws instead of returning a status: error)."""
    try:
        sol = solver(**args)
    except RuntimeError as error:
        return None, float("nan"), solver.stats(), str(error).splitlines()[0]
    return np.asarray(sol["x"]).ravel(), float(sol["f"]), solver.stats(), ""


def _can_fork() -> bool:
    return "fork" in multiprocessing.get_all_start_methods()


def _child_solve(
    connection: Any, solver: ca.Function, args: dict[str, Any], cpu_left_s: float | None
) -> None:
    if cpu_left_s is not None:  # the parent's CPU-time limit holds for the two together
        soft = max(1, math.ceil(cpu_left_s))
        hard = resource.getrlimit(resource.RLIMIT_CPU)[1]
        if hard != resource.RLIM_INFINITY:
            soft = min(soft, hard)
        resource.setrlimit(resource.RLIMIT_CPU, (soft, hard))
    x, objective, stats, error = _solve_here(solver, args)
    connection.send((x, objective, _plain(stats), error))
    connection.close()


def _solve_in_child(solver: ca.Function, args: dict[str, Any]) -> Solved:
    """Solve in a forked child process, waiting for it here so that Ctrl-C can stop it.

    For back-ends without an iteration callback: native code that never returns to Python
    cannot see the interrupt flag, so the first Ctrl-C kills the child instead (and
    :func:`~hexopt.interrupt.deferred_interrupt` then raises :class:`KeyboardInterrupt`). A
    CPU-time limit (``RLIMIT_CPU``) of this process holds for the two together: the child gets
    what is left, and if it reaches it this process ends by the same signal (``SIGXCPU``).
    """
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    soft = resource.getrlimit(resource.RLIMIT_CPU)[0]
    left = None if soft == resource.RLIM_INFINITY else soft - _cpu_of(resource.RUSAGE_SELF)
    child = context.Process(target=_child_solve, args=(sender, solver, args, left), daemon=True)
    child.start()
    sender.close()
    try:
        while not receiver.poll(0.05):
            if interrupt_requested() or not child.is_alive():
                break
        if receiver.poll():
            result: Solved = receiver.recv()
            return result
    finally:
        if child.is_alive():
            child.kill()
        child.join()
        receiver.close()
    if interrupt_requested():
        return None, float("nan"), {}, "interrupted"
    if child.exitcode == -signal.SIGXCPU:  # the limit holds for both: end as the kernel would
        signal.signal(signal.SIGXCPU, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGXCPU)
    return None, float("nan"), {}, f"the solver's process ended with exit code {child.exitcode}"
