"""Every shipped problem is solved and verified end to end (`pytest -m problems`).

Each problem runs through ``hexopt plan`` as a user runs it, in a fresh interpreter with a
wall-time budget (``HEXOPT_E2E_TIMEOUT`` seconds, default 240); a run over budget fails like a
run that did not converge. The summary of each run is appended to ``$HEXOPT_E2E_LOG`` when that
variable names a file. These tests carry the ``problems`` marker (and ``slow``): CI runs them
after the slow suite, blocking, with a 600 s budget per problem, see ``.ci/run``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hexopt.paths import problems_dir
from hexopt.pipeline.problem import load_problem

PROBLEMS = sorted(problems_dir().glob("*.toml"))
#: The default problem runs through the command line, with every picture, in test_e2e_cli.
SOLVED_HERE = [p for p in PROBLEMS if p.stem != "default"]
TIMEOUT = float(os.environ.get("HEXOPT_E2E_TIMEOUT", "240"))


def test_the_issue_problems_are_shipped():
    """The problems the issue asks for are in problems/."""
    names = {p.stem for p in PROBLEMS}
    wanted = {"default", "flat", "slope", "stairs", "stepping_stones", "gap", "rubble", "real_dem"}
    assert wanted <= names, sorted(wanted - names)


def solve(path: Path, out: Path, timeout: float) -> subprocess.CompletedProcess[str]:
    """Run ``hexopt plan PROBLEM --out OUT`` (no pictures); fail the test past ``timeout``."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    command = [sys.executable, "-m", "hexopt", "plan", str(path), "--out", str(out),
               "--pictures", "none", "--quiet"]  # fmt: skip
    try:
        return subprocess.run(command, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{path.stem} was not solved within the {timeout:.0f} s budget")


@pytest.mark.slow
@pytest.mark.problems
@pytest.mark.parametrize("path", SOLVED_HERE, ids=[p.stem for p in SOLVED_HERE])
def test_shipped_problem_is_solved_and_verified(path, tmp_path):
    """The problem's trajectory converges, passes every verification check and walks in MuJoCo.

    A verified trajectory that fails in simulation exits 6 with the verdict
    ``verified-fails-in-simulation``; the assertion message then gives the replay's figures.
    """
    out = tmp_path / "out"
    result = solve(path, out, TIMEOUT)
    log = os.environ.get("HEXOPT_E2E_LOG")
    if log:
        with open(log, "a") as stream:
            stream.write(f"## {path.stem} (exit {result.returncode})\n{result.stdout}\n")
    assert result.returncode in (0, 6), result.stdout + result.stderr[-3000:]
    report = json.loads((out / "report.json").read_text())
    assert all(check["passed"] for check in report["verification"]["checks"])
    problem = load_problem(path)
    with np.load(out / "trajectory.npz") as data:
        end = data["com"][-1, :2]
    goal = np.array([problem.goal.x, problem.goal.y])
    assert np.linalg.norm(end - goal) <= problem.goal.tolerance + 0.1, (end, goal)
    assert not (out / "trajectory.rejected.npz").exists()
    replay = report["summary"]["replay"]
    assert report["summary"]["verdict"] == "verified-walks", (replay["failures"], result.stdout)
    assert result.returncode == 0
