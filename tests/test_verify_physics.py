"""Physical parameters of the verifier: from the robot and the problem, never the file alone."""

import subprocess
import sys
from dataclasses import fields, replace

import pytest

from hexopt.errors import ConfigError
from hexopt.io.trajectory_file import write_trajectory
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.static import standing_trajectory
from hexopt.verify import verify_trajectory
from hexopt.verify.physics import DEFAULTS, PhysicsLimits, reconcile
from hexopt.verify.provenance import stamp


@pytest.fixture(scope="module")
def standing(robot):
    return standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))


def test_defaults_are_the_optimisers_defaults():
    """The verifier's defaults equal TrajoptOptions' defaults (it may not import trajopt)."""
    options = TrajoptOptions()
    for name, value in DEFAULTS.items():
        assert getattr(options, name) == value, name
    assert {f.name for f in fields(PhysicsLimits)} == {"mu", *DEFAULTS}


def test_reconcile_keeps_the_stricter_value_of_each_parameter():
    """Looser claims are ignored, stricter ones used; every difference is noted."""
    trusted = PhysicsLimits(mu=0.9)
    looser = {"mu": 10.0, "min_normal_force": 0.0, "clearance": 0.0, "clearance_ramp": 0.5,
              "com_margin": -1.0, "tau_scale": 100.0, "velocity_scale": 5.0}  # fmt: skip
    used, notes = reconcile(trusted, looser)
    assert used == trusted
    assert len(notes) == len(looser)
    stricter = {"mu": 0.5, "min_normal_force": 3.0, "clearance": 0.05, "clearance_ramp": 0.1,
                "com_margin": 0.02, "tau_scale": 0.5, "velocity_scale": 0.5}  # fmt: skip
    used, notes = reconcile(trusted, stricter)
    assert used == PhysicsLimits(**stricter)
    assert all("the file's stricter" in note for note in notes)


def test_reconcile_ignores_unreadable_claims():
    """Non-numbers, booleans and NaN in the file cannot change the trusted values."""
    trusted = PhysicsLimits(mu=0.9)
    used, notes = reconcile(trusted, {"mu": float("nan"), "tau_scale": True, "clearance": "x"})
    assert used == trusted
    assert len(notes) == 1 and "mu = nan" in notes[0]


def test_limits_are_validated():
    """Out-of-range physical parameters are a ConfigError naming the field."""
    with pytest.raises(ConfigError, match="mu"):
        PhysicsLimits(mu=0.0)
    with pytest.raises(ConfigError, match="clearance_ramp"):
        PhysicsLimits(mu=1.0, clearance_ramp=0.7)


def test_untied_file_uses_the_robots_own_values_and_says_so(robot, standing, tmp_path):
    """A file with no problem record is verified with the robot's mu and hexopt's defaults."""
    path = write_trajectory(tmp_path / "t.npz", replace(standing, mu=10.0, settings={}))
    report = verify_trajectory(path)
    assert report.limits["mu"] == robot.mu
    assert report.limits["min_normal_force"] == DEFAULTS["min_normal_force"]
    assert any("not tied to a problem" in note for note in report.notes)
    assert any("the file claims mu = 10" in note for note in report.notes)


def test_problem_recorded_by_hash_is_used_until_it_changes(robot, standing, tmp_path):
    """The problem file a trajectory records is used while its content hash matches."""
    problem = tmp_path / "p.toml"
    problem.write_text("[trajopt]\nmu = 0.5\nmin_normal_force = 2.0\n")
    path = write_trajectory(tmp_path / "t.npz", stamp(standing, robot, problem))
    report = verify_trajectory(path)
    assert report.limits["mu"] == 0.5 and report.limits["min_normal_force"] == 2.0
    assert any("content hash matches" in note for note in report.notes)
    assert not any("robot description changed" in note for note in report.notes)
    problem.write_text("[trajopt]\nmu = 5.0\n")
    report = verify_trajectory(path)
    assert report.limits["mu"] == robot.mu
    assert any("has changed" in note for note in report.notes)


def test_problem_argument_overrides(robot, standing, tmp_path):
    """``--problem`` (``problem=``) gives the settings; the standing robot fails a 1 m margin."""
    problem = tmp_path / "p.toml"
    problem.write_text("[trajopt]\ncom_margin = 1.0\n")
    report = verify_trajectory(standing, robot=robot, problem=problem)
    assert not report["support_polygon"].passed


def test_verify_prints_the_solver_status(standing, tmp_path, capsys):
    """``hexopt verify`` shows whether the solver converged, as the file records it."""
    from hexopt.cli import main

    solved = replace(standing, solver={"name": "ipopt", "status": "Maximum_Iterations_Exceeded",
                                       "converged": False, "iterations": 3})  # fmt: skip
    path = write_trajectory(tmp_path / "t.npz", solved)
    assert main(["verify", str(path), "--dense", "2"]) == 0
    out = capsys.readouterr().out
    assert "solver: ipopt did NOT converge (Maximum_Iterations_Exceeded, 3 iterations)" in out


def test_verify_never_imports_the_optimiser(standing, tmp_path):
    """Importing and running ``hexopt verify`` loads no module of ``hexopt.trajopt``."""
    path = write_trajectory(tmp_path / "t.npz", standing)
    code = (
        "import sys\n"
        "from hexopt.cli import main\n"
        f"code = main(['verify', {str(path)!r}, '--dense', '2'])\n"
        "bad = sorted(m for m in sys.modules if m.startswith('hexopt.trajopt'))\n"
        "assert not bad, bad\n"
        "assert code == 0, code\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
