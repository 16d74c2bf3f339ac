"""What a run produced, in memory (:class:`PlanResult`), and writing it all at once.

:meth:`PlanResult.write` writes exactly what ``hexopt plan`` writes: every file goes into a
temporary folder next to the output folder and is moved into place at the end
(:mod:`hexopt.pipeline.outputs`), so an error never leaves a half-written output.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.errors import ConfigError
from hexopt.io.atomic import write_json_atomic
from hexopt.io.terrain_file import save_terrain
from hexopt.pipeline.clock import StageClock
from hexopt.pipeline.outputs import prepare_output, publish, staging_dir
from hexopt.pipeline.replay_stage import ReplayFiles, ReplayOutcome, replay_verdict
from hexopt.pipeline.report import StageTime, run_report, run_summary, solver_facts
from hexopt.pipeline.trajectory import TrajectoryOutcome

if TYPE_CHECKING:
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.io.trajectory_file import Trajectory
    from hexopt.learning.costmap import CostMap
    from hexopt.pipeline.problem import Problem
    from hexopt.robot.robot import Robot
    from hexopt.terrain.heightmap import HeightMap
    from hexopt.trajopt.optimize import TrajoptResult
    from hexopt.verify.report import VerificationReport

#: ``pictures`` levels of :meth:`PlanResult.write`: everything, PNGs only, or none.
PICTURE_LEVELS = ("all", "static", "none")


def write_stage_count(pictures: str) -> int:
    """The stages :meth:`PlanResult.write` times: the files, then the pictures unless ``"none"``.

    A caller that echoes the run and the write on one stream passes this as the run's
    ``stages_after`` (:func:`hexopt.plan`), so every stage line counts to the same total.
    """
    return 1 + int(pictures != "none")


@dataclass(frozen=True)
class WrittenRun:
    """What :meth:`PlanResult.write` wrote.

    Attributes:
        out_dir: The output folder.
        files: Names of the files written, inside ``out_dir``.
        stages: Time of every stage, the run's and the writing's, in order.
        summary: The summary ``report.json`` holds (with the replay's file names).
        replay: The replay files written (None when not replayed).

    """

    out_dir: Path
    files: tuple[str, ...]
    stages: tuple[StageTime, ...]
    summary: dict[str, Any]
    replay: ReplayFiles | None = None


@dataclass(frozen=True)
class PlanResult:
    """Everything one run of the pipeline produced, in memory (:func:`hexopt.plan`).

    Attributes:
        problem: The problem as run (after overrides).
        terrain: The height map walked on.
        robot: The loaded robot.
        costmap: The foothold cost map.
        plan: The footstep plan.
        outcome: The optimised trajectory and its verification (:mod:`hexopt.pipeline.trajectory`).
        replay: The MuJoCo replay of the verified trajectory (None when not replayed: with
            ``replay=False``, or when the trajectory did not converge or verify).
        stages: Wall time [s] of each stage, in order.

    """

    problem: Problem
    terrain: HeightMap
    robot: Robot
    costmap: CostMap
    plan: FootstepPlan
    outcome: TrajectoryOutcome
    replay: ReplayOutcome | None
    stages: tuple[StageTime, ...]

    @property
    def trajectory(self) -> Trajectory:
        """The optimised trajectory, as its file holds it (also when it was rejected)."""
        return self.outcome.trajectory

    @property
    def verification(self) -> VerificationReport:
        """The verification report of :attr:`trajectory` (``.passed``, ``.failed``)."""
        return self.outcome.verification

    @property
    def trajopt(self) -> TrajoptResult:
        """The optimiser's result (status, iterations, violations, cost terms)."""
        return self.outcome.result

    @property
    def solver(self) -> dict[str, Any]:
        """Solver facts: name, status, converged, iterations, objective, times [s]."""
        return solver_facts(self.outcome.result)

    @property
    def timings(self) -> dict[str, float]:
        """Wall time of each stage [s], by stage name."""
        return {stage.name: stage.seconds for stage in self.stages}

    @property
    def converged(self) -> bool:
        """The trajectory NLP converged."""
        return self.outcome.converged

    @property
    def verified(self) -> bool:
        """The trajectory passed every verification check."""
        return self.outcome.verified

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

    @property
    def ok(self) -> bool:
        """Converged, verified and (if replayed) walks."""
        return self.verdict in ("verified-walks", "verified")

    @property
    def summary(self) -> dict[str, Any]:
        """The facts ``hexopt plan`` prints: route, distance, steps, solver, verdict."""
        replay = None if self.replay is None else self.replay.to_dict()
        return run_summary(self.problem, self.terrain, self.robot, self.plan, self.outcome, replay)

    def write(
        self,
        out_dir: str | Path | None = None,
        *,
        pictures: str = "all",
        progress: bool = False,
        echo: Callable[[str], None] | None = None,
    ) -> WrittenRun:
        """Write what ``hexopt plan`` writes into ``out_dir`` (default: the problem's).

        Files: the trajectory (``trajectory.npz`` when it converged and verified, else
        ``trajectory.rejected.npz``), ``report.json``, ``plan.json``, ``costmap.npz``,
        ``terrain.npz``, the replay's ``replay.npz``/``.json``/``.png`` (and ``replay.gif``
        with ``pictures="all"``) when replayed, and the pictures: ``top_view.png``,
        ``joints.png``, ``forces.png``, ``body.png`` and, with ``pictures="all"``,
        ``walk.gif`` and ``view3d.html``. Stale outputs of an earlier run are removed.

        Args:
            out_dir: The output folder (created if needed).
            pictures: ``"all"``, ``"static"`` (PNG only) or ``"none"``.
            progress: Show a progress bar while rendering the GIF.
            echo: Where the stage lines go (default: nowhere).

        Raises:
            ConfigError: ``pictures`` is not one of :data:`PICTURE_LEVELS`.
            OutputError: the output folder cannot be written.

        """
        if pictures not in PICTURE_LEVELS:
            raise ConfigError("pictures", pictures, f"must be one of {', '.join(PICTURE_LEVELS)}")
        folder = prepare_output(self.problem.output_dir if out_dir is None else out_dir)
        clock = StageClock(
            echo or (lambda line: None),
            total=len(self.stages) + write_stage_count(pictures),
            stages=list(self.stages),
        )
        with staging_dir(folder) as staged:
            replayed = self._write_files(staged, clock, video=pictures == "all")
            if pictures != "none":
                from hexopt.viz.gallery import render_pictures  # matplotlib, plotly: if asked

                with clock.stage("pictures") as note:
                    made = render_pictures(
                        staged, self.terrain, self.costmap, self.plan, self.trajectory,
                        self.robot, self.problem, animated=pictures == "all", progress=progress,
                    )  # fmt: skip
                    note["note"] = ", ".join(made)
            replay = None if self.replay is None else self.replay.to_dict(replayed)
            summary = run_summary(
                self.problem, self.terrain, self.robot, self.plan, self.outcome, replay
            )
            report = run_report(self.problem, summary, clock.stages, self.outcome)
            write_json_atomic(staged / "report.json", report)
            files = publish(staged, folder)
        return WrittenRun(folder, files, tuple(clock.stages), summary, replayed)

    def _write_files(self, staged: Path, clock: StageClock, *, video: bool) -> ReplayFiles | None:
        """The data files (trajectory, replay, plan, cost map, terrain) into ``staged``."""
        with clock.stage("files") as note:
            self.outcome.write(staged)
            replayed = None if self.replay is None else self.replay.write(staged, video=video)
            self.plan.save(staged / "plan.json")
            self.costmap.save(staged / "costmap.npz")
            save_terrain(self.terrain, staged / "terrain.npz")
            note["note"] = ", ".join(sorted(p.name for p in staged.iterdir()))
        return replayed
