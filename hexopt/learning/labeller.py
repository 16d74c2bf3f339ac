"""The interactive labelling tool, like the founding report's expert system.

A matplotlib window shows one patch at a time — its 3-D surface and a top view with the foot's
footprint — and takes **g**ood / **b**ad / **s**kip from the keyboard or from three buttons
(**q** closes the window). Each answer is appended
to the label file at once (:func:`hexopt.learning.labels.append_label`), so a session can be
stopped at any time and resumed by running the same command: the cells come from a seeded
draw and those already in the file are not shown again.

The event handlers (:meth:`Labeller.on_key`, :meth:`Labeller.on_button`) are plain methods,
so tests drive the tool headless (Agg backend) through matplotlib's own event objects.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hexopt.errors import ConfigError
from hexopt.learning.datasets import sample_cells
from hexopt.learning.labels import (
    BAD,
    GOOD,
    SKIP,
    LabelRecord,
    append_label,
    check_compatible,
    read_labels,
)
from hexopt.learning.oracle import OracleConfig, evaluate_patches
from hexopt.terrain.heightmap import HeightMap

KEYS = {"g": GOOD, "b": BAD, "s": SKIP}
BUTTONS = {"good (g)": GOOD, "bad (b)": BAD, "skip (s)": SKIP}


class Labeller:
    """Show patches of a terrain one by one and record the expert's labels.

    Args:
        heightmap: The terrain to label.
        n: Number of cells of the session (drawn with ``seed`` among cells with whole patches).
        out: The label file (created, or resumed if it exists).
        seed: Seed of the draw (the same seed resumes the same session).
        patch_size: Patch side [cells].
        show_oracle: Show the oracle's opinion in the title (as a hint to the expert).
        oracle_config: The oracle's settings (its foot radius is drawn on the top view).

    Raises:
        ModelMismatchError: ``out`` holds labels of another patch size or resolution.
        ConfigError: ``n`` exceeds the cells available.

    """

    def __init__(
        self,
        heightmap: HeightMap,
        n: int,
        out: str | Path,
        *,
        seed: int = 0,
        patch_size: int = 11,
        show_oracle: bool = False,
        oracle_config: OracleConfig | None = None,
    ) -> None:
        from hexopt.features import PatchSpec, extract_patches

        if n < 1:
            raise ConfigError("n", n, "label at least one patch")
        self.heightmap = heightmap
        self.out = Path(out)
        self.spec = PatchSpec(size=patch_size)
        self.show_oracle = show_oracle
        self.oracle_config = oracle_config or OracleConfig()
        self.foot_radius = self.oracle_config.foot_radius
        existing = read_labels(self.out)
        check_compatible(self.out, existing, patch_size, heightmap.resolution)
        done = {(r.iy, r.ix) for r in existing if r.terrain == heightmap.name}
        cells = sample_cells(heightmap, n, np.random.default_rng(seed), patch_size)
        self.queue = [(int(a), int(b)) for a, b in cells if (int(a), int(b)) not in done]
        self.already = n - len(self.queue)
        self.given: list[int] = []
        size = self.spec.size
        self._patches = (
            extract_patches(heightmap, np.array(self.queue, dtype=np.int64), self.spec)
            if self.queue
            else np.empty((0, size, size))
        )
        self.figure: Any = None
        self.buttons: dict[str, Any] = {}
        self._ax3d: Any = None
        self._ax2d: Any = None
        self._colorbar: Any = None

    # --- state ---------------------------------------------------------------------------------

    @property
    def position(self) -> int:
        """Index in the queue of the patch on screen."""
        return len(self.given)

    @property
    def done(self) -> bool:
        """Whether every patch of the session has been answered."""
        return self.position >= len(self.queue)

    @property
    def current(self) -> tuple[int, int] | None:
        """``(iy, ix)`` of the patch on screen, None when done."""
        return None if self.done else self.queue[self.position]

    def oracle_label(self) -> int:
        """The oracle's label (+1 / −1) of the current patch."""
        patch = self._patches[self.position]
        return int(evaluate_patches(patch, self.heightmap.resolution, self.oracle_config).label[0])

    def label(self, value: int) -> None:
        """Record ``value`` (+1 good, −1 bad, 0 skip) for the current patch and move on."""
        if self.done:
            return
        if value not in (GOOD, BAD, SKIP):
            raise ConfigError("label", value, "must be +1 (good), -1 (bad) or 0 (skip)")
        iy, ix = self.queue[self.position]
        x, y = self.heightmap.position_of(iy, ix)
        record = LabelRecord(
            self.heightmap.name,
            iy,
            ix,
            float(x),
            float(y),
            value,
            self._patches[self.position],
            self.heightmap.resolution,
            self.spec.relative_to_centre,
        )
        append_label(self.out, record)
        self.given.append(value)
        self.draw()

    # --- event handlers --------------------------------------------------------------------------

    def on_key(self, event: Any) -> None:
        """Keyboard: g good, b bad, s skip, q close the window."""
        key = (getattr(event, "key", None) or "").lower()
        if key in KEYS:
            self.label(KEYS[key])
        elif key == "q" and self.figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self.figure)

    def on_button(self, name: str) -> None:
        """Handle a click on button ``name`` (one of :data:`BUTTONS`)."""
        self.label(BUTTONS[name])

    def _clicked(self, name: str) -> Any:
        def callback(_event: Any) -> None:
            self.on_button(name)

        return callback

    # --- drawing ---------------------------------------------------------------------------------

    def build_figure(self) -> Any:
        """Create the window: 3-D surface, top view, three buttons; connect the handlers."""
        import matplotlib.pyplot as plt
        from matplotlib.widgets import Button

        fig = plt.figure(figsize=(10.5, 5.6))
        self.figure = fig
        self._ax3d = fig.add_axes((0.0, 0.16, 0.46, 0.74), projection="3d")
        self._ax2d = fig.add_axes((0.6, 0.18, 0.33, 0.7))
        for i, name in enumerate(BUTTONS):
            ax = fig.add_axes((0.22 + 0.2 * i, 0.03, 0.16, 0.08))
            button = Button(ax, name)
            button.on_clicked(self._clicked(name))
            self.buttons[name] = button
        fig.canvas.mpl_connect("key_press_event", self.on_key)
        self._colorbar = None
        self.draw()
        return fig

    def draw(self) -> None:
        """Redraw the current patch (or the end screen)."""
        if self.figure is None:
            return
        ax3d, ax2d = self._ax3d, self._ax2d
        ax3d.clear()
        ax2d.clear()
        total = len(self.queue) + self.already
        if self.done:
            self.figure.suptitle(
                f"done: {len(self.given)} labels written to {self.out.name} "
                f"({self.already} from earlier sessions) — press q to close"
            )
            self.figure.canvas.draw_idle()
            return
        patch = self._patches[self.position]
        res = self.heightmap.resolution
        k = self.spec.half
        offsets = np.arange(-k, k + 1) * res
        gx, gy = np.meshgrid(offsets, offsets)
        from matplotlib.ticker import MaxNLocator

        ax3d.plot_surface(gx, gy, 1000 * patch, cmap="viridis", edgecolor="k", linewidth=0.2)
        ax3d.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [mm]", title="3-D surface")
        ax3d.zaxis.set_major_locator(MaxNLocator(4))
        span = float(np.ptp(patch))
        ax3d.set_box_aspect((1, 1, max(0.15, min(1.0, span / (2 * k * res)))))
        image = ax2d.imshow(
            patch,
            origin="lower",
            extent=(offsets[0], offsets[-1], offsets[0], offsets[-1]),
            cmap="viridis",
            interpolation="nearest",
        )
        circle = np.linspace(0, 2 * np.pi, 64)
        ax2d.plot(
            self.foot_radius * np.cos(circle), self.foot_radius * np.sin(circle), "r-", label="foot"
        )
        ax2d.plot(0, 0, "r+")
        ax2d.set(xlabel="x [m]", ylabel="y [m]", title="top view (heights rel. centre)")
        ax2d.legend(loc="upper right", fontsize=8)
        if self._colorbar is None:
            self._colorbar = self.figure.colorbar(image, ax=ax2d, label="height [m]")
        else:
            self._colorbar.update_normal(image)
        iy, ix = self.queue[self.position]
        title = (
            f"patch {self.already + self.position + 1} of {total}: cell (iy={iy}, ix={ix}) "
            f"of {self.heightmap.name.split('(')[0] or 'terrain'} — good (g), bad (b), skip (s)?"
        )
        if self.show_oracle:
            verdict = evaluate_patches(patch, res, self.oracle_config)
            opinion = "good" if verdict.label[0] == GOOD else "bad"
            title += f"\noracle: {opinion} (cost {verdict.cost[0]:.2f})"
        self.figure.suptitle(title, fontsize=10)
        self.figure.canvas.draw_idle()
