"""Solve a footstep plan with a peer outside CasADi: Crocoddyl Box-FDDP or mim-solvers CSQP.

Same robot, same knot grid, contact schedule, footholds and limits as the CasADi NLP
(:mod:`hexopt.comparison.peers.walk_model`); the start is the standing robot of the plan's first
knot repeated (FDDP and CSQP roll it out), controls the quasi-static torques. ``converged`` is
the solver's own verdict; the verifier judges the trajectory like any other.

This module needs ``crocoddyl`` and ``mim-solvers``, which need ``pin`` 4.0.x: it runs in the
peers environment (:mod:`hexopt.comparison.peer_environment`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.trajopt.guess import initial_guess
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.output import trajectory_settings
from hexopt.trajopt.schedule import knot_schedule

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

#: Peer solver name → walk-model flavour.
PEER_SOLVERS = {"crocoddyl-boxfddp": "soft", "mim-csqp": "hard"}
#: mim-solvers CSQP settings. Its default filter line search accepts every full step on this
#: problem and cycles (gaps ~0.1, KKT ~2 for good); the merit-function line search converges.
#: Its QPs are solved by ADMM to 1e-4 (mim-solvers' default), which leaves the KKT residual at
#: ~1e-3 once gaps and constraints are ~1e-10: the KKT tolerance is set there.
CSQP_SETTINGS = {"use_filter_line_search": False, "termination_tolerance": 1e-3}
FEASIBILITY_TOL = 1e-8  # largest dynamics gap of a converged solution


@dataclass(frozen=True)
class PeerResult:
    """What a peer returned (the trajectory is judged elsewhere).

    Attributes:
        trajectory: The solution as a hexopt trajectory; status, converged, iterations,
            objective: the solver's; solve_s: wall time of the solve [s]; solve_cpu_s: its CPU
            time [s]; build_s: wall time of building the shooting problem [s]; stats: more
            numbers (gaps, constraint norm).
    """

    trajectory: Any
    status: str
    converged: bool
    iterations: int
    objective: float
    solve_s: float
    solve_cpu_s: float
    build_s: float
    stats: dict[str, Any] = field(default_factory=dict)


def _iteration_callback(module: Any, on_iteration: Callable[[int], None]) -> Any:
    """A ``module.CallbackAbstract`` (Crocoddyl's or mim-solvers') calling ``on_iteration``."""

    class Progress(module.CallbackAbstract):  # type: ignore[misc, name-defined]
        def __init__(self) -> None:
            module.CallbackAbstract.__init__(self)

        def __call__(self, solver: Any, *args: Any) -> None:
            on_iteration(int(solver.iter) + 1)

    return Progress()


def solve_with_peer(
    solver_name: str,
    plan: Any,
    terrain: Any,
    robot: Robot,
    options: TrajoptOptions,
    max_iter: int,
    *,
    on_iteration: Callable[[int], None] | None = None,
    before_solve: Callable[[], None] | None = None,
) -> PeerResult:
    """Solve ``plan`` with the peer ``solver_name`` (a key of :data:`PEER_SOLVERS`).

    ``on_iteration`` is called with the iteration count after every iteration,
    ``before_solve`` once the shooting problem is built, just before the solver starts.

    Raises:
        ValueError: an unknown peer name.
    """
    import crocoddyl

    from hexopt.comparison.peers.trajectory import peer_trajectory
    from hexopt.comparison.peers.walk_model import WalkLimits, WalkModelBuilder

    if solver_name not in PEER_SOLVERS:
        raise ValueError(f"unknown peer {solver_name!r}; known: {', '.join(PEER_SOLVERS)}")
    start = time.perf_counter()
    schedule = knot_schedule(plan, options.knots_per_phase).in_leg_order(
        plan.leg_names, tuple(robot.leg_names)
    )
    guess = initial_guess(robot, schedule)
    mu = plan.mu if options.mu is None else options.mu
    limits = WalkLimits(
        mu=mu,
        min_normal_force=options.min_normal_force,
        clearance=options.clearance,
        clearance_ramp=options.clearance_ramp,
        tau_max=np.asarray(robot.tau_max) * options.tau_scale,
        v_max=np.asarray(robot.v_max) * options.velocity_scale,
        q_lower=np.asarray(robot.q_lower),
        q_upper=np.asarray(robot.q_upper),
    )
    builder = WalkModelBuilder(robot, terrain, schedule, guess, limits, PEER_SOLVERS[solver_name])
    problem = builder.shooting_problem()
    xs = [problem.x0.copy()] * schedule.n
    us = list(problem.quasiStatic(xs[:-1]))
    if solver_name == "mim-csqp":
        import mim_solvers

        solver = mim_solvers.SolverCSQP(problem)
        for name, value in CSQP_SETTINGS.items():
            setattr(solver, name, value)
        callbacks: Any = mim_solvers
    else:
        solver = crocoddyl.SolverBoxFDDP(problem)
        callbacks = crocoddyl
    if on_iteration is not None:
        solver.setCallbacks([_iteration_callback(callbacks, on_iteration)])
    build_s = time.perf_counter() - start
    if before_solve is not None:
        before_solve()
    start, cpu_start = time.perf_counter(), time.process_time()
    success = bool(solver.solve(xs, us, max_iter, False))
    solve_s, solve_cpu_s = time.perf_counter() - start, time.process_time() - cpu_start
    xs_out, us_out = np.array(solver.xs), np.array(solver.us)
    problem.calc(list(xs_out), list(us_out))
    gaps = max(
        float(np.abs(model.state.diff(d.xnext, x)).max())
        for model, d, x in zip(problem.runningModels, problem.runningDatas, xs_out[1:])
    )
    accelerations = np.array([d.differential.xout for d in problem.runningDatas])
    stats: dict[str, Any] = {"name": solver_name, "max_gap": gaps, "cost": float(solver.cost)}
    if hasattr(solver, "constraint_norm"):
        stats["constraint_norm"] = float(solver.constraint_norm)
    converged = success and gaps <= FEASIBILITY_TOL
    status = "converged" if success else f"stopped after {solver.iter} iterations"
    if success and not converged:
        status = f"converged with dynamics gaps {gaps:.1e}"
    stats |= {"status": status, "converged": converged, "iterations": int(solver.iter)}
    settings = trajectory_settings(options, friction="pyramid")  # the pyramid, whatever options say
    trajectory = peer_trajectory(
        robot, terrain, schedule, xs_out, accelerations, us_out, settings, mu,
        plan.robot, stats | {"solve_time": solve_s},
    )  # fmt: skip
    return PeerResult(
        trajectory, status, converged, int(solver.iter), float(solver.cost), solve_s, solve_cpu_s,
        build_s, stats,
    )  # fmt: skip
