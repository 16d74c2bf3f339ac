"""Benchmark of receding-horizon windows against one NLP: straight routes of 1.5, 3 and 6 m.

For every route length (``--lengths``) a fractal terrain of its own (``--terrain``, seed 0) is
generated and a straight Snake Monster tripod walk planned on it
(:func:`hexopt.trajopt.standard_plans.tripod_walk_plan`); then the whole-body NLP is solved

* ``one-shot``: one NLP over the whole plan (``window_phases = 0``),
* ``windows``: overlapping, warm-started windows of ``--window-phases`` phases overlapping by
  ``--overlap-phases`` (:mod:`hexopt.trajopt.receding`), stitched into one trajectory,

each in its own forked process (nothing cached in memory between them; the compiled kernels come
from the disk cache), with a process-CPU cap (``--max-cpu``): past it the solve is stopped after
its current iteration (the Ctrl-C path) and reported as capped, never as a result. Every
trajectory is verified as one by :func:`hexopt.pipeline.trajectory.verify_result`.

Reported per length and mode: the NLP's solve time (wall and process CPU, summed over the
windows), transcription + solver set-up time, iterations (per window too), convergence and
verification; and, in the same job, the ratios of each length's times to the shortest route's
next to the ratio of the distances, so that linear growth reads as ``time ratio ≈ distance
ratio``. Run with ``hexopt bench receding``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import queue as queue_module
import signal
import sys
import time
from typing import Any

DESCRIPTION = "receding-horizon windows vs one NLP: 1.5 / 3 / 6 m tripod walks on fractal ground"
MODES = ("one-shot", "windows")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--lengths", default="1.5,3,6", help="route lengths [m] (1.5,3,6)")
    parser.add_argument("--modes", default=",".join(MODES), help="one-shot,windows")
    parser.add_argument("--step-length", type=float, default=0.1, help="step length [m] (0.1)")
    parser.add_argument("--knots-per-phase", type=int, default=4, help="knot intervals a phase")
    parser.add_argument("--window-phases", type=int, default=8, help="phases a window (8)")
    parser.add_argument("--overlap-phases", type=int, default=3, help="phases of overlap (3)")
    parser.add_argument("--terrain", default="fractal", help="terrain generator (fractal)")
    parser.add_argument("--amplitude", type=float, default=0.03, help="fractal amplitude [m]")
    parser.add_argument(
        "--max-cpu",
        type=float,
        default=900.0,
        help="process CPU time [s] after which a solve is stopped and reported capped (900)",
    )


def _capped_iterations(cap_s: float) -> tuple[Any, dict[str, Any]]:
    """An ``on_iteration`` that asks the solver to stop (SIGINT) once ``cap_s`` CPU is used."""
    state: dict[str, Any] = {"start": time.process_time(), "iterations": 0, "capped": False}

    def on_iteration(k: int) -> None:
        state["iterations"] = k
        if not state["capped"] and time.process_time() - state["start"] > cap_s:
            state["capped"] = True
            os.kill(os.getpid(), signal.SIGINT)  # the solver stops after this iteration

    return on_iteration, state


def _one_run(mode: str, plan: Any, terrain: Any, args: argparse.Namespace) -> dict[str, Any]:
    from hexopt.pipeline.trajectory import verify_result
    from hexopt.robot import load_robot
    from hexopt.trajopt.optimize import optimize_plan
    from hexopt.trajopt.options import TrajoptOptions

    robot = load_robot("snake_monster")
    windows = mode == "windows"
    options = TrajoptOptions(
        knots_per_phase=args.knots_per_phase,
        window_phases=args.window_phases if windows else 0,
        overlap_phases=args.overlap_phases,
        diagnose=False,
    )
    on_iteration, state = _capped_iterations(args.max_cpu)
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        result = optimize_plan(plan, terrain, robot, options, on_iteration=on_iteration)
    except KeyboardInterrupt:
        if not state["capped"]:
            raise
        return {
            "capped": f"stopped at the CPU cap of {args.max_cpu:.0f} s after iteration "
            f"{state['iterations']} (of the window being solved), no result",
            "cpu_s": time.process_time() - cpu,
            "wall_s": time.perf_counter() - wall,
        }
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    verified = time.perf_counter()
    outcome = verify_result(result, robot, options)
    times = result.times
    out = {
        "status": result.status,
        "converged": result.converged,
        "verified": outcome.verified,
        "failed_checks": [c.name for c in outcome.verification.failed],
        "iterations": result.iterations,
        "solve_s": times.get("solve", float("nan")),
        "build_setup_s": sum(times.get(k, 0.0) for k in ("schedule", "guess", "build", "setup")),
        "optimize_wall_s": wall,
        "optimize_cpu_s": cpu,
        "verify_s": time.perf_counter() - verified,
        "knots": int(result.trajectory.knots.n),
    }
    if windows:
        out["windows"] = [
            {"phases": [w.window.first_phase, w.window.end_phase], "iterations": w.iterations,
             "solve_s": round(w.times.get("solve", float("nan")), 3), "converged": w.converged}
            for w in result.windows  # type: ignore[attr-defined]
        ]  # fmt: skip
        out["seams_passed"] = all(s.passed for s in result.seams)  # type: ignore[attr-defined]
    return out


def _worker(queue: Any, mode: str, plan: Any, terrain: Any, args: Any) -> None:
    try:
        queue.put(_one_run(mode, plan, terrain, args))
    except Exception as error:  # noqa: BLE001 - reported as the run's result
        queue.put({"error": f"{type(error).__name__}: {error}"})


def _in_subprocess(mode: str, plan: Any, terrain: Any, args: argparse.Namespace) -> dict:
    """Run one mode in a forked process (its own memory, a hard wall-time stop at 3x the cap)."""
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    process = context.Process(target=_worker, args=(queue, mode, plan, terrain, args))
    process.start()
    try:
        return queue.get(timeout=3.0 * args.max_cpu + 300.0)
    except queue_module.Empty:
        return {"timed_out": f"no result within {3.0 * args.max_cpu + 300.0:.0f} s wall"}
    finally:
        if process.is_alive():
            process.kill()
        process.join()


def _ratios(rows: list[dict], lengths: list[float]) -> list[dict]:
    """Per mode: each length's times over the shortest route's, beside the distance ratio."""
    out = []
    for mode in {r["mode"] for r in rows}:
        runs = {r["length_m"]: r for r in rows if r["mode"] == mode}
        base = runs.get(lengths[0], {})
        for length in lengths:
            run = runs.get(length, {})
            row: dict[str, Any] = {"mode": mode, "length_m": length,
                                   "distance_ratio": round(length / lengths[0], 3)}  # fmt: skip
            for key in ("solve_s", "optimize_cpu_s", "optimize_wall_s", "iterations"):
                if key in run and base.get(key):
                    row[f"{key}_ratio"] = round(run[key] / base[key], 3)
            out.append(row)
    return sorted(out, key=lambda r: (r["mode"], r["length_m"]))


def _print_table(rows: list[dict], ratios: list[dict]) -> None:
    print(f"{'mode':9s} {'m':>4s} {'knots':>5s} {'iter':>5s} {'solve s':>8s} {'cpu s':>8s} "
          f"{'cpu/1.5m':>8s} {'dist':>5s} ok", file=sys.stderr)  # fmt: skip
    by_key = {(r["mode"], r["length_m"]): r for r in ratios}
    for row in rows:
        ratio = by_key.get((row["mode"], row["length_m"]), {})
        if "solve_s" not in row:
            print(f"{row['mode']:9s} {row['length_m']:4.1f} no result: "
                  f"{row.get('capped') or row.get('error') or row.get('timed_out')}",
                  file=sys.stderr)  # fmt: skip
            continue
        print(f"{row['mode']:9s} {row['length_m']:4.1f} {row['knots']:5d} {row['iterations']:5d} "
              f"{row['solve_s']:8.1f} {row['optimize_cpu_s']:8.1f} "
              f"{ratio.get('optimize_cpu_s_ratio', float('nan')):8.2f} "
              f"{ratio['distance_ratio']:5.1f} {row['converged'] and row['verified']}",
              file=sys.stderr)  # fmt: skip


def run(args: argparse.Namespace) -> dict:
    """Run the benchmark; returns the figures per length and mode, and the ratios."""
    import json

    from hexopt.progress import progress_bar
    from hexopt.robot import load_robot
    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    lengths = sorted(float(x) for x in args.lengths.split(",") if x.strip())
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    advance = args.step_length / 2.0  # body advance per tripod phase [m]
    rows: list[dict] = []
    bar = progress_bar(total=len(lengths) * len(modes), desc="receding bench", unit="solve")
    for length in lengths:
        params: dict[str, Any] = {"length": length + 1.2, "width": 1.2, "seed": 0}
        if args.terrain == "fractal":
            params["amplitude"] = args.amplitude
        terrain = make_terrain(args.terrain, **params)
        plan = tripod_walk_plan(robot, terrain, round(length / advance), args.step_length)
        for mode in modes:
            bar.set_postfix_str(f"{mode} {length:g} m")
            row = {"mode": mode, "length_m": length, "phases": len(plan.phases),
                   **_in_subprocess(mode, plan, terrain, args)}  # fmt: skip
            rows.append(row)
            print(json.dumps(row, default=str), file=sys.stderr, flush=True)
            bar.update()
    bar.close()
    ratios = _ratios(rows, lengths)
    _print_table(rows, ratios)
    return {
        "problem": {
            "robot": robot.name,
            "terrain": f"{args.terrain} (amplitude {args.amplitude} m, seed 0), one per length",
            "step_length_m": args.step_length,
            "knots_per_phase": args.knots_per_phase,
            "window_phases": args.window_phases,
            "overlap_phases": args.overlap_phases,
            "max_cpu_s": args.max_cpu,
        },
        "note": "machine shared with other jobs while measured: compare the ratios (CPU ones "
        "are the least disturbed), not the absolute times; each solve ran in its own process",
        "runs": rows,
        "ratios": ratios,
    }
