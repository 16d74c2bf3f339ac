"""The solver process of one run: ``python -m hexopt.comparison.solver_process SPEC OUT``.

Each run solves in a process of its own (:mod:`hexopt.comparison.run_task` starts it, with a
wall-time limit), so a solver that hangs or crashes costs only its run, and a peer can run in
another Python environment. Steps: load the problem file, build its terrain, robot, cost map
and footstep plan (deterministic: every configuration of a problem gets the same plan, whose
digest is recorded), solve with the configuration, write ``OUT/trajectory.npz`` and
``OUT/facts.json``. Judging the trajectory is not done here: the parent verifies the file.

The process exits when its parent dies (a killed Dask worker leaves no orphan solver).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

from hexopt.comparison.configurations import SolverConfiguration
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


def solve(configuration: SolverConfiguration, problem_path: Path, out_dir: Path) -> dict[str, Any]:
    """Solve one problem with one configuration; write the trajectory; return the facts."""
    from hexopt.io.trajectory_file import write_trajectory

    start = time.perf_counter()
    problem, terrain, robot, plan = build_plan(problem_path, out_dir)
    facts: dict[str, Any] = {"plan_id": plan_digest(plan), "plan_s": time.perf_counter() - start}
    options = configuration.trajopt_options(problem.trajopt)
    if configuration.kind == "peer":
        from hexopt.comparison.peers.solve import solve_with_peer

        peer = solve_with_peer(
            configuration.overrides["peer"], plan, terrain, robot, options, options.max_iter
        )
        trajectory = peer.trajectory
        violation = max(peer.stats.get("max_gap", 0.0), peer.stats.get("constraint_norm", 0.0))
        facts |= {
            "status": peer.status, "converged": peer.converged, "iterations": peer.iterations,
            "objective": peer.objective, "solve_s": peer.solve_s, "build_s": peer.build_s,
            "function_s": None, "max_violation": violation,
        }  # fmt: skip
    else:
        from hexopt.trajopt.optimize import optimize_plan

        result = optimize_plan(plan, terrain, robot, options)
        trajectory = result.trajectory
        facts |= {
            "status": result.status, "converged": result.converged,
            "iterations": result.iterations, "objective": result.objective,
            "solve_s": result.solve_time, "build_s": result.build_time,
            "function_s": result.function_time,
            "max_violation": max((v.relative for v in result.violations), default=0.0),
        }  # fmt: skip
    write_trajectory(out_dir / "trajectory.npz", trajectory)
    facts["robot"] = problem.robot.spec
    return facts


def main(argv: list[str]) -> int:
    """Entry point: ``SPEC.json OUT_DIR``."""
    _exit_with_parent()
    spec = json.loads(Path(argv[0]).read_text())
    out_dir = Path(argv[1])
    configuration = SolverConfiguration(**spec["configuration"])
    facts = solve(configuration, Path(spec["problem"]), out_dir)
    write_json_atomic(out_dir / "facts.json", facts)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
