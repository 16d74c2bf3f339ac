"""``replay.png``: planned vs simulated body path, body errors, stance slip and normal forces."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from hexopt.io.trajectory_file import Trajectory
from hexopt.sim.metrics import planned_at, stance_slip
from hexopt.viz.style import leg_colours, new_figure


def _normal_forces(forces: np.ndarray, normals: np.ndarray) -> np.ndarray:
    return np.einsum("nfk,nfk->nf", forces, normals)


def replay_figure(result: Any, trajectory: Trajectory, leg_names: tuple[str, ...]) -> Figure:
    """The four panels of ``replay.png`` for a :class:`~hexopt.sim.replay.ReplayResult`."""
    plan = planned_at(trajectory, result.t)
    fig = new_figure(9.0, 6.4)
    axes = fig.subplots(2, 2)
    colours = leg_colours(len(leg_names))
    m = result.metrics
    status = "FELL" if m.fell else ("walks" if m.walks else "misses the bounds")
    fig.suptitle(
        f"MuJoCo replay ({result.controller}): {status} — body error "
        f"{m.body_position_error_max * 100:.1f} cm / "
        f"{math.degrees(m.body_orientation_error_max):.1f}°, slip {m.stance_slip_max * 1000:.1f} mm"
    )

    ax = axes[0, 0]
    ax.plot(plan["position"][:, 0], plan["position"][:, 1], "k--", lw=1.0, label="planned")
    ax.plot(result.q[:, 0], result.q[:, 1], color="#D55E00", label="simulated")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("body path (top view)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best")

    ax = axes[0, 1]
    error = np.linalg.norm(result.q[:, :3] - plan["position"], axis=1)
    ax.plot(result.t, error * 100, color="#0072B2", label="position [cm]")
    ax.plot(result.t, result.q[:, 2] * 100 - plan["position"][:, 2] * 100, color="#009E73",
            lw=0.8, label="height error [cm]")  # fmt: skip
    ax.axhline(m.criteria["position"] * 100, color="#0072B2", ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[cm]")
    ax.set_title("body error, simulated − planned")
    ax.legend(loc="best")

    ax = axes[1, 0]
    slip, _ = stance_slip(plan["contact"], result.touching, result.feet)
    for i, name in enumerate(leg_names):
        ax.plot(result.t, slip[:, i] * 1000, color=colours[i], lw=0.8, label=name)
    ax.axhline(m.criteria["slip"] * 1000, color="k", ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("slip [mm]")
    ax.set_title("stance-foot slip since touch-down")
    ax.legend(loc="upper right", ncol=2, fontsize=6)

    ax = axes[1, 1]
    x, y = plan["footholds"][..., 0], plan["footholds"][..., 1]
    inside = trajectory.terrain.contains(x, y)
    normals = np.zeros_like(plan["footholds"])
    normals[..., 2] = 1.0
    normals[inside] = trajectory.terrain.normal(x[inside], y[inside])
    simulated = _normal_forces(result.forces, normals)
    planned = _normal_forces(plan["forces"], normals)
    for i in range(len(leg_names)):
        ax.plot(result.t, planned[:, i], color=colours[i], ls="--", lw=0.7)
        ax.plot(result.t, simulated[:, i], color=colours[i], lw=0.7, alpha=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("normal force [N]")
    ax.set_title("normal forces: simulated (solid) vs planned (dashed)")
    return fig
