"""The stage clock of a run: times each stage, echoes one line as it starts and ends."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from hexopt.pipeline.report import StageTime
from hexopt.progress import elapsed_bar


@dataclass
class StageClock:
    """Times stages and reports them on ``echo``."""

    echo: Callable[[str], None]
    total: int
    stages: list[StageTime] = field(default_factory=list)
    ticking: bool = False
    show: Callable[[str], None] = lambda text: None  # status of the running stage's line

    @contextmanager
    def stage(self, name: str, *, tick: bool = False) -> Iterator[dict[str, str]]:
        """Time a stage; with ``tick`` (and ``ticking``) show its elapsed time while it runs."""
        note: dict[str, str] = {"note": ""}
        self.echo(f"[{len(self.stages) + 1}/{self.total}] {name} ...")
        start = time.perf_counter()
        with elapsed_bar(name, enabled=tick and self.ticking) as show:
            self.show = show
            try:
                yield note
            finally:
                self.show = lambda text: None
        seconds = time.perf_counter() - start
        self.stages.append(StageTime(name, seconds, note["note"]))
        extra = f"  {note['note']}" if note["note"] else ""
        self.echo(f"      {name} done in {seconds:.2f} s{extra}")
