"""Benchmark of the whole-body trajectory NLP: an 8-step tripod walk over rough terrain.

For each solver: transcription (build) time, solver set-up time, solve time (median of
``--repeats`` solves from the same initial guess, after one warm-up solve), iterations, status,
verification time and result of the written file, and the process's peak resident memory after
that solver (``ru_maxrss``, monotonic over the run). Run with ``hexopt bench trajopt``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import queue as queue_module
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

DESCRIPTION = "whole-body NLP: 8-step Snake Monster tripod walk on rough terrain, every solver"
SOLVER_CHOICES = ("ipopt", "fatrop", "sqpmethod/qpoases", "sqpmethod/osqp")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--steps", type=int, default=8, help="tripod steps (8)")
    parser.add_argument("--knots-per-phase", type=int, default=4, help="knot intervals a phase")
    parser.add_argument("--terrain", default="fractal", help="terrain generator (fractal)")
    parser.add_argument("--amplitude", type=float, default=0.04, help="fractal amplitude [m]")
    parser.add_argument("--step-length", type=float, default=0.1, help="step length [m]")
    parser.add_argument("--repeats", type=int, default=5, help="timed solves per solver (5)")
    parser.add_argument("--max-iter", type=int, default=300, help="solver iteration limit")
    parser.add_argument(
        "--sqp-max-iter", type=int, default=30, help="iteration limit of sqpmethod (30)"
    )
    parser.add_argument(
        "--solver-timeout",
        type=float,
        default=600.0,
        help="wall-time limit per solver [s]; each solver runs in its own process (600)",
    )
    parser.add_argument(
        "--solvers",
        default=",".join(SOLVER_CHOICES),
        help=f"comma-separated subset of {', '.join(SOLVER_CHOICES)}",
    )


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _one_solver(name: str, plan: Any, terrain: Any, robot: Any, args: argparse.Namespace) -> dict:
    from hexopt.io.trajectory_file import write_trajectory
    from hexopt.trajopt.optimize import finish, prepare_problem
    from hexopt.trajopt.options import TrajoptOptions
    from hexopt.trajopt.solvers import make_solver, run_solver
    from hexopt.verify import verify_trajectory

    solver_name, _, qp = name.partition("/")
    options = TrajoptOptions(
        solver=solver_name,
        qp_solver=qp or "qpoases",
        knots_per_phase=args.knots_per_phase,
        max_iter=args.sqp_max_iter if solver_name == "sqpmethod" else args.max_iter,
        diagnose=False,
    )
    prepared = prepare_problem(plan, terrain, robot, options)
    try:
        solver, setup = make_solver(prepared.nlp, options)
    except Exception as error:  # noqa: BLE001 - a back-end that cannot run is a result
        return {"solver": name, "skipped": f"{type(error).__name__}: {str(error).splitlines()[0]}"}
    first = run_solver(solver, prepared.nlp, options, setup)
    samples = [first.solve_time]
    repeats = args.repeats if first.solve_time < 60.0 else 1
    for _ in range(repeats - 1 if repeats > 1 else 0):
        samples.append(run_solver(solver, prepared.nlp, options, setup).solve_time)
    result = finish(prepared, first, robot, terrain, options)
    with tempfile.TemporaryDirectory() as folder:
        path = write_trajectory(Path(folder) / "trajectory.npz", result.trajectory)
        start = time.perf_counter()
        report = verify_trajectory(path, robot=robot)
        verify_time = time.perf_counter() - start
    return {
        "solver": name,
        "status": first.status,
        "converged": result.converged,
        "iterations": first.iterations,
        "build_s": sum(prepared.times.values()),
        "setup_s": setup,
        "solve_s_median": statistics.median(samples),
        "solve_s_samples": samples,
        "objective": first.objective,
        "verify_s": verify_time,
        "verified": report.passed,
        "failed_checks": [c.name for c in report.failed],
        "peak_rss_mb": _peak_rss_mb(),
        "n_variables": int(prepared.nlp.w0.size),
        "n_constraints": int(prepared.nlp.lbg.size),
    }


def _worker(queue: Any, name: str, plan: Any, terrain: Any, args: argparse.Namespace) -> None:
    from hexopt.robot import load_robot

    try:
        queue.put(_one_solver(name, plan, terrain, load_robot("snake_monster"), args))
    except Exception as error:  # noqa: BLE001 - reported as the solver's result
        queue.put({"solver": name, "error": f"{type(error).__name__}: {error}"})


def _in_subprocess(
    name: str, plan: Any, terrain: Any, robot: Any, args: argparse.Namespace
) -> dict:
    """Run one solver in a forked process so that a hanging back-end can be stopped."""
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_worker, args=(queue, name, plan, terrain, args))
    process.start()
    try:
        return queue.get(timeout=args.solver_timeout)
    except queue_module.Empty:
        return {"solver": name, "timed_out": f"no result within {args.solver_timeout:.0f} s"}
    finally:
        if process.is_alive():
            process.kill()
        process.join()


def run(args: argparse.Namespace) -> dict:
    """Run the benchmark; returns the figures per solver."""
    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    params: dict[str, Any] = {"length": 2.0, "width": 1.2, "seed": 0, "flat_start": 0.1}
    if args.terrain == "fractal":
        params["amplitude"] = args.amplitude
    terrain = make_terrain(args.terrain, **params)
    plan = tripod_walk_plan(robot, terrain, args.steps, args.step_length)
    names = [s.strip() for s in args.solvers.split(",") if s.strip()]
    results = []
    for name in names:
        results.append(_in_subprocess(name, plan, terrain, robot, args))
        print(json.dumps(results[-1], default=str), file=sys.stderr, flush=True)  # progress
    return {
        "problem": {
            "robot": robot.name,
            "terrain": terrain.name,
            "steps": args.steps,
            "knots_per_phase": args.knots_per_phase,
            "knots": args.steps * args.knots_per_phase + 1,
            "duration_s": plan.duration,
        },
        "note": "machine shared with other jobs while measured; times are wall-clock",
        "results": results,
    }
