"""How far a solver process got: ``progress.json`` in its run folder, rewritten as it goes.

The solver process (:mod:`hexopt.comparison.solver_process`) records its stage (planning,
building, solving) and, after every solver iteration, the iteration count. When the process is
stopped at its CPU-time or wall-time limit it cannot say so itself; the task
(:mod:`hexopt.comparison.run_task`) then reads this file to record the stage and the iterations
the run reached.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from hexopt.io.atomic import write_json_atomic

PROGRESS_FILE = "progress.json"
MIN_INTERVAL_S = 0.5  # iteration updates closer together than this are not written


class ProgressFile:
    """Writes ``folder/progress.json`` (atomically: a reader never sees half a file).

    Args:
        folder: The run folder.
    """

    def __init__(self, folder: Path) -> None:
        """Start with no stage."""
        self.path = Path(folder) / PROGRESS_FILE
        self.facts: dict[str, Any] = {}
        self._written = -float("inf")

    def update(self, *, force: bool = True, **facts: Any) -> None:
        """Merge ``facts`` (``stage``, ``iterations``, ``plan_id``, ...) and write the file.

        With ``force=False`` the file is written only if the last write is
        :data:`MIN_INTERVAL_S` old (the facts are kept either way; the next write has them).
        """
        self.facts |= facts
        now = time.monotonic()
        if force or now - self._written >= MIN_INTERVAL_S:
            write_json_atomic(self.path, self.facts)
            self._written = now

    def iteration(self, count: int) -> None:
        """Record that the solver finished iteration ``count``.

        The first iteration is always written, later ones at most every
        :data:`MIN_INTERVAL_S`.
        """
        first = self.facts.get("stage") != "solving" or "iterations" not in self.facts
        self.update(force=first, stage="solving", iterations=int(count))


def read_progress(folder: Path) -> dict[str, Any]:
    """The last progress written in ``folder`` (empty if none or unreadable)."""
    try:
        facts = json.loads((Path(folder) / PROGRESS_FILE).read_text())
    except (OSError, ValueError):
        return {}
    return facts if isinstance(facts, dict) else {}
