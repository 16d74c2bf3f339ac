"""Benchmark of the trajectory NLP on the shipped problems: the problem's settings vs a baseline.

For every problem in ``problems/`` (or ``--problems``): plan its footsteps once, then solve its
NLP with the problem's own ``[trajopt]`` settings and with those settings changed by
``--baseline`` (default: ``linear_solver_ordering=auto``, MUMPS choosing its own ordering, as
hexopt did before ``amd`` became the default). Each solve runs in its own forked process, one
after the other, so both see the same machine. Reported per problem and setting: IPOPT status,
iterations, verification of the written trajectory, solve wall and process CPU time, the part
in the NLP functions; and the ratios
(setting / baseline) with their geometric means. ``--baseline "kernels='sx'"`` measures the
compiled kernels against the SX virtual machine.
Run with ``hexopt bench problems``.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import queue as queue_module
import sys
from typing import Any

DESCRIPTION = "trajectory NLP of every shipped problem: its settings vs a baseline (ratios)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument(
        "--problems", default="", help="comma-separated problem names (default: all shipped)"
    )
    parser.add_argument(
        "--baseline",
        default="linear_solver_ordering=auto",
        help="[trajopt] changes of the baseline, KEY=VALUE,... with Python literals as values "
        "(linear_solver_ordering=auto)",
    )
    parser.add_argument(
        "--timeout", type=float, default=900.0, help="wall-time limit per solve [s] (900)"
    )


def _solve(name: str, changes: dict[str, Any]) -> dict[str, Any]:
    """Plan problem ``name`` and solve its NLP with ``changes`` to its [trajopt] settings."""
    import tempfile
    from pathlib import Path

    from hexopt.io.trajectory_file import write_trajectory
    from hexopt.learning import compute_costmap
    from hexopt.paths import problems_dir
    from hexopt.pipeline.footsteps import plan_problem_footsteps
    from hexopt.pipeline.problem import load_problem
    from hexopt.robot import load_robot
    from hexopt.trajopt.optimize import finish, prepare_problem
    from hexopt.trajopt.solvers import make_solver, run_solver
    from hexopt.verify import verify_trajectory

    problem = load_problem(problems_dir() / f"{name}.toml")
    terrain = problem.build_terrain()
    robot = load_robot(problem.robot.spec)
    costmap = compute_costmap(terrain, model=problem.costmap_model)
    plan = plan_problem_footsteps(problem, terrain, costmap, robot, False)
    options = problem.trajopt.with_(diagnose=False, **changes)
    prepared = prepare_problem(plan, terrain, robot, options)
    solver, setup = make_solver(prepared.nlp, options)
    out = run_solver(solver, prepared.nlp, options, setup)
    cpu = out.solve_cpu_time
    result = finish(prepared, out, robot, terrain, options)
    with tempfile.TemporaryDirectory() as folder:
        path = write_trajectory(Path(folder) / "trajectory.npz", result.trajectory)
        report = verify_trajectory(path, robot=robot)
    return {
        "status": out.status,
        "converged": result.converged,
        "verified": report.passed,
        "failed_checks": [c.name for c in report.failed],
        "iterations": out.iterations,
        "solve_s": round(out.solve_time, 2),
        "solve_cpu_s": round(cpu, 2),
        "function_s": round(sum(v for k, v in out.stats.items() if k.startswith("t_wall_nlp_")), 2),
        "function_cpu_s": round(
            sum(v for k, v in out.stats.items() if k.startswith("t_proc_nlp_")), 2
        ),
        "setup_s": round(setup, 2),
        "objective": out.objective,
        "gauss_newton_violation_at_switch": out.stats.get("gauss_newton_violation_at_switch"),
        "gauss_newton_restarted_after": out.stats.get("gauss_newton_restarted_after"),
        "knots": len(prepared.nlp.path_rows),
    }


def _worker(queue: Any, name: str, changes: dict[str, Any]) -> None:
    try:
        queue.put(_solve(name, changes))
    except Exception as error:  # noqa: BLE001 - reported as the run's result
        queue.put({"error": f"{type(error).__name__}: {error}"})


def _in_subprocess(name: str, changes: dict[str, Any], timeout: float) -> dict[str, Any]:
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_worker, args=(queue, name, changes))
    process.start()
    try:
        return queue.get(timeout=timeout)
    except queue_module.Empty:
        return {"timed_out": f"no result within {timeout:.0f} s"}
    finally:
        if process.is_alive():
            process.kill()
        process.join()


def _geometric_mean(values: list[float]) -> float | None:
    return math.exp(sum(map(math.log, values)) / len(values)) if values else None


def run(args: argparse.Namespace) -> dict:
    """Run the benchmark; returns the figures per problem and the mean ratios."""
    from hexopt.commands._terrain_options import parse_params
    from hexopt.errors import ConfigError
    from hexopt.paths import problems_dir

    names = [p.strip() for p in args.problems.split(",") if p.strip()] or [
        p.stem for p in sorted(problems_dir().glob("*.toml"))
    ]
    try:
        baseline = parse_params([part for part in args.baseline.split(",") if part.strip()])
    except ConfigError as error:
        hint = "e.g. --baseline linear_solver_ordering=auto,max_iter=100"
        message = "each item must be KEY=VALUE"
        raise ConfigError("--baseline", args.baseline, message, hint=hint) from error
    rows, time_ratios, iteration_ratios, cpu_ratios = [], [], [], []
    for name in names:
        row: dict[str, Any] = {"problem": name}
        row["problem_settings"] = _in_subprocess(name, {}, args.timeout)
        row["baseline"] = _in_subprocess(name, baseline, args.timeout)
        ours, base = row["problem_settings"], row["baseline"]
        if "solve_s" in ours and "solve_s" in base:
            row["time_ratio"] = round(ours["solve_s"] / base["solve_s"], 3)
            row["iteration_ratio"] = round(ours["iterations"] / base["iterations"], 3)
            row["cpu_ratio"] = round(ours["solve_cpu_s"] / base["solve_cpu_s"], 3)
            row["function_cpu_ratio"] = round(
                ours["function_cpu_s"] / max(base["function_cpu_s"], 1e-9), 3
            )
            time_ratios.append(row["time_ratio"])
            cpu_ratios.append(row["cpu_ratio"])
            iteration_ratios.append(row["iteration_ratio"])
        rows.append(row)
        print(json.dumps(row, default=str), file=sys.stderr, flush=True)  # progress
    return {
        "baseline_changes": baseline,
        "results": rows,
        "geometric_mean_time_ratio": _geometric_mean(time_ratios),
        "geometric_mean_iteration_ratio": _geometric_mean(iteration_ratios),
        "geometric_mean_cpu_ratio": _geometric_mean(cpu_ratios),
        "note": "ratio = problem settings / baseline, solved one after the other in this job",
    }
