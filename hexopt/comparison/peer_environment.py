"""Where the peers outside CasADi run: a Python environment with Crocoddyl and mim-solvers.

Crocoddyl 3.2 crashes with ``pin`` 4.1 and works with ``pin`` 4.0, while hexopt's own
environment may have 4.1. The peers therefore run in a separate process whose interpreter can
be another environment, made with the ``peers`` extra::

    python -m venv .venv-peers && .venv-peers/bin/pip install -e '.[peers]'

The interpreter is, in order: ``$HEXOPT_PEERS_PYTHON``, ``.venv-peers/bin/python`` in the
repository, the running interpreter. Each candidate is probed by actually running a small
Crocoddyl contact-dynamics model in it; the first that works is used. When none works the
reason names every candidate tried and what went wrong, and the runs are recorded as
``unavailable`` with it.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from hexopt.paths import REPO_ROOT

PEERS_PYTHON_VARIABLE = "HEXOPT_PEERS_PYTHON"
PROBE_TIMEOUT_S = 120.0
PROBE = """
import crocoddyl, mim_solvers, numpy as np, pinocchio as pin
import hexopt.comparison.peers.rule_integrator
model = pin.buildSampleModelHumanoidRandom()
state = crocoddyl.StateMultibody(model)
actuation = crocoddyl.ActuationModelFull(state)
costs = crocoddyl.CostModelSum(state, actuation.nu)
dam = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
data = dam.createData()
dam.calc(data, state.zero(), np.zeros(actuation.nu))
dam.calcDiff(data, state.zero(), np.zeros(actuation.nu))
print(f"crocoddyl {crocoddyl.__version__}, pin {pin.__version__}")
"""


@dataclass(frozen=True)
class PeerEnvironment:
    """The outcome of looking for a peers environment.

    Attributes:
        python: Interpreter to run peers with (None: none works).
        versions: What the probe printed (Crocoddyl and pin versions).
        reason: Why no candidate works (empty when one does).
    """

    python: str | None
    versions: str
    reason: str


def candidates() -> list[str]:
    """Interpreters to try, in order (existing files only, no duplicates)."""
    found = [os.environ.get(PEERS_PYTHON_VARIABLE, ""), str(REPO_ROOT / ".venv-peers" / "bin" /
             "python"), sys.executable]  # fmt: skip
    seen: list[str] = []
    for path in found:
        if path and Path(path).is_file() and path not in seen:
            seen.append(path)
    return seen


@functools.lru_cache(maxsize=1)
def find_peer_environment() -> PeerEnvironment:
    """Probe the candidates and return the first that runs Crocoddyl (cached per process)."""
    failures = []
    for python in candidates():
        try:
            done = subprocess.run(
                [python, "-c", PROBE], capture_output=True, text=True, timeout=PROBE_TIMEOUT_S
            )
        except (OSError, subprocess.TimeoutExpired) as error:
            failures.append(f"{python}: {error}")
            continue
        if done.returncode == 0:
            return PeerEnvironment(python, done.stdout.strip(), "")
        lines = (done.stderr.strip() or f"exit status {done.returncode}").splitlines()
        failures.append(f"{python}: {lines[-1] if lines else done.returncode}")
    reason = (
        "no Python environment here runs Crocoddyl + mim-solvers ("
        + "; ".join(failures or ["no candidate interpreter"])
        + "); make one with `python -m venv .venv-peers && .venv-peers/bin/pip install -e "
        f"'.[peers]'` or point ${PEERS_PYTHON_VARIABLE} at one"
    )
    return PeerEnvironment(None, "", reason)
