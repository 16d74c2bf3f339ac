"""Ctrl-C during a long native computation: stop it promptly and cleanly.

Inside :func:`deferred_interrupt` the first SIGINT only raises a flag; code that polls
:func:`interrupt_requested` between its steps (the NLP solver's iteration callback) stops at the
next step, and on leaving the block :class:`KeyboardInterrupt` is raised so that nothing after
the computation (diagnosis, verification, pictures, files) runs. A second SIGINT raises
:class:`KeyboardInterrupt` at once. Outside the block Ctrl-C behaves as usual.

Why not let Python raise :class:`KeyboardInterrupt` inside the solver: CasADi calls back into
Python from C++ and turns an exception there into a solver status
(``NonIpopt_Exception_Thrown``), which would read as a failed solve.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_requested = threading.Event()


def interrupt_requested() -> bool:
    """Whether a SIGINT arrived inside the current :func:`deferred_interrupt` block."""
    return _requested.is_set()


def _on_sigint(signum: int, frame: object) -> None:
    if _requested.is_set():
        raise KeyboardInterrupt
    _requested.set()


@contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Run a block in which the first Ctrl-C is a request to stop (see the module doc).

    Off the main thread (where signals cannot be handled), or where SIGINT is ignored, the
    block runs unchanged.

    Raises:
        KeyboardInterrupt: on leaving the block, if Ctrl-C was pressed inside it.

    """
    main = threading.current_thread() is threading.main_thread()
    if not main or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        yield
        return
    previous = signal.signal(signal.SIGINT, _on_sigint)
    _requested.clear()
    try:
        yield
    except KeyboardInterrupt:
        raise
    except BaseException as error:  # e.g. the solver's own error after a second Ctrl-C
        if _requested.is_set():
            raise KeyboardInterrupt from error
        raise
    else:
        if _requested.is_set():
            raise KeyboardInterrupt
    finally:
        signal.signal(signal.SIGINT, previous)
        _requested.clear()
