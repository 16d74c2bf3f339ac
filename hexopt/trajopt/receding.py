"""Long routes as overlapping, warm-started receding-horizon windows, stitched into one trajectory.

``optimize_receding(plan, terrain, robot, options)`` solves the plan in the windows of
``options.receding`` (:mod:`hexopt.trajopt.windows`) one after the other. Each window is the
ordinary walking NLP (:mod:`hexopt.trajopt.transcription`, same options, same compiled kernels:
they depend on the robot and the options, not on the number of knots) over its phases, with

* **initial condition**: for every window but the first, its first knot's configuration and
  velocity are fixed to the state the previous window reached there (the chart reference is
  that configuration, so ``δ = 0``). Rows of the first knot that only those fixed variables
  enter (foothold, stance velocity, support polygon) are constants, already imposed at that
  knot by the previous window: they are dropped rather than imposed on nothing;
* **warm start**: on the overlap the initial guess (and chart references) is the previous
  window's solution (primal values; IPOPT starts its duals afresh), elsewhere the plan's guess
  (:mod:`hexopt.trajopt.guess`);
* **ends**: ``rest_at_ends`` makes the first window start at rest and the last end at rest;
  the windows in between end free (their end lies in the overlap).

From each window only its kept part is used; the knots are stitched (the seam knot's
acceleration and forces from the later window, the interval into it from the earlier), the
seams checked (:mod:`hexopt.trajopt.seams`) and one :class:`~hexopt.io.trajectory_file.Trajectory`
made for the whole plan, which the pipeline verifies as one (:mod:`hexopt.pipeline.trajectory`).
A window that does not converge stops the run: the trajectory then covers the plan up to that
window's end and the result is not converged (never a success).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.footsteps.plan import FootstepPlan
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.backends import backend_for
from hexopt.trajopt.constraints import RowInfo
from hexopt.trajopt.guess import InitialGuess, initial_guess
from hexopt.trajopt.optimize import PreparedProblem, judge
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.output import decode
from hexopt.trajopt.schedule import KnotSchedule, knot_schedule
from hexopt.trajopt.solvers import make_solver, run_solver
from hexopt.trajopt.stitching import RecedingResult, SolvedWindow, WindowReport, stitch
from hexopt.trajopt.transcription import WalkingNLP, build_nlp
from hexopt.trajopt.windows import Window, slice_schedule, split_windows

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def optimize_receding(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Robot,
    options: TrajoptOptions,
    *,
    twin: Any = None,
    on_iteration: Callable[[int], None] | None = None,
    on_window: Callable[[WindowReport, int], None] | None = None,
) -> RecedingResult:
    """Solve ``plan`` in the receding-horizon windows of ``options.receding`` and stitch them.

    Args:
        plan: Footstep plan.
        terrain: The height map it was made on.
        robot: Loaded robot of the plan.
        options: NLP options with ``window_phases > 0``; each window is solved with them.
        twin: The robot's symbolic twin (built here if not given).
        on_iteration: Called with each window's iteration count after every iteration.
        on_window: Called with a window's report and the number of windows after each window.

    Raises:
        ConfigError: ``options`` asks for no windows, or the plan's legs are not the robot's.
        SolverNotFoundError: the requested back-end is not available.
        KeyboardInterrupt: Ctrl-C during a window's solve (nothing is returned).

    """
    config = options.receding
    if config is None:
        raise ConfigError(
            "window_phases", options.window_phases, "no receding-horizon windows asked",
            hint="set [trajopt] window_phases >= 2, or call optimize_plan",
        )  # fmt: skip
    start = time.perf_counter()
    full = knot_schedule(plan, options.knots_per_phase).in_leg_order(
        plan.leg_names, tuple(robot.leg_names)
    )
    windows = split_windows(len(plan.phases), config, options.knots_per_phase)
    schedule_time = time.perf_counter() - start
    if twin is None:
        from hexopt.robot import SymbolicTwin

        twin = SymbolicTwin(robot)
    mu = plan.mu if options.mu is None else options.mu
    solved: list[SolvedWindow] = []
    for window in windows:
        previous = solved[-1] if solved else None
        prepared = _prepare_window(window, full, robot, twin, terrain, options, mu, previous)
        solved.append(_solve_window(window, prepared, robot, options, on_iteration))
        if on_window is not None:
            on_window(solved[-1].report, len(windows))
        if not solved[-1].report.converged:
            break
    return stitch(solved, full, len(windows), robot, terrain, options, mu, plan.robot,
                   schedule_time)  # fmt: skip


def _window_guess(
    robot: Robot, schedule: KnotSchedule, window: Window, previous: SolvedWindow | None
) -> tuple[InitialGuess, int]:
    """The plan's guess, its overlap with the previous window replaced by that solution.

    Returns the guess and the number of overlap knots taken from the previous window.
    """
    guess = initial_guess(robot, schedule)
    if previous is None:
        return guess, 0
    n = previous.window.end_knot - window.first_knot
    p = slice(previous.window.local(window.first_knot), previous.window.n_knots)
    d = previous.decoded
    arrays = {"q": d["q"], "v": d["v"], "a": d["a"], "forces": d["forces"]}
    changed = {}
    for name, solution in arrays.items():
        values = getattr(guess, name).copy()
        values[:n] = solution[p]
        changed[name] = values
    return replace(guess, **changed), n


def _prepare_window(
    window: Window,
    full: KnotSchedule,
    robot: Robot,
    twin: Any,
    terrain: HeightMap,
    options: TrajoptOptions,
    mu: float,
    previous: SolvedWindow | None,
) -> PreparedProblem:
    """Transcribe one window: warm start, fixed initial state, its own ends."""
    times: dict[str, float] = {}
    started = time.perf_counter()
    schedule = slice_schedule(full, window)
    times["schedule"] = time.perf_counter() - started
    started = time.perf_counter()
    guess, overlap = _window_guess(robot, schedule, window, previous)
    times["guess"] = time.perf_counter() - started
    started = time.perf_counter()
    free_ends = options.with_(rest_at_ends=False, window_phases=0)
    stagewise = backend_for(options).capabilities_for(options).stagewise_hessian
    nlp = build_nlp(robot, twin, terrain, schedule, guess, free_ends, mu,
                    stagewise_hessian=stagewise)  # fmt: skip
    nv, nw = robot.nv, nlp.stage_size
    if previous is not None:
        # warm start: the previous solution's v, a, forces (δ = 0: the references are its q)
        p0 = previous.window.local(window.first_knot) * nw
        old = previous.w[p0 : p0 + overlap * nw].reshape(overlap, nw).copy()
        old[:, :nv] = 0.0
        nlp.w0[: overlap * nw] = np.clip(old.ravel(), nlp.lbw[: overlap * nw],
                                         nlp.ubw[: overlap * nw])  # fmt: skip
        _fix(nlp, 0, slice(0, 2 * nv), nlp.w0[: 2 * nv], "initial_state")
        _drop_constant_rows(nlp, 0)
    elif options.rest_at_ends:
        _fix(nlp, 0, slice(nv, 2 * nv), np.zeros(nv), "rest_at_ends")
        _drop_rows(nlp, 0, "stance_velocity")
    if window.last and options.rest_at_ends:
        last = schedule.n - 1
        _fix(nlp, last, slice(nv, 3 * nv), np.zeros(2 * nv), "rest_at_ends")
        _drop_rows(nlp, last, "stance_velocity")
    times["build"] = time.perf_counter() - started
    return PreparedProblem(schedule, guess, nlp, mu, "", times)


def _fix(nlp: WalkingNLP, k: int, part: slice, values: NDArray[np.float64], name: str) -> None:
    """Fix the variables ``part`` of knot ``k``'s stage vector to ``values`` (named ``name``)."""
    start = k * nlp.stage_size
    index = np.arange(start + part.start, start + part.stop)
    nlp.lbw[index] = nlp.ubw[index] = nlp.w0[index] = values
    for i in index:
        old = nlp.var_rows[i]
        nlp.var_rows[i] = RowInfo(name, old.knot, old.time, old.detail, 1e-6, old.unit)


def _drop_rows(nlp: WalkingNLP, k: int, block: str) -> None:
    """Free the rows of constraint ``block`` at knot ``k`` (kept in place, infinite bounds).

    The stance-velocity rows at a knot whose velocities are all fixed to zero are ``J(q)·0``:
    zero rows of the Jacobian, left out as the one-shot NLP leaves them out at its ends.
    """
    for j, info in enumerate(nlp.rows):
        if info.knot == k and info.block == block:
            nlp.lbg[j], nlp.ubg[j] = -np.inf, np.inf


def _drop_constant_rows(nlp: WalkingNLP, k: int) -> None:
    """Free the rows of knot ``k`` that only fixed variables enter (kept with infinite bounds).

    Such a row is a constant, already imposed at this knot by the previous window: imposing
    it again gives the solver a row without free variables (a rank-deficient KKT system) or,
    if the constant misses its bound by round-off, an infeasible problem.
    """
    fixed = nlp.lbw == nlp.ubw
    triplet = ca.jacobian_sparsity(nlp.nlp["g"], nlp.nlp["x"]).get_triplet()
    rows, cols = np.asarray(triplet[0]), np.asarray(triplet[1])
    free_rows = set(rows[~fixed[cols]].tolist())
    for j, info in enumerate(nlp.rows):
        if info.knot == k and j not in free_rows:
            nlp.lbg[j], nlp.ubg[j] = -np.inf, np.inf


def _solve_window(
    window: Window,
    prepared: PreparedProblem,
    robot: Robot,
    options: TrajoptOptions,
    on_iteration: Callable[[int], None] | None,
) -> SolvedWindow:
    """Solve one window and judge it (violations by name; elastic diagnosis if it failed)."""
    nlp = prepared.nlp
    solver, setup = make_solver(nlp, options, on_iteration)
    out = run_solver(solver, nlp, options, setup)
    times = dict(prepared.times) | {"setup": out.setup_time, "solve": out.solve_time}
    verdict = judge(nlp, out, options)
    w, converged, diagnosis = verdict.w, verdict.converged, verdict.diagnosis
    found = [replace(v, knot=v.knot + window.first_knot) for v in verdict.violations]
    if diagnosis is not None:
        times["diagnosis"] = verdict.diagnosis_time
    report = WindowReport(window, out.status, converged, out.iterations, times, out.objective,
                          str(found[0]) if found else "")  # fmt: skip
    decoded = decode(nlp, w, len(robot.leg_names))
    return SolvedWindow(window, prepared, w, decoded, report, diagnosis, tuple(found))
