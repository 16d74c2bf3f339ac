"""Run a problem end to end: terrain → cost map → footsteps → trajectory NLP → verification.

:func:`run_problem` is what ``hexopt plan`` calls. Every stage is a plain call into its package;
this module only sequences them, times them, checks the inputs that would otherwise fail deep
inside a stage (start or goal off the map), and writes the outputs so that nothing is ever
half-written: everything goes to a temporary folder next to the output folder and is moved into
place at the end. A trajectory that did not converge or failed verification is written as
``trajectory.rejected.npz`` (never ``trajectory.npz``) next to a report saying why.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.errors import ConfigError, TerrainError
from hexopt.io.atomic import write_json_atomic
from hexopt.io.problem import GoalRegion, Problem
from hexopt.pipeline.footsteps import plan_problem_footsteps
from hexopt.pipeline.outputs import prepare_output, publish, staging_dir
from hexopt.pipeline.plausibility import check_heights
from hexopt.pipeline.replay_stage import (
    check_replay_possible,
    replay_note,
    replay_stage,
    replay_verdict,
)
from hexopt.pipeline.report import (
    StageTime,
    count_steps,
    run_report,
    run_summary,
    solver_facts,
)
from hexopt.progress import elapsed_bar

PICTURE_LEVELS = ("all", "static", "none")


@dataclass(frozen=True)
class PipelineResult:
    """Everything one run produced.

    Attributes:
        problem: The problem as run (after ``--terrain``/``--goal`` overrides).
        out_dir: Folder the files were written to.
        files: Names of the files written, inside ``out_dir``.
        stages: Time of each stage, in order.
        converged: The trajectory NLP converged.
        verified: The written trajectory passed every verification check.
        summary: The facts printed by ``hexopt plan`` (distance, steps, solver, verdict).
        plan: The footstep plan.
        trajopt: The optimiser's result object.
        verification: The verification report (None when the NLP produced no trajectory).

    """

    problem: Problem
    out_dir: Path
    files: tuple[str, ...]
    stages: tuple[StageTime, ...]
    converged: bool
    verified: bool
    summary: dict[str, Any]
    plan: Any = None
    trajopt: Any = None
    verification: Any = None
    replay: Any = None

    @property
    def ok(self) -> bool:
        """Converged, verified and (if replayed) walks: the outcomes ``hexopt plan`` exits 0 for."""
        return self.verdict in ("verified", "verified-walks")

    @property
    def verdict(self) -> str:
        """One word of the outcome (the keys of :data:`~hexopt.pipeline.replay_stage.VERDICTS`).

        ``verified-walks``, ``verified`` (not replayed), ``verified-fails-in-simulation``,
        ``not-converged`` or ``verification-failed``.
        """
        if not self.converged:
            return "not-converged"
        if not self.verified:
            return "verification-failed"
        return replay_verdict("verified", None if self.replay is None else self.replay.walks)


@dataclass
class _Clock:
    """Times stages and reports them on ``echo``."""

    echo: Callable[[str], None]
    total: int
    stages: list[StageTime] = field(default_factory=list)
    ticking: bool = False
    show: Callable[[str], None] = lambda text: None  # status of the running stage's line

    @contextmanager
    def stage(self, name: str, *, tick: bool = False) -> Iterator[dict[str, str]]:
        """Time a stage; with ``tick`` (and ``ticking``) show its elapsed time while it runs."""
        note: dict[str, str] = {"note": ""}
        self.echo(f"[{len(self.stages) + 1}/{self.total}] {name} ...")
        start = time.perf_counter()
        with elapsed_bar(name, enabled=tick and self.ticking) as show:
            self.show = show
            try:
                yield note
            finally:
                self.show = lambda text: None
        seconds = time.perf_counter() - start
        self.stages.append(StageTime(name, seconds, note["note"]))
        extra = f"  {note['note']}" if note["note"] else ""
        self.echo(f"      {name} done in {seconds:.2f} s{extra}")


# --- problem overrides and input checks --------------------------------------------------------


def customise_problem(
    problem: Problem,
    *,
    terrain_file: str | Path | None = None,
    terrain_options: dict[str, Any] | None = None,
    goal: tuple[float, float] | None = None,
    out_dir: str | Path | None = None,
) -> Problem:
    """Apply the command line's overrides to a problem.

    Args:
        problem: The problem file's content.
        terrain_file: A terrain file (``.npz``, ``.npy``, grayscale image) replacing
            ``[terrain]``; relative to the working directory.
        terrain_options: ``resolution`` [m/cell], ``height_range`` [m] and ``origin`` [m] for
            files that do not carry them (``.npy``, images).
        goal: New goal centre (x, y) [m]; the tolerance of the file is kept.
        out_dir: New output folder.

    Raises:
        ConfigError: ``goal`` is not two finite numbers.

    """
    if terrain_file is not None:
        problem = problem.with_terrain_file(terrain_file)
        if terrain_options:
            table = dict(problem.terrain.table) | {
                k: list(v) if isinstance(v, tuple) else v
                for k, v in terrain_options.items()
                if v is not None
            }
            problem = replace(problem, terrain=replace(problem.terrain, table=table))
    if goal is not None:
        gx, gy = (float(v) for v in goal)
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ConfigError("goal", goal, "must be two finite numbers X Y [m]")
        problem = replace(problem, goal=GoalRegion(gx, gy, problem.goal.tolerance, None))
    if out_dir is not None:
        problem = replace(problem, output_dir=Path(out_dir))
    return problem


def standing_feet(robot: Any) -> np.ndarray:
    """``[n_feet, 2]`` horizontal positions [m] of the standing robot's feet in its base frame."""
    feet = robot.nominal_feet_in_base
    feet = np.asarray(feet() if callable(feet) else feet, dtype=float)
    return feet[:, :2]


def footprint_margins(feet_xy: np.ndarray, yaw: float) -> tuple[float, float]:
    """Half-extents ``(along x, along y)`` [m] of the feet turned by ``yaw`` [rad] in the world."""
    c, s = math.cos(yaw), math.sin(yaw)
    world = feet_xy @ np.array([[c, s], [-s, c]])
    return float(np.max(np.abs(world[:, 0]))), float(np.max(np.abs(world[:, 1])))


def check_endpoints(terrain: Any, problem: Problem, feet_xy: np.ndarray) -> None:
    """Fail early, with the reason, when the robot cannot stand at the start or the goal.

    Every foot of the standing robot (``feet_xy`` [m] in its base frame, turned by the start
    yaw, or the goal yaw when given) must be on the map when its body is at the start or at the
    goal centre.

    Raises:
        TerrainError: a point is off the map or too close to its edge; the message names the
            point, the map's extent and the room the robot needs.

    """
    x0, x1, y0, y1 = terrain.extent
    goal_yaw = problem.start.yaw if problem.goal.yaw is None else problem.goal.yaw
    points = {
        "start": (problem.start.x, problem.start.y, problem.start.yaw),
        "goal": (problem.goal.x, problem.goal.y, goal_yaw),
    }
    for label, (x, y, yaw) in points.items():
        mx, my = footprint_margins(np.asarray(feet_xy, dtype=float), yaw)
        if x - mx < x0 or x + mx > x1 or y - my < y0 or y + my > y1:
            where = "off the map" if not bool(terrain.contains(x, y)) else "too close to its edge"
            if x1 - x0 < 2 * mx or y1 - y0 < 2 * my:
                raise TerrainError(
                    f"the terrain map ({x1 - x0:.3f} m x {y1 - y0:.3f} m) is smaller than the "
                    f"robot's standing footprint ({2 * mx:.3f} m x {2 * my:.3f} m)",
                    hint="use a larger map (more cells or a coarser resolution)",
                )
            raise TerrainError(
                f"the {label} ({x:.3f}, {y:.3f}) m is {where}: the terrain covers "
                f"x in [{x0:.3f}, {x1:.3f}] m, y in [{y0:.3f}, {y1:.3f}] m and the standing "
                f"robot's feet reach {mx:.3f} m along x and {my:.3f} m along y from its body",
                hint=f"move the {label} inside x in [{x0 + mx:.3f}, {x1 - mx:.3f}], "
                f"y in [{y0 + my:.3f}, {y1 - my:.3f}] (--goal X Y) or use a larger map",
            )


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def run_problem(
    problem: Problem,
    *,
    pictures: str = "all",
    progress: bool = True,
    echo: Callable[[str], None] | None = None,
    replay: bool = True,
) -> PipelineResult:
    """Solve ``problem`` end to end and write its outputs to ``problem.output_dir``.

    Files: ``plan.json``, ``report.json``, ``costmap.npz``, ``terrain.npz``, the trajectory
    (``trajectory.npz`` when it converged and verified, else ``trajectory.rejected.npz``) and
    the pictures (``top_view.png``, ``joints.png``, ``forces.png``, ``body.png`` and, with
    ``pictures="all"``, ``walk.gif`` and ``view3d.html``).

    Args:
        problem: A loaded problem (:func:`hexopt.io.problem.load_problem`, then
            :func:`customise_problem` for command-line overrides).
        pictures: ``"all"``, ``"static"`` (PNG only) or ``"none"``.
        progress: Show progress bars of the long stages.
        echo: Where stage lines go (default: stderr).
        replay: Replay the verified trajectory in MuJoCo (``replay.*`` files; the GIF only
            with ``pictures="all"``).

    Raises:
        OutputError: the output folder cannot be written (checked before any work).
        TerrainError: start or goal off the map, heights out of proportion to the robot, or
            (with ``replay``) a terrain the MuJoCo height field cannot represent near the
            footholds (checked before the NLP).
        ConfigError: the gait cannot walk the robot (tripod on unequal sides).
        PlanningError: the footstep search found no way to the goal.
        HexoptError: any stage's input error.

    """
    if pictures not in PICTURE_LEVELS:
        raise ConfigError("pictures", pictures, f"must be one of {', '.join(PICTURE_LEVELS)}")
    out_dir = prepare_output(problem.output_dir)
    say = echo or _stderr
    clock = _Clock(say, total=(7 if pictures != "none" else 6) + int(replay), ticking=progress)
    with clock.stage("terrain") as note:
        terrain = problem.build_terrain()
        note["note"] = f"{terrain.nx} x {terrain.ny} cells at {terrain.resolution * 100:g} cm"
    with clock.stage("robot") as note:
        from hexopt.robot import load_robot
        from hexopt.robot.check import check_gait

        robot = load_robot(problem.robot.spec)
        check_heights(terrain, robot)
        check_gait(robot, problem.gait.type)
        check_endpoints(terrain, problem, standing_feet(robot))
        note["note"] = f"{robot.name}: {len(robot.leg_names)} legs, {robot.mass:.1f} kg"
    with clock.stage("cost map") as note:
        from hexopt.learning import compute_costmap

        costmap = compute_costmap(terrain, model=problem.costmap_model)
        note["note"] = f"model {problem.costmap_model}"
    with clock.stage("footsteps") as note:
        plan = plan_problem_footsteps(problem, terrain, costmap, robot, progress, out_dir)
        note["note"] = f"{len(plan.phases)} phases, {count_steps(plan)} steps"
        if replay:
            check_replay_possible(terrain, plan)
    with clock.stage("trajectory NLP", tick=True) as note:
        from hexopt.trajopt.optimize import optimize_plan

        limit = problem.trajopt.max_iter
        result = optimize_plan(
            plan,
            terrain,
            robot,
            problem.trajopt,
            on_iteration=lambda k: clock.show(f"iteration {k} (limit {limit})"),
        )
        facts = solver_facts(result)
        converged = bool(getattr(result, "converged", False))
        note["note"] = (
            f"{facts.get('solver', '')} {facts.get('status', '')}, "
            f"{facts.get('iterations', '?')} iterations"
        ).strip()
    trajectory = getattr(result, "trajectory", None)
    from hexopt.io.trajectory_file import write_trajectory
    from hexopt.terrain import save_terrain
    from hexopt.viz.gallery import render_pictures

    with staging_dir(out_dir) as staged:
        # Verification reads the file as written, not the optimiser's in-memory result.
        written = None
        if trajectory is not None:
            from hexopt.verify.provenance import stamp

            trajectory = stamp(trajectory, robot, problem.path)  # robot and problem hashes
            written = write_trajectory(staged / "trajectory.unverified.npz", trajectory)
        with clock.stage("verification", tick=True) as note:
            report = None
            if written is not None:
                from hexopt.verify.verify import verify_trajectory

                report = verify_trajectory(written, robot=robot, settings=problem.trajopt)
                failed = [c.name for c in report.failed]
                note["note"] = (
                    "all checks passed" if report.passed else f"FAILED: {', '.join(failed)}"
                )
            else:
                note["note"] = "skipped: the optimiser returned no trajectory"
        verified = bool(report is not None and report.passed)
        if written is not None:
            name = "trajectory.npz" if converged and verified else "trajectory.rejected.npz"
            Path(written).rename(staged / name)
        outcome = None
        if replay:
            with clock.stage("replay in MuJoCo", tick=True) as note:
                if converged and verified:
                    outcome = replay_stage(
                        staged / "trajectory.npz", robot, staged,
                        video=pictures == "all", progress=False,
                    )  # fmt: skip
                    note["note"] = replay_note(outcome)
                else:
                    note["note"] = "skipped: no verified trajectory"
        plan.save(staged / "plan.json")
        costmap.save(staged / "costmap.npz")
        save_terrain(terrain, staged / "terrain.npz")
        if pictures != "none":
            with clock.stage("pictures") as note:
                made = render_pictures(
                    staged,
                    terrain,
                    costmap,
                    plan,
                    trajectory,
                    robot,
                    problem,
                    animated=pictures == "all",
                    progress=progress,
                )
                note["note"] = ", ".join(made)
        summary = run_summary(
            problem, terrain, robot, plan, facts, converged, verified,
            replay=None if outcome is None else outcome.to_dict(),
        )  # fmt: skip
        write_json_atomic(
            staged / "report.json",
            run_report(problem, summary, clock.stages, facts, result, report),
        )
        files = publish(staged, out_dir)
    return PipelineResult(
        problem,
        out_dir,
        files,
        tuple(clock.stages),
        converged,
        verified,
        summary,
        plan,
        result,
        report,
        outcome,
    )
