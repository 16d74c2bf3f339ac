"""Progress bars (tqdm) that stay quiet in logs: redrawn every 30 s when stderr is no terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any


def refresh_interval() -> float:
    """Seconds between progress redraws: 1 on a terminal, 30 when stderr is a file or a pipe.

    A redirected run (CI logs, ``2> log``) then gets a line every half minute rather than
    thousands of carriage-return updates.
    """
    return 1.0 if sys.stderr.isatty() else 30.0


def progress_bar(iterable: Iterable[Any] | None = None, **options: Any) -> Any:
    """A tqdm bar redrawn at most every :func:`refresh_interval` seconds (unless told otherwise).

    Takes tqdm's arguments (``total``, ``desc``, ``unit``, ``disable``, ``leave``, ...).
    """
    from tqdm import tqdm

    options.setdefault("mininterval", refresh_interval())
    return tqdm(iterable, **options)


@contextmanager
def elapsed_bar(name: str, *, enabled: bool) -> Iterator[Callable[[str], None]]:
    """A tqdm line with the elapsed time of a stage; yields ``show(text)`` to add a status.

    ``show("iteration 12")`` puts the text after the elapsed time at the next redraw (once a
    second on a terminal, see :func:`refresh_interval`). Disabled, ``show`` does nothing.
    """
    if not enabled:
        yield lambda text: None
        return
    import threading

    interval = refresh_interval()
    shown = f"      {name}"
    layout = "{desc}: {elapsed} elapsed{postfix}"
    bar = progress_bar(desc=shown, bar_format=layout, leave=False, mininterval=interval)
    stop = threading.Event()

    def refresh() -> None:
        while not stop.wait(interval):
            bar.refresh()

    thread = threading.Thread(target=refresh, daemon=True)
    thread.start()
    try:
        yield lambda text: bar.set_postfix_str(text, refresh=False)
    finally:
        stop.set()
        thread.join()
        bar.close()
