"""Run a problem end to end, in memory: terrain → cost map → footsteps → NLP → verification.

:func:`run_pipeline` is what :func:`hexopt.plan` and ``hexopt plan`` call. Every stage is a
plain call into its package; this module only sequences them, times them and checks the inputs
that would otherwise fail deep inside a stage (start or goal off the map). It writes nothing:
:meth:`hexopt.pipeline.result.PlanResult.write` does, all at once.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from typing import TYPE_CHECKING

from hexopt.errors import ConfigError
from hexopt.learning import compute_costmap
from hexopt.pipeline.clock import StageClock
from hexopt.pipeline.footsteps import plan_problem_footsteps
from hexopt.pipeline.plausibility import check_endpoints, check_heights, standing_feet
from hexopt.pipeline.problem import Problem
from hexopt.pipeline.replay_stage import check_replay_possible, replay_in_memory, replay_note
from hexopt.pipeline.report import count_steps
from hexopt.pipeline.result import PlanResult
from hexopt.pipeline.trajectory import optimize_and_verify
from hexopt.robot import load_robot
from hexopt.robot.check import check_gait

if TYPE_CHECKING:
    from hexopt.terrain.heightmap import HeightMap

#: The stages every run times, in order; a run with the replay on adds "replay in MuJoCo".
RUN_STAGES = ("terrain", "robot", "cost map", "footsteps", "trajectory NLP", "verification")


def run_stage_count(replay: bool) -> int:
    """The stages :func:`run_pipeline` times: :data:`RUN_STAGES`, plus the replay if asked."""
    return len(RUN_STAGES) + int(replay)


def run_pipeline(
    problem: Problem,
    *,
    terrain: HeightMap | None = None,
    replay: bool = True,
    progress: bool = False,
    echo: Callable[[str], None] | None = None,
    stages_after: int = 0,
) -> PlanResult:
    """Solve ``problem`` end to end, in memory: nothing is written.

    Stages: terrain, robot, cost map, footsteps, trajectory NLP, verification (of the
    trajectory as its file holds it, :mod:`hexopt.pipeline.trajectory`) and, with ``replay``,
    the MuJoCo replay of a verified trajectory. :meth:`PlanResult.write` writes the outputs.

    Args:
        problem: A loaded problem (:func:`hexopt.pipeline.problem.load_problem`).
        terrain: A height map to use instead of building ``[terrain]``.
        replay: Replay the verified trajectory in MuJoCo (``hexopt plan --no-replay``: False).
        progress: Show progress bars of the long stages.
        echo: Where the stage lines go (default: nowhere).
        stages_after: Stages the caller will time on the same ``echo`` after the run
            (:meth:`PlanResult.write`: :func:`~hexopt.pipeline.result.write_stage_count`),
            counted in the total of the stage lines so that ``[k/N]`` has one ``N`` throughout.

    Raises:
        TerrainError: start or goal off the map, heights out of proportion to the robot, or
            (with ``replay``) a terrain the MuJoCo height field cannot represent near the
            footholds (checked before the NLP).
        ConfigError: the gait cannot walk the robot (tripod on unequal sides).
        PlanningError: the footstep search found no way to the goal (its ``draw_failure``
            draws the furthest state into a folder).
        HexoptError: any stage's input error.
        ConfigError: ``stages_after`` is negative.

    """
    if stages_after < 0:
        raise ConfigError("stages_after", stages_after, "must be >= 0")
    total = run_stage_count(replay) + stages_after
    clock = StageClock(echo or (lambda line: None), total=total, ticking=progress)
    with clock.stage("terrain") as note:
        if terrain is None:
            terrain = problem.build_terrain()
        note["note"] = f"{terrain.nx} x {terrain.ny} cells at {terrain.resolution * 100:g} cm"
    with clock.stage("robot") as note:
        robot = load_robot(problem.robot.spec)
        check_heights(terrain, robot)
        check_gait(robot, problem.gait.type)
        check_endpoints(terrain, problem, standing_feet(robot))
        note["note"] = f"{robot.name}: {len(robot.leg_names)} legs, {robot.mass:.1f} kg"
    with clock.stage("cost map") as note:
        costmap = compute_costmap(terrain, model=problem.costmap_model)
        note["note"] = f"model {problem.costmap_model}"
    with clock.stage("footsteps") as note:
        plan = plan_problem_footsteps(problem, terrain, costmap, robot, progress)
        note["note"] = f"{len(plan.phases)} phases, {count_steps(plan)} steps"
        if replay:
            check_replay_possible(terrain, plan)
    limit = problem.trajopt.max_iter
    window = [""]  # with receding-horizon windows: the last solved window, for the progress line

    def stage(name: str) -> AbstractContextManager[dict[str, str]]:
        return clock.stage(name, tick=True)

    outcome = optimize_and_verify(
        plan,
        terrain,
        robot,
        problem.trajopt,
        problem_file=problem.path,
        on_iteration=lambda k: clock.show(f"{window[0]}iteration {k} (limit {limit})"),
        on_window=lambda line: window.__setitem__(0, line.split(" (")[0] + " done; "),
        stage=stage,
    )
    replayed = None
    if replay:
        with clock.stage("replay in MuJoCo", tick=True) as note:
            if outcome.passed:
                replayed = replay_in_memory(outcome.trajectory, robot)
                note["note"] = replay_note(replayed)
            else:
                note["note"] = "skipped: no verified trajectory"
    return PlanResult(
        problem=problem,
        terrain=terrain,
        robot=robot,
        costmap=costmap,
        plan=plan,
        outcome=outcome,
        replay=replayed,
        stages=tuple(clock.stages),
    )
