"""Every shipped problem is solved and verified end to end (slow: CI runs `pytest -m slow`).

Each run goes through :func:`hexopt.pipeline.run_problem` exactly as ``hexopt plan`` does; the
facts of each run (phases, steps, distance, solve time, verdict) are appended to
``$HEXOPT_E2E_LOG`` when that variable names a file, for the closing note.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from hexopt.io.problem import load_problem
from hexopt.io.trajectory_file import load_trajectory
from hexopt.paths import problems_dir
from hexopt.pipeline import customise_problem, format_summary, run_problem

PROBLEMS = sorted(problems_dir().glob("*.toml"))
#: The default problem runs through the command line, with every picture, in test_e2e_cli.
SOLVED_HERE = [p for p in PROBLEMS if p.stem != "default"]


def test_the_issue_problems_are_shipped():
    """The problems the issue asks for are in problems/."""
    names = {p.stem for p in PROBLEMS}
    wanted = {"default", "flat", "slope", "stairs", "stepping_stones", "gap", "rubble", "real_dem"}
    assert wanted <= names, sorted(wanted - names)


@pytest.mark.slow
@pytest.mark.parametrize("path", SOLVED_HERE, ids=[p.stem for p in SOLVED_HERE])
def test_shipped_problem_is_solved_and_verified(path, tmp_path):
    """The problem's trajectory converges and passes every verification check."""
    problem = customise_problem(load_problem(path), out_dir=tmp_path / "out")
    result = run_problem(problem, pictures="none", progress=False, echo=lambda line: None)
    summary = format_summary(result)
    log = os.environ.get("HEXOPT_E2E_LOG")
    if log:
        with open(log, "a") as stream:
            stream.write(summary + "\n\n")
    print(summary)
    assert result.converged, summary
    assert result.verified, summary
    out = tmp_path / "out"
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["verdict"] == "verified"
    assert all(check["passed"] for check in report["verification"]["checks"])
    trajectory = load_trajectory(out / "trajectory.npz")
    goal = np.array([problem.goal.x, problem.goal.y])
    end = trajectory.knots.com[-1, :2]
    assert np.linalg.norm(end - goal) <= problem.goal.tolerance + 0.1, (end, goal)
    assert not (out / "trajectory.rejected.npz").exists()
