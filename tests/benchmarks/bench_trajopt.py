"""Benchmark of the whole-body trajectory NLP: an 8-step tripod walk over rough terrain.

IPOPT levers: each ``--levers`` entry (``KERNELS:HESSIAN``, optionally followed by
``:KEY=VALUE`` changes of other ``[trajopt]`` options, e.g.
``compiled:exact:linear_solver_threads=0`` or ``compiled:exact:variable_scales.force=0.5``
(a dotted key sets a nested table); the first is the baseline, by default the path
before this work: the SX virtual machine, the exact Hessian, OpenBLAS's own thread count,
unscaled variables and MUMPS's own scaling)
is solved in its own forked process, the entries alternating for ``--rounds`` rounds so that
all see the same machine. Per lever: iterations, solve time (wall and process CPU), the part
spent in the NLP functions and the solver's own part, convergence and verification of the
written file; and the ratios of the medians against the baseline. The Crocoddyl figure of
issue #13 (same robot and gait, flat ground, no terrain) is printed beside ours as a quoted
reference, not a run. Other solvers (``--solvers``) run once each with the default options.
Run with ``hexopt bench trajopt``.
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
from pathlib import Path
from typing import Any

DESCRIPTION = "whole-body NLP: 8-step Snake Monster tripod walk on rough terrain, levers, solvers"
SOLVER_CHOICES = ("ipopt", "fatrop", "sqpmethod/qpoases", "sqpmethod/osqp", "sqpmethod/hpipm")
#: The first is the baseline: the NLP before issue #13 (SX kernels, unscaled variables,
#: OpenBLAS's own threads, MUMPS's own scaling, limits at the knots only).
DEFAULT_LEVERS = (
    "sx:exact:linear_solver_threads=0:variable_scaling=False:dynamics_samples=0"
    ":linear_solver_scaling=auto,"
    "compiled:exact:linear_solver_threads=0:variable_scaling=False:dynamics_samples=0"
    ":linear_solver_scaling=auto,"
    "compiled:exact:dynamics_samples=0:linear_solver_scaling=auto,"
    "compiled:exact,"
    "compiled:gauss_newton_then_exact,"
    "compiled:gauss_newton_then_exact:dynamics_samples=2,"
    "compiled:gauss_newton,"
    "compiled:limited_memory"
)
#: Quoted from issue #13 (measured by another engineer on this machine kind; not run here).
PEER_REFERENCE = {
    "source": "quoted reference figure from issue #13, not run by this benchmark (see #14)",
    "solver": "Crocoddyl 3.2.1 Box-FDDP, one thread",
    "problem": "Snake Monster tripod walk, flat ground, full dynamics, torque box limits "
    "(friction and joint limits soft, no terrain)",
    "8_steps": {"knots": 168, "solve_s": 0.57, "iterations": 11},
    "25_steps": {"knots": 525, "solve_s": 1.4},
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--steps", type=int, default=8, help="tripod steps (8)")
    parser.add_argument("--knots-per-phase", type=int, default=4, help="knot intervals a phase")
    parser.add_argument("--terrain", default="fractal", help="terrain generator (fractal)")
    parser.add_argument("--amplitude", type=float, default=0.04, help="fractal amplitude [m]")
    parser.add_argument("--step-length", type=float, default=0.1, help="step length [m]")
    parser.add_argument(
        "--levers",
        default=DEFAULT_LEVERS,
        help=f"IPOPT settings KERNELS:HESSIAN[:KEY=VALUE...] ([trajopt] changes), "
        f"comma-separated, the first the baseline ({DEFAULT_LEVERS})",
    )
    parser.add_argument("--rounds", type=int, default=2, help="alternating rounds of levers (2)")
    parser.add_argument("--max-iter", type=int, default=300, help="solver iteration limit")
    parser.add_argument(
        "--sqp-max-iter", type=int, default=30, help="iteration limit of sqpmethod (30)"
    )
    parser.add_argument(
        "--solver-timeout",
        type=float,
        default=600.0,
        help="wall-time limit per solve [s]; each runs in its own process (600)",
    )
    parser.add_argument(
        "--solvers",
        default="ipopt",
        help=f"comma-separated subset of {', '.join(SOLVER_CHOICES)} (ipopt: the levers)",
    )
    parser.add_argument(
        "--fresh-cache",
        action="store_true",
        help="compile the kernels into an empty cache first and report the compile times",
    )


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _options(name: str, lever: str, args: argparse.Namespace) -> Any:
    from hexopt.commands._terrain_options import parse_params
    from hexopt.trajopt.options import TrajoptOptions

    solver_name, _, qp = name.partition("/")
    kernels, _, rest = lever.partition(":")
    hessian, *changes = rest.split(":") if rest else [""]
    table: dict[str, Any] = {
        "solver": solver_name,
        "qp_solver": qp or "qpoases",
        "knots_per_phase": args.knots_per_phase,
        "max_iter": args.sqp_max_iter if solver_name == "sqpmethod" else args.max_iter,
        "kernels": kernels or "compiled",
        "hessian": hessian or "exact",
        "diagnose": False,
    }
    for key, value in parse_params(changes).items():  # "variable_scales.force" -> nested table
        outer, _, inner = key.partition(".")
        if inner:
            table.setdefault(outer, {})[inner] = value
        else:
            table[key] = value
    return TrajoptOptions.from_dict(table, source=f"--levers {lever}")


def _one_solve(name: str, lever: str, plan: Any, terrain: Any, robot: Any, args: Any) -> dict:
    from hexopt.io.trajectory_file import write_trajectory
    from hexopt.trajopt.optimize import finish, prepare_problem
    from hexopt.trajopt.solvers import make_solver, run_solver
    from hexopt.verify import verify_trajectory

    options = _options(name, lever, args)
    prepared = prepare_problem(plan, terrain, robot, options)
    try:
        solver, setup = make_solver(prepared.nlp, options)
    except Exception as error:  # noqa: BLE001 - a back-end that cannot run is a result
        return {"skipped": f"{type(error).__name__}: {str(error).splitlines()[0]}"}
    out = run_solver(solver, prepared.nlp, options, setup)
    cpu = out.solve_cpu_time
    result = finish(prepared, out, robot, terrain, options)
    with tempfile.TemporaryDirectory() as folder:
        path = write_trajectory(Path(folder) / "trajectory.npz", result.trajectory)
        report = verify_trajectory(path, robot=robot)
    stats = out.stats
    fn_wall = sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_"))
    fn_cpu = sum(v for k, v in stats.items() if k.startswith("t_proc_nlp_"))
    return {
        "status": out.status,
        "converged": result.converged,
        "verified": report.passed,
        "failed_checks": [c.name for c in report.failed],
        "iterations": out.iterations,
        "build_s": sum(prepared.times.values()),
        "compile_s": prepared.nlp.compile_times,
        "setup_s": setup,
        "solve_s": out.solve_time,
        "solve_cpu_s": cpu,
        "function_s": fn_wall,
        "function_cpu_s": fn_cpu,
        "solver_s": out.solve_time - fn_wall,
        "solver_cpu_s": cpu - fn_cpu,
        "objective": out.objective,
        "gauss_newton_violation_at_switch": out.stats.get("gauss_newton_violation_at_switch"),
        "gauss_newton_restarted_after": out.stats.get("gauss_newton_restarted_after"),
        "peak_rss_mb": _peak_rss_mb(),
        "n_variables": int(prepared.nlp.w0.size),
        "n_constraints": int(prepared.nlp.lbg.size),
    }


def _worker(queue: Any, name: str, lever: str, plan: Any, terrain: Any, args: Any) -> None:
    from hexopt.robot import load_robot

    try:
        queue.put(_one_solve(name, lever, plan, terrain, load_robot("snake_monster"), args))
    except Exception as error:  # noqa: BLE001 - reported as the solve's result
        queue.put({"error": f"{type(error).__name__}: {error}"})


def _in_subprocess(name: str, lever: str, plan: Any, terrain: Any, args: Any) -> dict:
    """Run one solve in a forked process so that a hanging back-end can be stopped."""
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_worker, args=(queue, name, lever, plan, terrain, args))
    process.start()
    try:
        return queue.get(timeout=args.solver_timeout)
    except queue_module.Empty:
        return {"timed_out": f"no result within {args.solver_timeout:.0f} s"}
    finally:
        if process.is_alive():
            process.kill()
        process.join()


MEDIAN_KEYS = ("solve_s", "solve_cpu_s", "function_s", "function_cpu_s", "solver_s",
               "solver_cpu_s", "iterations", "setup_s")  # fmt: skip


def _lever_summary(lever: str, runs: list[dict]) -> dict:
    good = [r for r in runs if "solve_s" in r]
    out: dict[str, Any] = {"lever": lever, "runs": runs}
    if good:
        out |= {f"{k}_median": statistics.median(r[k] for r in good) for k in MEDIAN_KEYS}
        out["all_converged_and_verified"] = all(r["converged"] and r["verified"] for r in good)
    return out


def _ratios(levers: list[dict]) -> list[dict]:
    base = levers[0]
    rows = []
    for lever in levers:
        row: dict[str, Any] = {"lever": lever["lever"], "against": base["lever"]}
        for key in MEDIAN_KEYS:
            k = f"{key}_median"
            if k in lever and k in base and base[k]:
                row[key] = round(lever[k] / base[k], 3)
        rows.append(row)
    return rows


def _print_table(levers: list[dict], ratios: list[dict], knots: int) -> None:
    print(f"{'lever':50s} {'iter':>5s} {'setup s':>7s} {'solve s':>8s} {'cpu s':>7s} "
          f"{'fn cpu':>7s} {'solver cpu':>10s} {'wall ratio':>10s} {'cpu ratio':>9s} ok",
          file=sys.stderr)  # fmt: skip
    for lever, ratio in zip(levers, ratios, strict=True):
        if "solve_s_median" not in lever:
            print(f"{lever['lever']:50s} no result: {lever['runs'][0]}", file=sys.stderr)
            continue
        print(f"{lever['lever']:50s} {lever['iterations_median']:5.0f} "
              f"{lever['setup_s_median']:7.2f} {lever['solve_s_median']:8.2f} "
              f"{lever['solve_cpu_s_median']:7.2f} "
              f"{lever['function_cpu_s_median']:7.2f} {lever['solver_cpu_s_median']:10.2f} "
              f"{ratio.get('solve_s', float('nan')):10.3f} "
              f"{ratio.get('solve_cpu_s', float('nan')):9.3f} "
              f"{lever['all_converged_and_verified']}", file=sys.stderr)  # fmt: skip
    peer = PEER_REFERENCE["8_steps"]
    print(f"peer (quoted from issue #13, not run here): {PEER_REFERENCE['solver']}, "
          f"{peer['knots']} knots, {peer['solve_s']} s, {peer['iterations']} iterations, flat "
          f"ground; ours: {knots} knots on rough terrain", file=sys.stderr)  # fmt: skip


def run(args: argparse.Namespace) -> dict:
    """Run the benchmark; returns the figures per lever and solver, and the ratios."""
    import os

    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    params: dict[str, Any] = {"length": 2.0, "width": 1.2, "seed": 0, "flat_start": 0.1}
    if args.terrain == "fractal":
        params["amplitude"] = args.amplitude
    terrain = make_terrain(args.terrain, **params)
    plan = tripod_walk_plan(robot, terrain, args.steps, args.step_length)
    knots = args.steps * args.knots_per_phase + 1
    out: dict[str, Any] = {
        "problem": {
            "robot": robot.name,
            "terrain": terrain.name,
            "steps": args.steps,
            "knots_per_phase": args.knots_per_phase,
            "knots": knots,
            "duration_s": plan.duration,
        },  # fmt: skip
        "note": "machine shared with other jobs while measured: compare the ratios (CPU ones "
        "are the least disturbed), not the absolute times",
        "peer_reference": PEER_REFERENCE,
    }
    names = [s.strip() for s in args.solvers.split(",") if s.strip()]
    lever_names = [s.strip() for s in args.levers.split(",") if s.strip()]
    if args.fresh_cache:
        with tempfile.TemporaryDirectory() as folder:
            previous = os.environ.get("HEXOPT_CACHE_DIR")
            os.environ["HEXOPT_CACHE_DIR"] = folder
            try:
                fresh = [_in_subprocess("ipopt", lv, plan, terrain, args)
                         for lv in lever_names if lv.startswith("compiled")]  # fmt: skip
            finally:
                if previous is None:
                    del os.environ["HEXOPT_CACHE_DIR"]
                else:
                    os.environ["HEXOPT_CACHE_DIR"] = previous
        out["fresh_cache_compile_s"] = [r.get("compile_s") for r in fresh]
    if "ipopt" in names:
        runs: dict[str, list[dict]] = {lever: [] for lever in lever_names}
        for _ in range(args.rounds):
            for lever in lever_names:
                runs[lever].append(_in_subprocess("ipopt", lever, plan, terrain, args))
                print(json.dumps({lever: runs[lever][-1]}, default=str), file=sys.stderr)
        levers = [_lever_summary(lever, runs[lever]) for lever in lever_names]
        out["ipopt_levers"] = levers
        out["ipopt_ratios"] = _ratios(levers)
        _print_table(levers, out["ipopt_ratios"], knots)
    others = []
    for name in (n for n in names if n != "ipopt"):
        others.append({"solver": name, **_in_subprocess(name, "", plan, terrain, args)})
        print(json.dumps(others[-1], default=str), file=sys.stderr, flush=True)  # progress
    out["other_solvers"] = others
    return out
