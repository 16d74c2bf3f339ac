import json

import numpy as np
import pytest

from hexopt.cli import main
from hexopt.io.terrain_file import save_terrain
from hexopt.io.trajectory_file import load_trajectory
from hexopt.pipeline.trajectory import optimize_to_folder
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.optimize import optimize_plan
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.standard_plans import tripod_walk_plan
from hexopt.verify import verify_trajectory

FAST = TrajoptOptions(knots_per_phase=4)


@pytest.fixture(scope="module")
def plan(robot, flat):
    return tripod_walk_plan(robot, flat, n_steps=2, step_length=0.08)


@pytest.fixture(scope="module")
def walk(tmp_path_factory, robot, flat, plan):
    out = tmp_path_factory.mktemp("walk")
    return optimize_to_folder(plan, flat, robot, FAST, out)


def test_flat_tripod_walk_converges_and_passes_every_check(walk):
    """A 2-step flat tripod walk converges and its WRITTEN file passes every verification check."""
    assert walk.outcome.result.converged, walk.outcome.result.summary()
    assert walk.outcome.verification.passed, walk.outcome.verification.format_table()
    assert walk.trajectory_path.name == "trajectory.npz"
    report = json.loads(walk.report_path.read_text())
    assert report["passed"] and report["solver"]["status"] == walk.outcome.result.status
    assert report["trajectory"] == "trajectory.npz"
    assert {c["name"] for c in report["verification"]["checks"]} >= {
        "base_wrench_residual",
        "force_qp_residual",
        "swing_clearance",
        "stance_drift",
    }
    for stage in ("build", "setup", "solve"):
        assert report["solver"]["times"][stage] >= 0.0
    assert [s["name"] for s in report["stages"]] == ["trajectory NLP", "verification"]


def test_walk_follows_the_plan(walk, plan):
    """The body ends near the plan's final pose and the swing feet reach the step height."""
    traj = load_trajectory(walk.trajectory_path)
    final = np.asarray(plan.phases[-1].body.position)
    assert np.linalg.norm(traj.knots.q[-1, :2] - final[:2]) < 0.02
    swing = ~traj.dense.contact
    lift = traj.dense.feet[..., 2] - traj.terrain.height(
        traj.dense.feet[..., 0], traj.dense.feet[..., 1]
    )
    assert lift[swing].max() >= 0.8 * plan.phases[0].step_height - 1e-6
    assert traj.knots.t[-1] == pytest.approx(plan.duration)


def test_cost_terms_are_reported_and_sum_to_the_objective(walk):
    """Every documented cost term is reported and their sum is the objective."""
    terms = walk.outcome.result.cost_terms
    assert set(terms) >= {"torque", "force_rate", "joint_velocity", "posture", "body_level"}
    assert sum(terms.values()) == pytest.approx(walk.outcome.result.objective, rel=1e-6)


def test_scaled_forces_in_the_file_are_caught(walk):
    """Forces scaled by 1.1 fail the base-wrench check; the OSQP second opinion still passes."""
    traj = load_trajectory(walk.trajectory_path)
    report = verify_trajectory(traj.with_knots(forces=traj.knots.forces * 1.1))
    assert not report["base_wrench_residual"].passed
    assert report["force_qp_residual"].passed


def test_moved_foot_in_the_file_is_caught(walk):
    """A stance foot's foothold moved by 3 mm fails the drift check, naming that foot."""
    traj = load_trajectory(walk.trajectory_path)
    footholds = traj.knots.footholds.copy()
    footholds[:, 1, 1] += 0.003
    report = verify_trajectory(traj.with_knots(footholds=footholds))
    assert not report["stance_drift"].passed
    assert traj.foot_names[1] in report["stance_drift"].where


def test_moved_joint_breaks_the_integration_rule(walk):
    """Changing one joint angle at one knot breaks the integration rule and the kinematics."""
    traj = load_trajectory(walk.trajectory_path)
    q = traj.knots.q.copy()
    q[3, 8] += 0.01
    report = verify_trajectory(traj.with_knots(q=q))
    assert not report["integration_q"].passed
    assert not report.passed


@pytest.mark.slow
def test_too_low_torque_limits_are_reported_infeasible_by_name(robot, flat, plan):
    """With 2 % of the URDF torque limits the NLP fails and names the torque constraint (at a
    knot, or at a dynamics sample inside an interval)."""
    options = FAST.with_(tau_scale=0.02, max_iter=40)
    result = optimize_plan(plan, flat, robot, options)
    assert not result.converged and result.infeasible, result.summary()
    worst = result.diagnosis.relaxed[0]
    assert worst.block in ("torque_limits", "interval_torque_limits")
    assert worst.block in result.summary()
    assert worst.time >= 0.0 and worst.detail.split()[0] in robot.joint_names  # "joint[ sN]"
    assert result.to_dict()["diagnosis"]["infeasible"] is True


def test_cli_optimize_then_verify(tmp_path, robot, flat):
    """`hexopt optimize` writes a verified trajectory.npz and `hexopt verify` exits 0 on it."""
    plan = tripod_walk_plan(robot, flat, n_steps=1, step_length=0.06)
    save_terrain(flat, tmp_path / "terrain.npz")
    plan = plan.__class__(**{**plan.__dict__, "terrain": "terrain.npz"})
    plan.save(tmp_path / "plan.json")
    out = tmp_path / "out"
    code = main(["optimize", str(tmp_path / "plan.json"), "--out", str(out),
                 "--knots-per-phase", "4"])  # fmt: skip
    assert code == 0
    assert (out / "trajectory.npz").is_file() and (out / "report.json").is_file()
    assert main(["verify", str(out / "trajectory.npz")]) == 0


def test_cli_failure_writes_no_success_file(tmp_path, robot, flat):
    """A non-converging solve exits 4 and leaves only trajectory.rejected.npz + report.json."""
    plan = tripod_walk_plan(robot, flat, n_steps=1, step_length=0.06)
    save_terrain(flat, tmp_path / "terrain.npz")
    plan = plan.__class__(**{**plan.__dict__, "terrain": "terrain.npz"})
    plan.save(tmp_path / "plan.json")
    out = tmp_path / "out"
    code = main(["optimize", str(tmp_path / "plan.json"), "--out", str(out),
                 "--knots-per-phase", "3", "--max-iter", "3", "--no-diagnose"])  # fmt: skip
    assert code == 4
    assert not (out / "trajectory.npz").exists()
    assert (out / "trajectory.rejected.npz").is_file()
    assert json.loads((out / "report.json").read_text())["passed"] is False


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fractal", "rubble"])
def test_rough_terrain_walk_passes_every_check(tmp_path, robot, name):
    """A 4-step tripod walk over rough terrain converges and its file passes every check."""
    params = {"length": 2.0, "width": 1.2, "seed": 1, "flat_start": 0.1}
    terrain = make_terrain(name, **params)
    plan = tripod_walk_plan(robot, terrain, n_steps=4, step_length=0.1)
    outcome = optimize_to_folder(
        plan, terrain, robot, TrajoptOptions(knots_per_phase=4), tmp_path
    ).outcome
    assert outcome.result.converged, outcome.result.summary()
    assert outcome.verification.passed, outcome.verification.format_table()


@pytest.mark.slow
@pytest.mark.solvers
def test_fatrop_solves_a_flat_step(robot, flat):
    """fatrop solves a one-step flat walk (force-rate term dropped) and its trajectory verifies."""
    plan = tripod_walk_plan(robot, flat, n_steps=1, step_length=0.06)
    result = optimize_plan(plan, flat, robot, FAST.with_(solver="fatrop", diagnose=False))
    assert result.converged, result.summary()
    assert verify_trajectory(result.trajectory, robot=robot).passed


@pytest.mark.slow
@pytest.mark.solvers
def test_fatrop_solves_a_two_step_walk_with_the_stance_band(robot, flat):
    """With stance positions as a ±0.1 mm band (fatrop's declared need), fatrop converges on
    the two-step flat walk within 150 iterations and the trajectory verifies (as equalities
    its regularisation ran away there: see hexopt.trajopt.backends.fatrop_)."""
    plan = tripod_walk_plan(robot, flat, n_steps=2, step_length=0.06)
    options = FAST.with_(solver="fatrop", diagnose=False, max_iter=150)
    result = optimize_plan(plan, flat, robot, options)
    assert result.converged, result.summary()
    assert verify_trajectory(result.trajectory, robot=robot).passed


def test_iteration_callback_counts_every_solver_iteration(robot, flat):
    """on_iteration sees 0 (the initial point), then each iteration up to the final count."""
    plan = tripod_walk_plan(robot, flat, n_steps=1, step_length=0.06)
    seen: list[int] = []
    result = optimize_plan(plan, flat, robot, FAST.with_(diagnose=False), on_iteration=seen.append)
    assert result.converged, result.summary()
    assert seen == list(range(result.iterations + 1))


def test_solve_time_splits_into_nlp_functions_and_solver(walk):
    """The report splits IPOPT's solve time into CasADi function evaluations and the rest."""
    from hexopt.pipeline.report import _solve_split, solver_facts

    facts = solver_facts(walk.outcome.result)
    assert 0.0 < facts["function_time"] < facts["solve_time"]
    assert facts["function_time"] + facts["solver_time"] == pytest.approx(facts["solve_time"])
    assert "s NLP functions" in _solve_split(facts)
