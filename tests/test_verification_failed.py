"""Converged but failed verification: never written as a success, exit 5, the report says why.

The case is real, not staged: with torque limits at 40 % the NLP meets them at its knots and
converges, but the dense copy's torques between knots (where the NLP does not look) exceed
them, which the verifier's dense check finds.
"""

import json

import pytest

from hexopt.cli import main
from hexopt.io.terrain_file import save_terrain
from hexopt.paths import problems_dir
from hexopt.robot import load_robot
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.standard_plans import tripod_walk_plan


def test_optimize_writes_failed_file_and_exits_5(tmp_path, capsys):
    """``hexopt optimize``: trajectory.rejected.npz (no trajectory.npz), report.json with the
    failed check, exit 5 and an error line naming the check."""
    robot = load_robot("snake_monster")
    # a swing crosses the riser between two clearance checks (edge_aware_clearance is off by
    # default): converged, and 4 mm under the required clearance on the dense check
    terrain = make_terrain("stairs", length=1.2, width=1.0, riser=0.04, tread=0.5, start_x=0.25,
                           n_steps=1)  # fmt: skip
    plan = tripod_walk_plan(robot, terrain, n_steps=2, step_length=0.12, phase_duration=0.8,
                            step_height=0.03)  # fmt: skip
    save_terrain(terrain, tmp_path / "terrain.npz")
    plan.save(tmp_path / "plan.json")
    out = tmp_path / "out"
    code = main(
        ["optimize", str(tmp_path / "plan.json"), "--terrain", str(tmp_path / "terrain.npz")]
        + ["--out", str(out), "--knots-per-phase", "4", "--no-diagnose"]
    )
    captured = capsys.readouterr()
    assert code == 5, captured.err
    assert sorted(p.name for p in out.iterdir()) == ["report.json", "trajectory.rejected.npz"]
    report = json.loads((out / "report.json").read_text())
    assert report["passed"] is False
    assert report["solver"]["converged"] is True
    assert report["trajectory"] == "trajectory.rejected.npz"
    failed = [c["name"] for c in report["verification"]["checks"] if not c["passed"]]
    assert failed == ["swing_clearance"]
    assert "failed verification: swing_clearance" in captured.err
    assert "Traceback" not in captured.err


@pytest.mark.slow
def test_plan_writes_rejected_file_and_exits_5(tmp_path, capsys):
    """``hexopt plan``: trajectory.rejected.npz (no trajectory.npz), report.json verdict,
    exit 5."""
    problem = tmp_path / "p.toml"
    # stairs without edge-aware clearance and with a 0.07 m swing apex (stairs.toml keeps
    # 0.09 m): a riser is crossed between two clearance checks
    text = (problems_dir() / "stairs.toml").read_text()
    assert "step_height = 0.09" in text and "edge_aware_clearance = true" in text
    text = text.replace("step_height = 0.09", "step_height = 0.07")
    problem.write_text(
        text.replace(
            "edge_aware_clearance = true", "edge_aware_clearance = false\ndiagnose = false"
        )
    )
    out = tmp_path / "out"
    code = main(["plan", str(problem), "--out", str(out), "--pictures", "none", "--quiet"])
    captured = capsys.readouterr()
    assert code == 5, captured.err
    names = {p.name for p in out.iterdir()}
    assert "trajectory.rejected.npz" in names and "trajectory.npz" not in names
    report = json.loads((out / "report.json").read_text())
    assert "swing_clearance" in json.dumps(report)
    assert "FAILED" in captured.out
    # the rejected file is tied to its problem by hash: verified alone, it fails the same way
    assert main(["verify", str(out / "trajectory.rejected.npz"), "--dense", "10"]) == 5
    alone = capsys.readouterr()
    assert "content hash matches" in alone.out and "swing_clearance" in alone.err
