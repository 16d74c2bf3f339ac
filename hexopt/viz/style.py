"""Shared look of hexopt's pictures: paper-ready fonts and sizes, leg colours, saving.

Every picture function returns a :class:`matplotlib.figure.Figure` and never shows it; use
:func:`save_figure` to write it atomically and free its memory. Figures are made with
:class:`matplotlib.figure.Figure` directly (not ``pyplot``), so they render headless and never
pile up in a global figure list.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from hexopt.io.atomic import save_figure_atomic

#: rcParams of every hexopt figure: serif-free, 8–9 pt text, thin lines, as for a two-column paper.
PAPER_STYLE: dict[str, Any] = {
    "font.size": 8.5,
    "axes.titlesize": 9,
    "axes.labelsize": 8.5,
    "legend.fontsize": 7.5,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.25,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.2,
    "figure.dpi": 100,
    "savefig.dpi": 160,
    "savefig.bbox": "tight",
}

#: Colours of the joints of one leg, proximal to distal (colour-blind safe, Okabe–Ito).
JOINT_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")

#: Colour of the swing shading on time plots.
SWING_SHADE = "#999999"


def land_colormap() -> Any:
    """Matplotlib's ``terrain`` colour map without its sea blues: green (low) to white (high)."""
    from matplotlib.colors import LinearSegmentedColormap

    base = mpl.colormaps["terrain"]
    return LinearSegmentedColormap.from_list("hexopt_land", base(np.linspace(0.25, 1.0, 256)))


def leg_colours(n: int) -> list[Any]:
    """``n`` distinct colours for legs or feet (tab10, then tab20 beyond ten)."""
    cmap = mpl.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


@contextmanager
def paper_style() -> Iterator[None]:
    """Context in which figures get :data:`PAPER_STYLE`."""
    with mpl.rc_context(PAPER_STYLE):  # type: ignore[arg-type]
        yield


def new_figure(width: float, height: float) -> Figure:
    """Make a ``width`` × ``height`` [in] figure, constrained layout, not in pyplot."""
    with paper_style():
        return Figure(figsize=(width, height), layout="constrained")


def save_figure(figure: Figure, path: str | Path, **savefig_kwargs: Any) -> Path:
    """Write ``figure`` to ``path`` atomically (format from the suffix) in the paper style."""
    with paper_style():
        return save_figure_atomic(figure, path, **savefig_kwargs)
