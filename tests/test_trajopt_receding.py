import json
from dataclasses import replace

import numpy as np
import pytest

from hexopt.cli import main
from hexopt.errors import ConfigError
from hexopt.io.terrain_file import save_terrain
from hexopt.pipeline.trajectory import REJECTED_NAME, optimize_and_verify, verify_result
from hexopt.trajopt.optimize import optimize_plan
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.receding import optimize_receding
from hexopt.trajopt.seams import check_seam
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.trajopt.stitching import RecedingResult

#: 4 phases in windows of 3 overlapping by 1: windows 0-2 (keeps 0-1) and 2-3.
TWO_WINDOWS = TrajoptOptions(knots_per_phase=4, window_phases=3, overlap_phases=1)


@pytest.fixture(scope="module")
def plan(robot, flat):
    return tripod_walk_plan(robot, flat, n_steps=4, step_length=0.08)


@pytest.fixture(scope="module")
def outcome(robot, flat, plan):
    out = optimize_and_verify(plan, flat, robot, TWO_WINDOWS)
    assert isinstance(out.result, RecedingResult)
    return out


@pytest.mark.slow
def test_two_window_flat_walk_converges_and_the_stitched_trajectory_verifies(outcome, plan):
    """Both windows converge; the stitched trajectory covers the plan and passes every check."""
    out = outcome
    result = out.result
    assert result.converged, result.summary()
    assert [w.converged for w in result.windows] == [True, True]
    assert out.verification.passed, out.verification.format_table()
    assert out.file_name == "trajectory.npz"
    knots = out.trajectory.knots
    assert knots.n == len(plan.phases) * 4 + 1
    assert knots.t[-1] == pytest.approx(plan.duration)
    np.testing.assert_allclose(knots.v[[0, -1]], 0.0, atol=1e-12)  # rest at both ends
    assert result.iterations == sum(w.iterations for w in result.windows)
    assert "window 2/2" in result.summary()
    report = result.to_dict()
    assert [w["converged"] for w in report["windows"]] == [True, True]
    assert report["seams"][0]["knot"] == 8 and report["seams"][0]["passed"]


@pytest.mark.slow
def test_seams_are_continuous_in_state_and_consistent_with_the_dynamics(outcome, robot):
    """At the seam the later window starts from the earlier's state; q, v integrate into it
    from the earlier window's last kept interval; the seam's forces realise its motion."""
    out = outcome
    (seam,) = out.result.seams
    assert seam.passed, seam
    assert seam.state_jump == 0.0
    kn = out.trajectory.knots
    k = seam.knot
    again = check_seam(
        robot, kn.t, kn.q, kn.v, kn.a, kn.forces, k, (kn.q[k], kn.v[k], kn.forces[k])
    )
    assert again.integration_residual < 1e-6 and again.wrench_residual < 1e-4


@pytest.mark.slow
def test_a_broken_seam_is_detected_and_the_trajectory_rejected(outcome, robot):
    """Shifting the later window's knots by 1 mm breaks the seam: the seam check and the
    independent verifier both reject it, and the pipeline names the file as rejected."""
    out = outcome
    result = out.result
    (seam,) = result.seams
    kn = result.trajectory.knots
    q = kn.q.copy()
    q[seam.knot :, 0] += 1e-3
    broken = check_seam(robot, kn.t, q, kn.v, kn.a, kn.forces, seam.knot,
                        (kn.q[seam.knot], kn.v[seam.knot], kn.forces[seam.knot]))  # fmt: skip
    assert not broken.passed and broken.integration_residual > 5e-4 and broken.state_jump > 5e-4
    shifted = replace(result.trajectory, knots=replace(kn, q=q))
    rejected = verify_result(replace(result, trajectory=shifted), robot, TWO_WINDOWS)
    assert not rejected.verified
    assert "integration_q" in {c.name for c in rejected.verification.failed}
    assert rejected.file_name == REJECTED_NAME


def test_a_window_that_does_not_converge_stops_the_run_and_is_never_a_success(robot, flat, plan):
    """optimize_plan solves window options in windows; with a 3-iteration limit the first
    window fails: no later window is solved, the result is not converged and the pipeline
    names the stitched trajectory as rejected."""
    options = TWO_WINDOWS.with_(max_iter=3, diagnose=False)
    result = optimize_plan(plan, flat, robot, options)
    assert isinstance(result, RecedingResult)
    assert not result.converged and len(result.windows) == 1 and result.n_windows == 2
    assert result.status.startswith("window 1 of 2 failed")
    assert result.trajectory.knots.n == result.windows[0].window.n_knots
    assert verify_result(result, robot, options).file_name == REJECTED_NAME


def test_receding_without_windows_is_one_config_error(robot, flat, plan):
    """optimize_receding with window_phases = 0 raises a ConfigError naming window_phases."""
    with pytest.raises(ConfigError) as info:
        optimize_receding(plan, flat, robot, TrajoptOptions(knots_per_phase=4))
    assert info.value.field == "window_phases"


def _saved_plan(tmp_path, plan, flat):
    save_terrain(flat, tmp_path / "terrain.npz")
    replace(plan, terrain="terrain.npz").save(tmp_path / "plan.json")
    return str(tmp_path / "plan.json")


def test_cli_bad_window_flags_are_one_clear_error_and_write_nothing(tmp_path, plan, flat, capsys):
    """`hexopt optimize --window-phases 4 --overlap-phases 4` exits non-zero with one error line
    naming the option, no traceback, and creates no output folder."""
    out = tmp_path / "out"
    code = main(["optimize", _saved_plan(tmp_path, plan, flat), "--out", str(out),
                 "--window-phases", "4", "--overlap-phases", "4"])  # fmt: skip
    err = capsys.readouterr().err
    assert code != 0 and not out.exists()
    assert "overlap_phases" in err and "Traceback" not in err


@pytest.mark.slow
def test_cli_optimize_in_windows_reports_every_window(tmp_path, plan, flat, capsys):
    """`hexopt optimize --window-phases 3 --overlap-phases 1` writes a verified trajectory.npz;
    its report lists both windows and the seam; the summary prints a line per window."""
    out = tmp_path / "out"
    flags = ["--knots-per-phase", "4", "--window-phases", "3", "--overlap-phases", "1"]
    code = main(["optimize", _saved_plan(tmp_path, plan, flat), "--out", str(out), *flags])
    assert code == 0
    assert "window 1/2" in capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())
    assert report["passed"] and len(report["solver"]["windows"]) == 2
    assert [s["passed"] for s in report["solver"]["seams"]] == [True]
