"""The RL experiment's truth masks and table."""

import numpy as np

from hexopt.learning.reinforcement.experiment import FAMILIES, MODELS, markdown_table, truth_masks
from hexopt.terrain import generators


def test_truth_masks_of_a_trench():
    """On a 12 cm trench, the floor is hole, ground more than 3.54 cm + 1 cell from the rim is
    safe, and the rim band is neither."""
    terrain = generators.gap(length=1.0, width=0.4, start_x=0.4, gap_width=0.12, depth=0.25)
    safe, hole = truth_masks(terrain)
    x = terrain.x_coords
    column = lambda x0: int(np.argmin(np.abs(x - x0)))  # noqa: E731
    assert hole[:, column(0.46)].all() and not safe[:, column(0.46)].any()
    assert safe[10:-10, column(0.3)].all()  # 10 cm before the trench
    assert not safe[:, column(0.38)].any() and not hole[:, column(0.38)].any()  # 2 cm before


def test_truth_masks_of_a_stone():
    """The centre of a 10 cm stone is safe, the gap beside it a hole."""
    terrain = generators.stepping_stones(
        length=0.6, width=0.6, origin=(0.0, -0.3), stone_size=0.1, spacing=0.16, depth=0.2,
        jitter=0.0, flat_start=0.0,
    )  # fmt: skip
    safe, hole = truth_masks(terrain)
    iy, ix = terrain.cell_of(0.16, 0.0)
    assert safe[iy, ix]
    iy, ix = terrain.cell_of(0.24, 0.0)
    assert hole[iy, ix] and not safe[iy, ix]


def test_markdown_table_lists_every_model_and_family():
    """One row per model; each family's cell says k/n with a Wilson interval."""
    table = {
        f"{m}/{f}": {"walks": 2, "successes": 1, "rate": 0.5, "wilson95": [0.09, 0.91],
                     "safe_accepted": 0.9, "holes_rejected": 0.95, "auc": 0.99}
        for m in MODELS for f in FAMILIES
    }  # fmt: skip
    text = markdown_table({"table": table})
    assert all(f"| {m} |" in text for m in MODELS)
    assert "1/2 (9–91 %)" in text and "90.0 % / 95.0 % / 0.99" in text
