"""The learning curve of an RL run: return and success rate per episode (CSV and PNG)."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.io.atomic import save_figure_atomic, write_text_atomic

#: Columns of ``curve.csv``, one row per episode.
COLUMNS = (
    "episode", "family", "terrain_seed", "steps", "return", "success", "fell", "end",
    "progress_m", "success_rate", "feet_held_fraction",
)  # fmt: skip
#: Episodes in the moving success rate.
WINDOW = 10


def success_rates(successes: list[bool], window: int = WINDOW) -> list[float]:
    """Moving success rate over the last ``window`` episodes (fewer at the start)."""
    flags = np.asarray(successes, dtype=float)
    return [float(flags[max(0, k - window + 1) : k + 1].mean()) for k in range(len(flags))]


def write_curve_csv(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Write the curve rows (keys :data:`COLUMNS`) to ``path`` atomically."""
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: row[k] for k in COLUMNS})
    return write_text_atomic(path, stream.getvalue())


def plot_curve(rows: list[dict[str, Any]], path: str | Path, title: str) -> Path:
    """Draw return and success rate against the episode number to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    episodes = [r["episode"] for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True, constrained_layout=True)
    top.plot(episodes, [r["return"] for r in rows], ".", color="0.5", label="episode")
    returns = np.asarray([r["return"] for r in rows], dtype=float)
    smooth = [returns[max(0, k - WINDOW + 1) : k + 1].mean() for k in range(len(returns))]
    top.plot(episodes, smooth, "-", color="C0", label=f"mean of last {WINDOW}")
    top.set_ylabel("return of the start state")
    top.legend(loc="lower right", fontsize=8)
    top.set_title(title)
    bottom.plot(episodes, [r["success_rate"] for r in rows], "-", color="C2")
    bottom.set_ylim(-0.05, 1.05)
    bottom.set_ylabel(f"success rate (last {WINDOW})")
    bottom.set_xlabel("episode")
    out = save_figure_atomic(fig, path, dpi=110)
    plt.close(fig)
    return out
