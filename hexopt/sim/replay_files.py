"""The files of a replay: ``replay.npz``, ``replay.json``, ``replay.png`` and ``replay.gif``.

All are written into a temporary folder inside the output folder and moved into place at the
end, one rename each: an error half-way leaves none of them behind (and never touches the
other files of the folder, e.g. the plan's outputs).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.errors import OutputError
from hexopt.io.atomic import ensure_output_dir, write_json_atomic, write_npz_atomic
from hexopt.io.trajectory_file import Trajectory
from hexopt.sim.metrics import planned_at
from hexopt.sim.model import SimModel

REPLAY_FORMAT = "hexopt-replay/1"
REPLAY_FILES = ("replay.npz", "replay.json", "replay.png", "replay.gif")


def replay_summary(
    result: Any, video: str | None, sphere: dict[str, float] | None = None
) -> dict[str, Any]:
    """The content of ``replay.json``: metrics, controller, gains, settings, speed.

    ``sphere`` is the plan's sphere-foot diagnosis
    (:meth:`hexopt.sim.sphere_contact.SphereContactReport.to_dict`), under ``plan_sphere_feet``.
    """
    return {
        "format": REPLAY_FORMAT,
        **result.metrics.to_dict(),
        "controller": result.controller,
        "gains": asdict(result.gains),
        "sim_options": asdict(result.options),
        "wall_time": result.wall_time,
        "realtime_factor": result.realtime_factor,
        "video": video,
        "failures": result.metrics.failures(),
        "plan_sphere_feet": sphere,
    }


def _write_npz(path: Path, result: Any, trajectory: Trajectory) -> None:
    plan = planned_at(trajectory, result.t)
    write_npz_atomic(
        path,
        format=np.array(REPLAY_FORMAT),
        t=result.t, q=result.q, v=result.v, forces=result.forces, touching=result.touching,
        feet=result.feet, tau=result.tau,
        planned_position=plan["position"], planned_quaternion=plan["quaternion"],
        planned_contact=plan["contact"], planned_forces=plan["forces"],
        controller=np.array(result.controller),
        metrics=np.array(json.dumps(result.metrics.to_dict())),
    )  # fmt: skip


def write_replay(
    out_dir: str | Path, result: Any, trajectory: Trajectory, sim: SimModel, *, video: bool = True
) -> tuple[tuple[str, ...], dict[str, Any]]:
    """Write the replay files into ``out_dir``; returns the names written and ``replay.json``.

    ``replay.json``'s ``video`` is ``"mujoco"`` (MuJoCo's offscreen renderer),
    ``"matplotlib"`` (no GL backend: hexopt's stick figure) or None (``video=False``).

    Raises:
        OutputError: the folder cannot be created or written.

    """
    from hexopt.sim.plot import replay_figure
    from hexopt.sim.sphere_contact import sphere_contact_report
    from hexopt.sim.video import render_replay_video
    from hexopt.viz.style import save_figure

    folder = ensure_output_dir(out_dir)
    try:
        staged = Path(tempfile.mkdtemp(prefix=".replay-", dir=folder))
    except OSError as exc:
        raise OutputError(folder, f"cannot write here: {exc.strerror}") from exc
    try:
        _write_npz(staged / "replay.npz", result, trajectory)
        figure = replay_figure(result, trajectory, tuple(sim.robot.leg_names))
        save_figure(figure, staged / "replay.png")
        kind = render_replay_video(staged / "replay.gif", sim, result) if video else None
        sphere = sphere_contact_report(trajectory, sim.robot).to_dict()
        summary = replay_summary(result, kind, sphere)
        write_json_atomic(staged / "replay.json", summary)
        names = tuple(sorted(p.name for p in staged.iterdir()))
        for name in names:
            os.replace(staged / name, folder / name)
        return names, summary
    finally:
        shutil.rmtree(staged, ignore_errors=True)
