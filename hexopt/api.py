"""The library's front door: :func:`plan` a problem in memory, then write what you want to keep.

.. code-block:: python

    import hexopt

    result = hexopt.plan("problems/flat.toml", knots_per_phase=4, replay=False)
    print(result.verdict, result.solver["iterations"], result.timings)
    if result.ok:
        result.write("out/flat")                     # what `hexopt plan` writes

    report = hexopt.verify_trajectory(hexopt.load_trajectory("out/flat/trajectory.npz"))
    assert report.passed

:func:`plan` runs the whole pipeline (:mod:`hexopt.pipeline`) and writes nothing; every stage
stays callable alone with typed values: :func:`load_problem`, :func:`load_robot`,
:func:`load_terrain` (a :class:`HeightMap`), :func:`hexopt.learning.compute_costmap`,
:func:`hexopt.footsteps.planner.plan_footsteps`, :func:`optimize_and_verify`,
:func:`verify_trajectory`. ``hexopt plan`` is this function plus :meth:`PlanResult.write`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from hexopt.errors import ConfigError
from hexopt.footsteps.options import PlannerOptions
from hexopt.footsteps.search import Goal
from hexopt.gait.options import GaitOptions
from hexopt.io.terrain_file import load_terrain
from hexopt.io.trajectory_file import Trajectory, load_trajectory
from hexopt.pipeline.problem import Problem, customise_problem, load_problem
from hexopt.pipeline.result import PlanResult, WrittenRun
from hexopt.pipeline.run import run_pipeline
from hexopt.pipeline.trajectory import TrajectoryOutcome, optimize_and_verify
from hexopt.robot import Robot, load_robot
from hexopt.terrain import HeightMap
from hexopt.trajopt.options import TrajoptOptions
from hexopt.verify import VerificationReport, verify_trajectory

#: What ``hexopt`` exports from here (``hexopt._API`` names the same, test_api checks).
__all__ = [
    "HeightMap",
    "PlanResult",
    "Problem",
    "Robot",
    "Trajectory",
    "TrajectoryOutcome",
    "VerificationReport",
    "WrittenRun",
    "load_problem",
    "load_robot",
    "load_terrain",
    "load_trajectory",
    "optimize_and_verify",
    "plan",
    "verify_trajectory",
]

#: The option sections :func:`plan` accepts keyword options of, with their problem attribute.
OPTION_SECTIONS: tuple[tuple[str, type[Any]], ...] = (
    ("trajopt", TrajoptOptions),
    ("planner", PlannerOptions),
    ("gait", GaitOptions),
)


def plan(
    problem: Problem | str | Path,
    *,
    terrain: HeightMap | str | Path | None = None,
    goal: Goal | Sequence[float] | None = None,
    costmap: str | None = None,
    replay: bool = True,
    progress: bool = False,
    echo: Callable[[str], None] | None = None,
    stages_after: int = 0,
    **options: Any,
) -> PlanResult:
    """Plan a whole-body trajectory for a problem, in memory: nothing is written.

    Runs terrain → cost map → footstep search → trajectory NLP → verification (of the
    trajectory as its file would hold it) → MuJoCo replay, as ``hexopt plan`` does; call
    :meth:`PlanResult.write` to write its files. A trajectory that did not converge or failed
    verification is returned, never raised: check :attr:`PlanResult.ok` or
    :attr:`PlanResult.verdict`.

    Args:
        problem: A problem file (``.toml``) or a loaded :class:`Problem`.
        terrain: A :class:`HeightMap`, or a terrain file (``.npz``; for ``.npy`` and images
            load it with :func:`load_terrain` and its ``resolution``/``height_range`` first),
            replacing ``[terrain]``.
        goal: A new goal: a :class:`~hexopt.footsteps.search.Goal`, or ``(x, y)`` [m] keeping
            the problem's tolerance.
        costmap: Foothold cost model replacing ``[costmap] model`` (``"default"``,
            ``"oracle"``, ``"rl"`` or a model file).
        replay: Replay the verified trajectory in MuJoCo (``hexopt plan --no-replay`` is
            ``replay=False``); the replay is :attr:`PlanResult.replay`, its files are written
            by :meth:`PlanResult.write`.
        progress: Show progress bars of the long stages.
        echo: Where the stage lines go (e.g. ``print``; default: nowhere).
        stages_after: Stages you will time on the same ``echo`` after the run, counted in the
            stage lines' total: ``hexopt.pipeline.result.write_stage_count(pictures)`` when you
            then call :meth:`PlanResult.write` with that ``echo`` (as ``hexopt plan`` does).
        **options: Fields of :class:`~hexopt.trajopt.options.TrajoptOptions`,
            :class:`~hexopt.footsteps.options.PlannerOptions` or
            :class:`~hexopt.gait.options.GaitOptions` (e.g. ``knots_per_phase=4``,
            ``solver="fatrop"``, ``beam_width=8``, ``cycle_time=1.0``), replacing the problem's.

    Returns:
        The :class:`PlanResult`: terrain, cost map, footstep plan, trajectory, verification,
        solver facts, stage timings, ``converged``, ``verified``, replay.

    Raises:
        ProblemFileError, InputFileError: the problem or terrain file is bad.
        ConfigError: an unknown option or a value out of range (the message names it).
        TerrainError: start or goal off the map, heights out of proportion to the robot.
        PlanningError: the footstep search found no way to the goal.

    """
    problem = problem if isinstance(problem, Problem) else load_problem(problem)
    heightmap = None
    if isinstance(terrain, HeightMap):
        heightmap = terrain
    elif terrain is not None:
        problem = customise_problem(problem, terrain_file=terrain)
    if isinstance(goal, Goal):
        problem = replace(problem, goal=goal)
    elif goal is not None:
        problem = customise_problem(problem, goal=_pair(goal))
    if costmap is not None:
        problem = replace(problem, costmap_model=costmap)
    problem = with_options(problem, **options)
    return run_pipeline(
        problem,
        terrain=heightmap,
        replay=replay,
        progress=progress,
        echo=echo,
        stages_after=stages_after,
    )


def with_options(problem: Problem, **options: Any) -> Problem:
    """Return ``problem`` with option fields replaced (see :func:`plan`'s ``**options``).

    Raises:
        ConfigError: a name that is no field of any option section, or a value the section
            rejects (each section validates itself when built).

    """
    by_section: dict[str, dict[str, Any]] = {}
    for name, value in options.items():
        section = next((s for s, kind in OPTION_SECTIONS if name in _field_names(kind)), None)
        if section is None:
            accepted = ", ".join(s for s, _ in OPTION_SECTIONS)
            raise ConfigError(
                name,
                value,
                "is not an option of hexopt.plan",
                hint=f"options are fields of the [{accepted}] sections (see the problem-file "
                "reference), or terrain=, goal=, costmap=, replay=, progress=, echo=",
            )
        by_section.setdefault(section, {})[name] = value
    changes = {s: replace(getattr(problem, s), **values) for s, values in by_section.items()}
    return replace(problem, **changes) if changes else problem


def _field_names(kind: type[Any]) -> set[str]:
    return {f.name for f in fields(kind)}


def _pair(goal: Sequence[float]) -> tuple[float, float]:
    values = tuple(goal)
    if len(values) != 2:
        raise ConfigError("goal", goal, "must be (x, y) [m] or a Goal")
    return float(values[0]), float(values[1])
