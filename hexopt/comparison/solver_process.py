"""The solver process of one run: ``python -m hexopt.comparison.solver_process SPEC OUT``.

Each run solves in a process of its own (:mod:`hexopt.comparison.run_task` starts it, with a
CPU-time and a wall-time limit), so a solver that hangs or crashes costs only its run, and a
peer can run in another Python environment. Steps: load the problem file, build its terrain,
robot, cost map and footstep plan (deterministic: every configuration of a problem gets the
same plan, whose digest is recorded), solve with the configuration, write ``OUT/trajectory.npz`` and
``OUT/facts.json`` (the solve's wall and CPU time among them; ``refused`` and the reason when
the back-end cannot be set up for this NLP), and keep ``OUT/progress.json``
up to date (:mod:`hexopt.comparison.solver_progress`) for a run stopped at a limit. Judging
the trajectory is not done here: the parent verifies the file.

The process exits when its parent dies (a killed Dask worker leaves no orphan solver).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import resource
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hexopt.comparison.configurations import SolverConfiguration
from hexopt.comparison.solver_progress import ProgressFile, read_progress
from hexopt.io.atomic import write_json_atomic


def _exit_with_parent(interval_s: float = 1.0) -> None:
    parent = os.getppid()

    def watch() -> None:
        while True:
            time.sleep(interval_s)
            if os.getppid() != parent:
                os._exit(3)

    threading.Thread(target=watch, daemon=True).start()


def _without_timings(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if not k.startswith("time_")}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def plan_digest(plan: Any) -> str:
    """Short digest of a footstep plan's content (equal plans, equal digests; timings left out)."""
    text = json.dumps(_without_timings(plan.to_dict()), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def build_plan(problem_path: Path, out_dir: Path) -> tuple[Any, Any, Any, Any]:
    """Problem, terrain, robot and footstep plan of a problem file."""
    from hexopt.learning import compute_costmap
    from hexopt.pipeline.footsteps import plan_problem_footsteps
    from hexopt.pipeline.problem import load_problem
    from hexopt.robot import load_robot

    problem = load_problem(problem_path)
    terrain = problem.build_terrain()
    robot = load_robot(problem.robot.spec)
    costmap = compute_costmap(terrain, model=problem.costmap_model)
    plan = plan_problem_footsteps(problem, terrain, costmap, robot, False)
    return problem, terrain, robot, plan


def limit_cpu_from_now(limit_s: float | None, grace_s: float = 5.0) -> float | None:
    """Lower this process's CPU-time limit to ``limit_s`` more than it has used so far.

    The kernel counts whole seconds: the limit is rounded up to the next whole second of the
    process's CPU time.

    The kernel sends SIGXCPU (which ends the process) when it is reached, SIGKILL ``grace_s``
    later. A limit already lower (the sweep's, set by the parent) is kept.

    Returns:
        The process CPU time [s] at which it is stopped now (None: no limit).
    """
    soft, hard = resource.getrlimit(resource.RLIMIT_CPU)
    if limit_s is not None:
        usage = resource.getrusage(resource.RUSAGE_SELF)
        wanted = math.ceil(usage.ru_utime + usage.ru_stime + limit_s)
        if soft == resource.RLIM_INFINITY or wanted < soft:
            new_hard = wanted + math.ceil(grace_s)
            if hard != resource.RLIM_INFINITY:
                new_hard = min(hard, new_hard)
            soft = wanted
            resource.setrlimit(resource.RLIMIT_CPU, (soft, new_hard))
    return None if soft == resource.RLIM_INFINITY else float(soft)


def optimize_timed(
    plan: Any,
    terrain: Any,
    robot: Any,
    options: Any,
    progress: ProgressFile,
    before_solve: Callable[[], None],
) -> tuple[Any, float]:
    """:func:`hexopt.trajopt.optimize.optimize_plan`, step by step, with the solve's CPU time.

    ``before_solve`` is called once the solver is set up, just before it starts.

    Returns:
        The :class:`~hexopt.trajopt.optimize.TrajoptResult` and the CPU time of the solve
        alone (user + system, with the child process a back-end may solve in) [s].
    """
    from hexopt.trajopt.optimize import finish, prepare_problem
    from hexopt.trajopt.solvers import make_solver, run_solver

    prepared = prepare_problem(plan, terrain, robot, options)
    solver, setup_s = make_solver(prepared.nlp, options, progress.iteration)
    before_solve()
    out = run_solver(solver, prepared.nlp, options, setup_s)
    return finish(prepared, out, robot, terrain, options), out.solve_cpu_time


def solve(configuration: SolverConfiguration, problem_path: Path, out_dir: Path) -> dict[str, Any]:
    """Solve one problem with one configuration; write the trajectory; return the facts."""
    from hexopt.io.trajectory_file import write_trajectory

    progress = ProgressFile(out_dir)
    progress.update(stage="planning the footsteps")
    start = time.perf_counter()
    problem, terrain, robot, plan = build_plan(problem_path, out_dir)
    facts: dict[str, Any] = {"plan_id": plan_digest(plan), "plan_s": time.perf_counter() - start}
    progress.update(stage="building the problem", plan_id=facts["plan_id"])

    def before_solve() -> None:
        stop_at = limit_cpu_from_now(configuration.cpu_limit_s)
        progress.update(stage="solving", cpu_stop_s=stop_at)

    options = configuration.trajopt_options(problem.trajopt)
    if configuration.kind == "peer":
        from hexopt.comparison.peers.solve import solve_with_peer

        peer = solve_with_peer(
            configuration.overrides["peer"], plan, terrain, robot, options, options.max_iter,
            on_iteration=progress.iteration, before_solve=before_solve,
        )  # fmt: skip
        trajectory = peer.trajectory
        violation = max(peer.stats.get("max_gap", 0.0), peer.stats.get("constraint_norm", 0.0))
        facts |= {
            "status": peer.status, "converged": peer.converged, "iterations": peer.iterations,
            "objective": peer.objective, "solve_s": peer.solve_s, "build_s": peer.build_s,
            "solve_cpu_s": peer.solve_cpu_s, "function_s": None, "max_violation": violation,
        }  # fmt: skip
    else:
        result, solve_cpu_s = optimize_timed(plan, terrain, robot, options, progress, before_solve)
        trajectory = result.trajectory
        facts |= {
            "status": result.status, "converged": result.converged,
            "iterations": result.iterations, "objective": result.objective,
            "solve_s": result.solve_time, "build_s": result.build_time,
            "solve_cpu_s": solve_cpu_s,
            "function_s": result.function_time,
            "max_violation": max((v.relative for v in result.violations), default=0.0),
        }  # fmt: skip
    progress.update(stage="writing the trajectory", iterations=facts["iterations"])
    write_trajectory(out_dir / "trajectory.npz", trajectory)
    facts["robot"] = problem.robot.spec
    return facts


def main(argv: list[str]) -> int:
    """Entry point: ``SPEC.json OUT_DIR``."""
    _exit_with_parent()
    spec = json.loads(Path(argv[0]).read_text())
    out_dir = Path(argv[1])
    configuration = SolverConfiguration(**spec["configuration"])
    from hexopt.trajopt.solvers import SolverSetupError

    try:
        facts = solve(configuration, Path(spec["problem"]), out_dir)
    except SolverSetupError as error:  # the back-end refuses this NLP: a result, not a crash
        progress = read_progress(out_dir)
        facts = {"refused": str(error), "plan_id": progress.get("plan_id", "")}
    write_json_atomic(out_dir / "facts.json", facts)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
