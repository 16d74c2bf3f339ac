"""Ctrl-C: the first SIGINT stops the NLP solver after its iteration; nothing is written."""

import fcntl
import os
import pty
import re
import signal
import struct
import subprocess
import sys
import termios
import threading
import time

import pytest

from hexopt.interrupt import deferred_interrupt, interrupt_requested
from hexopt.paths import problems_dir


def _sigint_as_at_a_terminal() -> None:
    """SIGINT raises KeyboardInterrupt, as in a process started from a terminal.

    A test run started in the background by a non-interactive shell inherits SIGINT *ignored*,
    which hexopt rightly leaves alone; these tests are about the terminal case.
    """
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def sigint_default():
    """Each test starts with the terminal's SIGINT handler and leaves the one it found."""
    found = signal.getsignal(signal.SIGINT)
    _sigint_as_at_a_terminal()
    yield
    signal.signal(signal.SIGINT, found)


def test_first_sigint_is_deferred_to_the_end_of_the_block():
    """Inside the block the first SIGINT only raises the flag; leaving the block raises."""
    reached_end = False
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupt():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # let the handler run
            assert interrupt_requested()
            reached_end = True
    assert reached_end
    assert not interrupt_requested()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_second_sigint_raises_at_once():
    """A second SIGINT inside the block raises KeyboardInterrupt immediately."""
    after_second = False
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupt():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            after_second = True
    assert not after_second


def test_block_without_sigint_runs_normally():
    """No signal: the block's value and exceptions pass through unchanged."""
    with deferred_interrupt():
        value = 1
    assert value == 1
    with pytest.raises(ValueError):
        with deferred_interrupt():
            raise ValueError("not an interrupt")


@pytest.mark.slow
def test_ctrl_c_stops_hexopt_plan_within_five_seconds(tmp_path):
    """A real SIGINT while IPOPT iterates inside a real ``hexopt plan`` run at a terminal: exit
    130 within 5 s of the signal, "interrupted" on stderr, no diagnosis or pictures, no output
    folder."""
    out = tmp_path / "new" / "out"
    # stderr on a pseudo-terminal, as for a user pressing Ctrl-C: the NLP progress line (which
    # counts IPOPT's iterations) is redrawn every second, not every 30 s as into a pipe.
    # The terminal has a size (a fresh pty is 0 x 0, and tqdm hides every bar on a 0-row
    # terminal, so the iteration count would never show).
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(
        [sys.executable, "-m", "hexopt", "plan", str(problems_dir() / "flat.toml")]
        + ["--out", str(out), "--pictures", "none"],
        stdout=subprocess.PIPE,
        stderr=follower,
        cwd=tmp_path,
        preexec_fn=_sigint_as_at_a_terminal,
    )
    os.close(follower)
    seen = bytearray()

    def read() -> None:
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the terminal closed with the process
                return
            if not chunk:
                return
            seen.extend(chunk)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    deadline = time.monotonic() + 240
    nlp_started = None
    # IPOPT is iterating: its progress line counts iterations, or the NLP stage (build ~1 s with
    # cached kernels, then ~100 iterations on the whole flat walk) has run for 8 s
    while not re.search(rb"iteration [1-9]\d* ", seen):
        assert process.poll() is None, seen.decode(errors="replace")
        assert time.monotonic() < deadline, "the NLP never started iterating"
        if nlp_started is None and b"trajectory NLP ..." in seen:
            nlp_started = time.monotonic()
        if nlp_started is not None and time.monotonic() > nlp_started + 8.0:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    try:
        code = process.wait(timeout=5.0)
    finally:
        if process.poll() is None:
            process.kill()
    reader.join(timeout=5)
    os.close(leader)
    text = seen.decode(errors="replace")
    assert code == 130, text
    assert "interrupted" in text
    assert "verification" not in text and "diagnosis" not in text
    assert "Traceback" not in text
    assert not out.exists() and not out.parent.exists()
    assert not [p for p in tmp_path.iterdir()], list(tmp_path.iterdir())


@pytest.mark.solvers
def test_ctrl_c_stops_a_solver_without_iteration_callback_within_two_seconds(robot):
    """fatrop never calls back into Python, so it solves in a child process that the first
    Ctrl-C kills: a real SIGINT 1 s into a solve that would run for many seconds (a tolerance it
    cannot reach, 1000 iterations) raises KeyboardInterrupt within 2 s and leaves no process."""
    import multiprocessing

    from hexopt.terrain.registry import make_terrain
    from hexopt.trajopt.optimize import prepare_problem
    from hexopt.trajopt.options import TrajoptOptions
    from hexopt.trajopt.solvers import make_solver, run_solver
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    flat = make_terrain("flat", length=1.2, width=1.0)
    plan = tripod_walk_plan(robot, flat, n_steps=2, step_length=0.06)
    options = TrajoptOptions(
        solver="fatrop", knots_per_phase=4, diagnose=False, max_iter=1000, tolerance=1e-14
    )
    prepared = prepare_problem(plan, flat, robot, options)
    solver, setup = make_solver(prepared.nlp, options)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_solver(solver, prepared.nlp, options, setup)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 3.0
    assert multiprocessing.active_children() == []
