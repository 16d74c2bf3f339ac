"""Progress bars: quiet in logs, and the running stage's status shown after its elapsed time."""

import io
import sys
import time

from hexopt.progress import elapsed_bar, progress_bar, refresh_interval


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_redraws_every_30_s_in_a_log_and_every_second_on_a_terminal(monkeypatch):
    """A file or pipe as stderr gets a redraw every 30 s; a terminal every second."""
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert refresh_interval() == 30.0
    assert progress_bar(range(3), file=io.StringIO()).mininterval == 30.0
    monkeypatch.setattr(sys, "stderr", _Terminal())
    assert refresh_interval() == 1.0
    assert progress_bar(range(3), file=io.StringIO(), mininterval=5.0).mininterval == 5.0


def test_elapsed_bar_shows_the_status_it_is_given(monkeypatch):
    """show(text) appears after the elapsed time at the next redraw (a terminal: each second)."""
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with elapsed_bar("trajectory NLP", enabled=True) as show:
        show("iteration 7 (limit 300)")
        time.sleep(1.3)
    assert "trajectory NLP: 00:01 elapsed, iteration 7 (limit 300)" in terminal.getvalue()
    with elapsed_bar("quiet", enabled=False) as show:
        show("nothing")  # disabled: no bar, no error
