"""The facts of a run: the summary ``hexopt plan`` prints and the ``report.json`` it writes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.benchmarking import machine_facts
from hexopt.pipeline.replay_stage import VERDICTS, replay_note, replay_verdict

if TYPE_CHECKING:
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.pipeline.problem import Problem
    from hexopt.pipeline.result import PlanResult, WrittenRun
    from hexopt.pipeline.trajectory import TrajectoryOutcome
    from hexopt.robot.robot import Robot
    from hexopt.terrain.heightmap import HeightMap

REPORT_FORMAT = "hexopt-plan-report/1"


@dataclass(frozen=True)
class StageTime:
    """Wall time of one stage [s] and a one-line note of what it produced."""

    name: str
    seconds: float
    note: str = ""


def count_steps(plan: Any) -> int:
    """Count the footholds a plan places (one per swing leg per phase)."""
    return int(sum(len(phase.swing_legs) for phase in plan.phases))


def solver_facts(result: Any) -> dict[str, Any]:
    """Collect the scalar solver statistics of a result (name, status, iterations, times)."""
    facts: dict[str, Any] = {}
    for name in (
        "solver",
        "status",
        "converged",
        "iterations",
        "objective",
        "build_time",
        "solve_time",
    ):
        value = getattr(result, name, None)
        if isinstance(value, (bool, int, float, str, np.generic)):
            facts[name] = value.item() if isinstance(value, np.generic) else value
    function_time = getattr(result, "function_time", None)
    if function_time is not None and "solve_time" in facts:
        facts["function_time"] = function_time
        facts["solver_time"] = max(0.0, facts["solve_time"] - function_time)
    return facts


def json_safe(value: Any) -> Any:
    """``value`` with everything JSON cannot hold turned into numbers, lists or strings."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def trajectory_summary(
    outcome: TrajectoryOutcome, replay: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The verdict of a trajectory: solver facts, converged, verified, replay, verdict.

    ``replay`` is the replay's figures (``ReplayOutcome.to_dict()``), None when not replayed;
    it decides between ``verified-walks`` and ``verified-fails-in-simulation``.
    """
    converged, verified = outcome.converged, outcome.verified
    verdict = (
        "verified"
        if converged and verified
        else ("not-converged" if not converged else "verification-failed")
    )
    verdict = replay_verdict(verdict, None if replay is None else bool(replay["walks"]))
    return {
        "solver": solver_facts(outcome.result),
        "converged": converged,
        "verified": verified,
        "replay": replay,
        "verdict": verdict,
    }


def run_summary(
    problem: Problem,
    terrain: HeightMap,
    robot: Robot,
    plan: FootstepPlan,
    outcome: TrajectoryOutcome,
    replay: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Summarise a run: route, distance [m], phases, steps, walking time [s], and the verdict.

    The verdict's keys are :func:`trajectory_summary`'s (solver, converged, verified, replay,
    verdict).
    """
    start = np.array([problem.start.x, problem.start.y])
    goal = np.array([problem.goal.x, problem.goal.y])
    end = np.array(plan.phases[-1].body.position[:2]) if plan.phases else start
    return {
        "problem": problem.name,
        "robot": robot.name,
        "terrain": terrain.name,
        "start": start.tolist(),
        "goal": goal.tolist(),
        "distance": float(np.linalg.norm(goal - start)),
        "distance_travelled": float(np.linalg.norm(end - start)),
        "phases": len(plan.phases),
        "steps": count_steps(plan),
        "duration": float(plan.duration),
        **trajectory_summary(outcome, replay),
    }


def run_report(
    problem: Problem | None,
    summary: dict[str, Any],
    stages: Sequence[StageTime],
    outcome: TrajectoryOutcome,
) -> dict[str, Any]:
    """Build ``report.json`` (``hexopt plan`` and ``hexopt optimize`` alike).

    Keys: ``format``, ``passed`` (converged and verified), ``trajectory`` (the file's name),
    ``problem`` (None for ``hexopt optimize``), ``summary``, ``stages`` (name, seconds, note),
    ``solver`` (statistics), ``verification`` (every check) and ``machine``.
    """
    about = None
    if problem is not None:
        about = {
            "name": problem.name,
            "path": str(problem.path),
            "description": problem.description,
        }
    return json_safe(
        {
            "format": REPORT_FORMAT,
            "passed": outcome.passed,
            "trajectory": outcome.file_name,
            "problem": about,
            "summary": summary,
            "stages": [{"name": s.name, "seconds": s.seconds, "note": s.note} for s in stages],
            "solver": {**outcome.result.to_dict(), **solver_facts(outcome.result)},
            "verification": outcome.verification.to_dict(),
            "machine": machine_facts(),
        }
    )


def _solve_split(solver: dict[str, Any]) -> str:
    """`` in 68.0 s (40.1 s NLP functions, 27.9 s solver)`` when the split is known, else ``""``."""
    if "function_time" not in solver:
        return ""
    return (
        f" in {solver['solve_time']:.1f} s ({solver['function_time']:.1f} s NLP functions, "
        f"{solver['solver_time']:.1f} s solver)"
    )


def format_summary(result: PlanResult, written: WrittenRun | None = None) -> str:
    """Format the one-screen summary ``hexopt plan`` prints (route, plan, times, verdict)."""
    s = result.summary if written is None else written.summary
    stages = result.stages if written is None else written.stages
    solver = s["solver"]
    lines = [
        f"problem    {s['problem']}  ({s['robot']} on {str(s['terrain']).split('(')[0]})",
        f"route      ({s['start'][0]:.2f}, {s['start'][1]:.2f}) -> ({s['goal'][0]:.2f}, "
        f"{s['goal'][1]:.2f}) m: {s['distance']:.2f} m, body moved {s['distance_travelled']:.2f} m",
        f"plan       {s['phases']} phases, {s['steps']} steps, {s['duration']:.2f} s of walking",
        f"solver     {solver.get('solver', '?')}: {solver.get('status', '?')}, "
        f"{solver.get('iterations', '?')} iterations{_solve_split(solver)}",
        "stages     " + ", ".join(f"{t.name} {t.seconds:.2f} s" for t in stages),
        f"total      {sum(t.seconds for t in stages):.2f} s",
    ]
    failed = [c.name for c in result.verification.failed]
    checks = len(result.verification.to_dict().get("checks", [])) or "all"
    lines.append(
        "verify     "
        + ("passed " + f"({checks} checks)" if not failed else "FAILED: " + ", ".join(failed))
    )
    if result.replay is not None:
        renderer = None if written is None or written.replay is None else written.replay.video
        video = f"; replay.gif rendered by {renderer}" if renderer else ""
        lines.append(f"replay     {replay_note(result.replay)} (MuJoCo, ff+pd{video})")
    if written is not None:
        lines.append(f"output     {written.out_dir}/ ({', '.join(written.files)})")
    verdict = VERDICTS[result.verdict]
    lines.append(f"verdict    {verdict}")
    return "\n".join(lines)
