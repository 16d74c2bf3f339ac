import numpy as np
import pytest

from hexopt.io.trajectory_file import write_trajectory
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.static import standing_trajectory
from hexopt.verify import verify_trajectory


@pytest.fixture(scope="module")
def standing(robot):
    return standing_trajectory(robot, make_terrain("flat", length=1.0, width=1.0))


def test_standing_still_passes_every_check(robot, standing, tmp_path):
    """A static-equilibrium standing trajectory, written to a file, passes all checks."""
    path = write_trajectory(tmp_path / "trajectory.npz", standing)
    report = verify_trajectory(path)
    assert report.passed, report.format_table()
    names = {c.name for c in report.checks}
    for required in (
        "base_wrench_residual",
        "friction_cone",
        "min_normal_force",
        "swing_force_zero",
        "torque_limits",
        "joint_position_limits",
        "joint_velocity_limits",
        "stance_drift",
        "swing_clearance",
        "integration_q",
        "integration_v",
        "force_qp_residual",
    ):
        assert required in names
    assert report["force_qp_residual"].value < 1e-6 * robot.mass * 9.81


def test_scaled_forces_fail_the_wrench_check(standing):
    """Scaling every force by 1.2 breaks the base-wrench balance (and only the QP still holds)."""
    tampered = standing.with_knots(forces=standing.knots.forces * 1.2)
    report = verify_trajectory(tampered)
    assert not report.passed
    assert not report["base_wrench_residual"].passed
    assert report["force_qp_residual"].passed  # the motion itself is still realisable


def test_moved_foot_fails_the_drift_check(standing):
    """Moving one foothold by 5 mm makes that stance foot drift; the check names the foot."""
    footholds = standing.knots.footholds.copy()
    footholds[:, 2, 0] += 0.005
    report = verify_trajectory(standing.with_knots(footholds=footholds))
    assert not report["stance_drift"].passed
    assert standing.foot_names[2] in report["stance_drift"].where


def test_wrong_integration_is_caught(standing):
    """A velocity at one knot that the rule does not produce fails the integration checks."""
    v = standing.knots.v.copy()
    v[2, 0] = 0.1
    report = verify_trajectory(standing.with_knots(v=v))
    assert not report["integration_v"].passed
    assert not report["integration_q"].passed


def test_friction_and_swing_force_violations_are_caught(standing):
    """A tangential push beyond mu f_n and a force on a foot declared in swing both fail."""
    forces = standing.knots.forces.copy()
    forces[1, 0, 0] += 2.0 * standing.mu * forces[1, 0, 2]
    report = verify_trajectory(standing.with_knots(forces=forces))
    assert not report["friction_cone"].passed
    contact = standing.knots.contact.copy()
    contact[2, 1] = False
    report = verify_trajectory(standing.with_knots(contact=contact))
    assert not report["swing_force_zero"].passed


def test_torque_limits_use_the_scaled_limits(standing):
    """The same trajectory fails the torque check when the file says limits were scaled down."""
    tight = standing.__class__(
        **{**standing._fields(), "settings": {**standing.settings, "tau_scale": 0.01}}
    )
    report = verify_trajectory(tight)
    assert not report["torque_limits"].passed
    assert np.isfinite(report["torque_limits"].value)


def test_support_polygon_margin_is_checked(standing):
    """Standing is inside the hexagon by a few cm; asking a 1 m margin fails the check."""
    ok = standing.__class__(
        **{**standing._fields(), "settings": {**standing.settings, "com_margin": 0.01}}
    )
    assert verify_trajectory(ok)["support_polygon"].passed
    far = standing.__class__(
        **{**standing._fields(), "settings": {**standing.settings, "com_margin": 1.0}}
    )
    report = verify_trajectory(far)
    assert not report["support_polygon"].passed
    assert 0.01 < report["support_polygon"].value < 1.0


@pytest.mark.parametrize("vertical_share", [1.0, -0.2], ids=["realisable", "pulling"])
def test_force_qp_at_its_tolerance_finds_what_the_tight_tolerance_finds(
    robot, monkeypatch, vertical_share
):
    """The verifier's QP runs at OSQP tolerance 1e-8 and relies on polishing for an exact
    answer; forced onto its unpolished fallback (tolerance 1e-10) it finds the same residual,
    for a realisable wrench (≈ 0) and for one only pulling feet could make (the distance)."""
    import pinocchio as pin

    import hexopt.verify.force_qp as force_qp

    model, data = robot.model, robot.model.createData()
    q = robot.standing_configuration()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = np.array([pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3, :6]
                    for f in robot.foot_frame_ids])  # fmt: skip
    weight = robot.mass * 9.81
    wrench = np.array([0.3, -0.2, vertical_share * weight, 0.1, -0.4, 0.05])
    normals = np.tile([0.0, 0.0, 1.0], (6, 1))
    polished = force_qp.solve_force_qp(jac, wrench, normals, 0.7)
    monkeypatch.setattr(force_qp, "POLISHED", 99)  # no polish counts as successful
    tight = force_qp.solve_force_qp(jac, wrench, normals, 0.7)
    assert polished.residual == pytest.approx(tight.residual, abs=1e-6 * weight)
    if vertical_share > 0:
        assert polished.residual < 1e-6 * weight
        np.testing.assert_allclose(polished.forces, tight.forces, atol=1e-5 * weight)
    else:
        assert polished.residual > 0.1 * weight
