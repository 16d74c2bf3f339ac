"""Tests of hexopt.comparison.peers, run in the peers environment (Crocoddyl needs pin 4.0).

The checks themselves are in ``tests/peer_checks.py``, executed by the peers' interpreter; the
verdict on the peer's trajectory is given here, by this environment's verifier. Without a
peers environment these tests skip and say why (CI makes one: see .ci/run).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from hexopt.comparison.peer_environment import find_peer_environment
from hexopt.verify import verify_trajectory

CHECKS = Path(__file__).with_name("peer_checks.py")


def run_in_peers(*args: str) -> dict:
    found = find_peer_environment()
    if found.python is None:
        pytest.skip(found.reason)
    done = subprocess.run(
        [found.python, str(CHECKS), *args], capture_output=True, text=True, timeout=900
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_rule_integrator_follows_the_file_rule_with_exact_derivatives():
    """The peer's step is the trajectory file's rule (to 1e-12) and its derivatives match
    central finite differences, with limits as barriers (soft) and as constraints (hard)."""
    facts = run_in_peers("derivatives")
    for flavour, errors in facts.items():
        assert errors["rule"] < 1e-12, (flavour, errors)
        for name in ("Fx", "Fu", "Lx", "Lu"):
            assert errors[name] < 1e-4, (flavour, name, errors)


def test_the_hard_models_constraint_bounds_are_set_before_any_calc():
    """The bounds a fresh hard model hands CSQP are those Crocoddyl's constraint manager has after
    a calc (it fills them only in calc: read earlier, they were uninitialised memory), with no
    NaN, on every knot; the friction rows carry the minimum normal force."""
    facts = run_in_peers("bounds")
    assert facts["knots"] > 5 and not facts["nan"], facts
    assert facts["max_difference"] == 0.0 and facts["same_infinities"], facts
    assert facts["min_normal_force_rows"] > 0, facts


@pytest.mark.slow
def test_box_fddp_walk_converges_and_passes_the_verifier(tmp_path):
    """Box-FDDP on a one-step tripod walk converges and its file passes every check."""
    path = tmp_path / "peer.npz"
    facts = run_in_peers("solve", str(path))
    assert facts["converged"], facts
    report = verify_trajectory(path)
    assert report.passed, [(c.name, c.value, c.tolerance) for c in report.failed]
