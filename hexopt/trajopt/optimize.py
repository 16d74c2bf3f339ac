"""The library entry point: ``optimize_plan(plan, terrain, robot, options) -> TrajoptResult``.

Non-convergence is a result, not an exception: the result carries the status, the iterations
and the most violated constraints by name, knot and time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.footsteps.plan import FootstepPlan
from hexopt.io.trajectory_file import Trajectory
from hexopt.terrain.heightmap import HeightMap
from hexopt.trajopt.backends import backend_for
from hexopt.trajopt.constraints import Violation, summarise, violations
from hexopt.trajopt.diagnosis import Diagnosis, diagnose
from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.output import decode, make_trajectory
from hexopt.trajopt.schedule import knot_schedule
from hexopt.trajopt.solvers import SolverOutput, make_solver, run_solver
from hexopt.trajopt.transcription import WalkingNLP, build_nlp

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

VIOLATION_THRESHOLD = 1.0  # rows violated by more than their scale count as violated


@dataclass(frozen=True)
class TrajoptResult:
    """Outcome of one trajectory optimisation.

    Attributes:
        trajectory: The trajectory at the solver's final point (also when it failed).
        status: The solver's return status.
        converged: The solver reported success and no constraint is violated beyond its scale.
        iterations: Solver iterations.
        times: Wall time per stage [s]: ``schedule``, ``guess``, ``build``, ``setup``, ``solve``,
            ``output``.
        violations: The most violated constraints (worst per block and knot), worst first.
        objective: Final cost; cost_terms: its terms by name.
        solver: Back-end name; stats: its statistics.
        unreachable_guess: ``(knot, leg)`` whose guess IK target was out of reach.

    """

    trajectory: Trajectory
    status: str
    converged: bool
    iterations: int
    times: dict[str, float]
    violations: tuple[Violation, ...]
    objective: float
    cost_terms: dict[str, float]
    solver: str
    stats: dict[str, Any] = field(default_factory=dict)
    unreachable_guess: tuple[tuple[int, str], ...] = ()
    diagnosis: Diagnosis | None = None

    @property
    def build_time(self) -> float:
        """Schedule, guess, transcription and solver set-up time [s]."""
        return float(sum(self.times.get(k, 0.0) for k in ("schedule", "guess", "build", "setup")))

    @property
    def solve_time(self) -> float:
        """Wall time of the solve [s]."""
        return float(self.times.get("solve", float("nan")))

    @property
    def function_time(self) -> float | None:
        """Wall time of the solve spent in CasADi's NLP functions (f, g, derivatives) [s].

        The rest of :attr:`solve_time` is the solver's own work (for IPOPT mostly the MUMPS
        factorisations). ``None`` when the back-end reports no function timings.
        """
        timings = [v for k, v in self.stats.items() if k.startswith("t_wall_nlp_")]
        return float(sum(timings)) if timings else None

    @property
    def infeasible(self) -> bool:
        """Whether the elastic diagnosis found limits the plan cannot meet."""
        return self.diagnosis is not None and self.diagnosis.infeasible

    def summary(self) -> str:
        """One line: solver, status, iterations, solve time and the worst violation if any."""
        line = (
            f"{self.solver}: {self.status} after {self.iterations} iterations "
            f"in {self.times.get('solve', float('nan')):.2f} s"
        )
        if self.infeasible:
            assert self.diagnosis is not None
            line += f"; INFEASIBLE, must relax: {self.diagnosis.relaxed[0]}"
        elif self.violations:
            line += f"; worst violation: {self.violations[0]}"
        return line

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (for ``report.json``)."""
        return {
            "solver": self.solver,
            "status": self.status,
            "converged": self.converged,
            "iterations": self.iterations,
            "times": self.times,
            "objective": self.objective,
            "cost_terms": self.cost_terms,
            "violations": [v.to_dict() for v in self.violations],
            "unreachable_guess": [list(u) for u in self.unreachable_guess],
            "diagnosis": None if self.diagnosis is None else self.diagnosis.to_dict(),
        }


def find_violations(nlp: WalkingNLP, w: np.ndarray, limit: int = 10) -> list[Violation]:
    """Find the worst violated constraints and bounds at ``w`` (worst per block and knot)."""
    import casadi as ca

    g = np.asarray(ca.Function("g", [nlp.nlp["x"]], [nlp.nlp["g"]])(w)).ravel()
    found = violations(g, nlp.lbg, nlp.ubg, nlp.rows, VIOLATION_THRESHOLD)
    found += violations(w, nlp.lbw, nlp.ubw, nlp.var_rows, VIOLATION_THRESHOLD)
    found.sort(key=lambda v: -v.relative)
    return summarise(found, limit)


@dataclass(frozen=True)
class Judgement:
    """What a solver's output is worth (:func:`judge`).

    Attributes:
        w: The point judged: the solver's, or the initial guess if it returned non-finite values.
        violations: Worst violated rows and bounds at ``w`` (knots local to the NLP).
        converged: The solver succeeded, ``w`` is finite and nothing is violated.
        diagnosis: Elastic diagnosis when not converged and ``options.diagnose``, else None.
        diagnosis_time: Wall time of that diagnosis [s] (0 without one).
    """

    w: np.ndarray
    violations: list[Violation]
    converged: bool
    diagnosis: Diagnosis | None
    diagnosis_time: float


def judge(nlp: WalkingNLP, out: SolverOutput, options: TrajoptOptions) -> Judgement:
    """Judge a solver's output by the NLP's own rows: one rule for every solve and window."""
    finite = bool(np.all(np.isfinite(out.w)))
    w = out.w if finite else nlp.w0
    found = find_violations(nlp, w)
    converged = out.success and not found and finite
    diagnosis, elapsed = None, 0.0
    if not converged and options.diagnose:
        started = time.perf_counter()
        diagnosis = diagnose(nlp, options, w)
        elapsed = time.perf_counter() - started
    return Judgement(w, found, converged, diagnosis, elapsed)


@dataclass
class PreparedProblem:
    """A transcribed plan, ready for any solver (see :func:`prepare_problem`).

    Attributes:
        schedule: Knot grid (robot leg order); guess: initial guess; nlp: the NLP.
        mu: Friction coefficient used; robot_spec: the plan's robot name or path.
        times: Wall time of ``schedule``, ``guess`` and ``build`` [s].
    """

    schedule: Any
    guess: Any
    nlp: WalkingNLP
    mu: float
    robot_spec: str
    times: dict[str, float]


def prepare_problem(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Robot,
    options: TrajoptOptions,
    *,
    twin: Any = None,
) -> PreparedProblem:
    """Schedule, initial guess and transcription of ``plan`` (no solver yet).

    Raises:
        ConfigError: the plan's legs are not the robot's.
    """
    times: dict[str, float] = {}
    start = time.perf_counter()
    schedule = knot_schedule(plan, options.knots_per_phase).in_leg_order(
        plan.leg_names, tuple(robot.leg_names)
    )
    times["schedule"] = time.perf_counter() - start
    start = time.perf_counter()
    guess = initial_guess(robot, schedule)
    times["guess"] = time.perf_counter() - start
    start = time.perf_counter()
    if twin is None:
        from hexopt.robot import SymbolicTwin

        twin = SymbolicTwin(robot)
    mu = plan.mu if options.mu is None else options.mu
    needs = backend_for(options).capabilities_for(options)
    options = needs.adjust(options)
    stagewise = needs.stagewise_hessian
    nlp = build_nlp(robot, twin, terrain, schedule, guess, options, mu, stagewise_hessian=stagewise)
    times["build"] = time.perf_counter() - start
    return PreparedProblem(schedule, guess, nlp, mu, plan.robot, times)


def finish(
    prepared: PreparedProblem,
    out: SolverOutput,
    robot: Robot,
    terrain: HeightMap,
    options: TrajoptOptions,
) -> TrajoptResult:
    """Judge a solver's output (violations, elastic diagnosis) and build the trajectory."""
    nlp, schedule = prepared.nlp, prepared.schedule
    times = dict(prepared.times) | {"setup": out.setup_time, "solve": out.solve_time}
    start = time.perf_counter()
    verdict = judge(nlp, out, options)
    w, found, converged = verdict.w, verdict.violations, verdict.converged
    diagnosis = verdict.diagnosis
    if diagnosis is not None:
        times["diagnosis"] = verdict.diagnosis_time
        start += verdict.diagnosis_time
    decoded = decode(nlp, w, len(robot.leg_names))
    stats = {
        "name": out.solver,
        "status": out.status,
        "converged": converged,
        "iterations": out.iterations,
        "objective": out.objective,
        "setup_time": out.setup_time,
        "solve_time": out.solve_time,
        "n_variables": int(nlp.w0.size),
        "n_constraints": int(nlp.lbg.size),
    }
    trajectory = make_trajectory(
        robot, terrain, schedule, decoded, options, prepared.mu, prepared.robot_spec, stats
    )
    times["output"] = time.perf_counter() - start
    return TrajoptResult(
        trajectory=trajectory,
        status=out.status,
        converged=converged,
        iterations=out.iterations,
        times=times,
        violations=tuple(found),
        objective=out.objective,
        cost_terms=dict(zip(nlp.cost_names, map(float, decoded["costs"]))),
        solver=out.solver,
        stats=out.stats,
        unreachable_guess=prepared.guess.unreachable,
        diagnosis=diagnosis,
    )


def optimize_plan(
    plan: FootstepPlan,
    terrain: HeightMap,
    robot: Robot,
    options: TrajoptOptions | None = None,
    *,
    twin: Any = None,
    on_iteration: Callable[[int], None] | None = None,
) -> TrajoptResult:
    """Optimise the whole-body trajectory of ``plan`` on ``terrain``.

    Args:
        plan: Footstep plan (timing, footholds, body path, step heights).
        terrain: The height map the plan was made on.
        robot: Loaded :class:`hexopt.robot.Robot` of the plan.
        options: NLP options (default :class:`TrajoptOptions`).
        twin: Its :class:`hexopt.robot.SymbolicTwin` (built here if not given).
        on_iteration: Called with the iteration count after every solver iteration (IPOPT,
            sqpmethod), e.g. to drive a progress bar.

    With ``options.window_phases > 0`` the plan is solved in receding-horizon windows
    (:func:`hexopt.trajopt.receding.optimize_receding`; the result is a ``RecedingResult``).

    Raises:
        ConfigError: the plan's legs are not the robot's.
        SolverNotFoundError: the requested back-end is not available.
    """
    options = options or TrajoptOptions()
    if options.receding is not None:  # overlapping windows, stitched (hexopt.trajopt.receding)
        from hexopt.trajopt.receding import optimize_receding

        return optimize_receding(
            plan, terrain, robot, options, twin=twin, on_iteration=on_iteration
        )
    prepared = prepare_problem(plan, terrain, robot, options, twin=twin)
    solver, setup = make_solver(prepared.nlp, options, on_iteration)
    out = run_solver(solver, prepared.nlp, options, setup)
    return finish(prepared, out, robot, terrain, options)
