"""The replay stage of ``hexopt plan``: does the verified trajectory walk in MuJoCo?

:func:`check_replay_possible` runs right after the footstep search (before the long NLP), so a
terrain the height field cannot represent near the footholds stops the run with a clear error
instead of failing at the end. :func:`replay_in_memory` replays the verified trajectory with
the default controller (``ff+pd``, :class:`hexopt.sim.controller.ReplayGains`) in memory;
:meth:`ReplayOutcome.write` writes the replay files. :func:`replay_verdict` folds the outcome
into the run's verdict.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.io.trajectory_file import Trajectory

if TYPE_CHECKING:
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.robot.robot import Robot
    from hexopt.sim.model import SimModel
    from hexopt.sim.replay import ReplayResult
    from hexopt.terrain.heightmap import HeightMap

VERDICTS = {
    "verified-walks": "OK: converged, verified and walks in simulation (MuJoCo replay)",
    "verified": "OK: converged and verified (no replay: --no-replay)",
    "verified-fails-in-simulation": "FAILED: verified, but fails in simulation",
    "not-converged": "FAILED: the trajectory NLP did not converge",
    "verification-failed": "FAILED: the trajectory did not pass verification",
}


@dataclass(frozen=True)
class ReplayOutcome:
    """A replay of a verified trajectory in MuJoCo, in memory (:func:`replay_in_memory`).

    Attributes:
        result: The simulated replay (:class:`hexopt.sim.replay.ReplayResult`).
        trajectory: The trajectory replayed.
        sim: The MuJoCo model it ran on (needed to render ``replay.gif``).
        summary: The content of ``replay.json`` without the video
            (:func:`hexopt.sim.replay_files.replay_summary`).

    """

    result: ReplayResult
    trajectory: Trajectory
    sim: SimModel
    summary: dict[str, Any]

    @property
    def walks(self) -> bool:
        """The replay did not fall and met every bound."""
        return bool(self.result.metrics.walks)

    @property
    def failures(self) -> tuple[str, ...]:
        """The bounds missed, in words (empty when it walks)."""
        return tuple(self.result.metrics.failures())

    @property
    def metrics(self) -> dict[str, Any]:
        """The figures of ``replay.json`` (fell, errors, slip, saturation, ...)."""
        return {k: v for k, v in self.summary.items() if k not in ("video", "failures")}

    def write(self, folder: str | Path, *, video: bool) -> ReplayFiles:
        """Write ``replay.npz``, ``replay.json``, ``replay.png`` (and ``replay.gif``).

        Raises:
            OutputError: the folder cannot be written.

        """
        from hexopt.sim.replay_files import write_replay

        files, summary = write_replay(folder, self.result, self.trajectory, self.sim, video=video)
        return ReplayFiles(summary["video"], files)

    def to_dict(self, files: ReplayFiles | None = None) -> dict[str, Any]:
        """The ``replay`` entry of ``report.json`` and the summary."""
        return {**self.metrics, "video": None if files is None else files.video,
                "files": [] if files is None else list(files.files),
                "failures": list(self.failures)}  # fmt: skip


@dataclass(frozen=True)
class ReplayFiles:
    """What :meth:`ReplayOutcome.write` wrote: the video's renderer and the file names.

    Attributes:
        video: ``"mujoco"``, ``"matplotlib"`` or None (no video asked).
        files: Names of the replay files written.

    """

    video: str | None
    files: tuple[str, ...] = field(default=())


def check_replay_possible(terrain: HeightMap, plan: FootstepPlan) -> None:
    """Fail before the NLP when the terrain near the plan's footholds is no height field.

    Raises:
        TerrainError: see :func:`hexopt.sim.heightfield.check_representable`.

    """
    # hexopt.sim is imported where used: it loads MuJoCo, which a run without replay never needs.
    from hexopt.sim.heightfield import check_representable
    from hexopt.sim.options import SimOptions

    points = [np.asarray(p.footholds, dtype=float)[:, :2] for p in plan.phases]
    check_representable(terrain, SimOptions(), np.concatenate(points) if points else None)


def replay_in_memory(trajectory: Trajectory, robot: Robot) -> ReplayOutcome:
    """Replay ``trajectory`` with the default controller (``ff+pd``); writes nothing."""
    from hexopt.sim.replay import replay_model, replay_trajectory
    from hexopt.sim.replay_files import replay_summary
    from hexopt.sim.sphere_contact import sphere_contact_report

    sim = replay_model(robot, trajectory)
    result = replay_trajectory(trajectory, robot, sim=sim, progress=False)
    sphere = sphere_contact_report(trajectory, sim.robot).to_dict()
    return ReplayOutcome(result, trajectory, sim, replay_summary(result, None, sphere))


def replay_note(outcome: ReplayOutcome) -> str:
    """The stage line: ``walks: body 0.5 cm / 0.2°, slip 2.5 mm`` or what failed."""
    m = outcome.metrics
    figures = (
        f"body {m['body_position_error_max'] * 100:.2f} cm / "
        f"{np.degrees(m['body_orientation_error_max']):.2f}°, "
        f"slip {m['stance_slip_max'] * 1000:.1f} mm"
    )
    return f"walks: {figures}" if outcome.walks else f"FAILS: {'; '.join(outcome.failures)}"


def replay_verdict(verdict: str, walks: bool | None) -> str:
    """The run's verdict with the replay's ``walks`` folded in (None: not replayed)."""
    if verdict != "verified" or walks is None:
        return verdict
    return "verified-walks" if walks else "verified-fails-in-simulation"
