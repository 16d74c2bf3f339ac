"""The replay stage of ``hexopt plan``: does the verified trajectory walk in MuJoCo?

:func:`check_replay_possible` runs right after the footstep search (before the long NLP), so a
terrain the height field cannot represent near the footholds stops the run with a clear error
instead of failing at the end. :func:`replay_stage` replays the written trajectory file with
the default controller (``ff+pd``, :class:`hexopt.sim.controller.ReplayGains`) and writes the
replay files next to it. :func:`replay_verdict` folds the outcome into the run's verdict.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

VERDICTS = {
    "verified-walks": "OK: converged, verified and walks in simulation (MuJoCo replay)",
    "verified": "OK: converged and verified (no replay: --no-replay)",
    "verified-fails-in-simulation": "FAILED: verified, but fails in simulation",
    "not-converged": "FAILED: the trajectory NLP did not converge",
    "verification-failed": "FAILED: the trajectory did not pass verification",
}


@dataclass(frozen=True)
class ReplayOutcome:
    """What the replay stage produced.

    Attributes:
        metrics: The figures of ``replay.json`` (:class:`hexopt.sim.metrics.ReplayMetrics`).
        video: ``"mujoco"``, ``"matplotlib"`` or None.
        files: Names of the replay files written.
        failures: The bounds missed, in words (empty when it walks).

    """

    metrics: dict[str, Any]
    video: str | None
    files: tuple[str, ...]
    failures: tuple[str, ...] = field(default=())

    @property
    def walks(self) -> bool:
        """The replay did not fall and met every bound."""
        return bool(self.metrics["walks"])

    def to_dict(self) -> dict[str, Any]:
        """The ``replay`` entry of ``report.json`` and the summary."""
        return {**self.metrics, "video": self.video, "files": list(self.files),
                "failures": list(self.failures)}  # fmt: skip


def check_replay_possible(terrain: Any, plan: Any) -> None:
    """Fail before the NLP when the terrain near the plan's footholds is no height field.

    Raises:
        TerrainError: see :func:`hexopt.sim.heightfield.check_representable`.

    """
    from hexopt.sim.heightfield import check_representable
    from hexopt.sim.options import SimOptions

    points = [np.asarray(p.footholds, dtype=float)[:, :2] for p in plan.phases]
    check_representable(terrain, SimOptions(), np.concatenate(points) if points else None)


def replay_stage(
    trajectory_path: Path, robot: Any, out_dir: Path, *, video: bool, progress: bool
) -> ReplayOutcome:
    """Replay the trajectory file at ``trajectory_path`` and write the replay files."""
    from hexopt.io.trajectory_file import load_trajectory
    from hexopt.sim.replay import replay_model, replay_trajectory
    from hexopt.sim.replay_files import write_replay

    trajectory = load_trajectory(trajectory_path)
    sim = replay_model(robot, trajectory)
    result = replay_trajectory(trajectory, robot, sim=sim, progress=progress)
    files, summary = write_replay(out_dir, result, trajectory, sim, video=video)
    metrics = {key: value for key, value in summary.items() if key not in ("video", "failures")}
    return ReplayOutcome(metrics, summary["video"], files, tuple(result.metrics.failures()))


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
