"""One figure with every template of a bank, grouped by family, on a common colour scale."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hexopt.features.templates import TemplateBank
from hexopt.io.atomic import save_figure_atomic


def _short(name: str, kind: str) -> str:
    """Compact label: ``slope_g0.3_az045`` → ``g0.3 45°``, ``bowl_R5_d0.02`` → ``R5 2cm``."""
    labels = []
    for part in name.removeprefix(kind).strip("_").split("_"):
        if not part:
            continue
        if part.startswith("az"):
            labels.append(f"{int(part[2:])}°")
        elif part.startswith("d") or part[0].isdigit():
            labels.append(f"{float(part.lstrip('d')) * 100:g}cm")
        else:
            labels.append(part)
    return " ".join(labels) or kind


def plot_templates(bank: TemplateBank, path: str | Path, columns: int = 16) -> Path:
    """Draw every template of ``bank`` (top views, heights [m] in colour) to one image file.

    Each family (``slope``, ``step_up``, …, ``flat``) starts a new row of tiles, labelled by
    family; every tile is labelled with its parameters (gradient/width, azimuth, height). One
    diverging colour scale, symmetric about 0, is shared by all tiles; rows of a tile run along
    +y (drawn upwards), columns along +x.

    Args:
        bank: The templates.
        path: Output image (``.png``, ``.pdf``, ``.svg``).
        columns: Tiles per row.

    Returns:
        The path written.

    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    families: list[str] = list(dict.fromkeys(bank.kinds))
    layout: list[list[int]] = []
    for family in families:
        members = [i for i, kind in enumerate(bank.kinds) if kind == family]
        layout += [members[j : j + columns] for j in range(0, len(members), columns)]
    limit = float(np.abs(bank.templates).max()) or 1.0
    n_rows = len(layout)
    fig, axes = plt.subplots(
        n_rows, columns, figsize=(1.05 * columns + 1.2, 1.15 * n_rows + 1.0), squeeze=False
    )
    image: Any = None
    for row, members in enumerate(layout):
        for col in range(columns):
            axis = axes[row, col]
            axis.set_xticks([])
            axis.set_yticks([])
            if col >= len(members):
                axis.set_axis_off()
                continue
            index = members[col]
            image = axis.imshow(
                bank.templates[index], origin="lower", cmap="RdBu_r", vmin=-limit, vmax=limit
            )
            axis.set_title(_short(bank.names[index], bank.kinds[index]), fontsize=6.5, pad=2)
            if col == 0:
                axis.set_ylabel(bank.kinds[index], fontsize=8, rotation=0, ha="right", va="center")
    fig.suptitle(
        f"template bank '{bank.name}': {len(bank)} templates, {bank.size} × {bank.size} cells "
        f"(designed for {bank.resolution_hint} m/cell), heights relative to the centre",
        fontsize=10,
    )
    fig.subplots_adjust(left=0.08, right=0.9, top=1 - 0.7 / (1.15 * n_rows + 1.0), wspace=0.15)
    bar = fig.add_axes((0.92, 0.15, 0.012, 0.7))
    fig.colorbar(image, cax=bar, label="height [m]")
    try:
        return save_figure_atomic(fig, path, dpi=120)
    finally:
        plt.close(fig)
