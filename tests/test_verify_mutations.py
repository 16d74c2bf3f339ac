"""Every verifier check rejects: a real walk with swing phases, tampered so that check must fail.

Each test starts from the optimiser's two-step tripod walk (``walk`` fixture, solved once per
session), changes the file's data (forces, torques, contacts, terrain, the robot's limits) or
its claims, keeps everything else consistent where the physics allows it (torques, feet and CoM
recomputed with Pinocchio; forces rebalanced so the base wrench still holds) and asserts the
named check fails, with the set of failing checks where it is exactly determined.
"""

import shutil
from dataclasses import replace

import numpy as np
import pytest

from hexopt.paths import robots_dir
from hexopt.robot import load_robot
from hexopt.verify import verify_trajectory
from hexopt.verify.kinematics import evaluate_grid, foot_frame_ids
from hexopt.verify.verify import loaded_feet


def _verify(walk, trajectory, robot=None):
    base_robot, options, _ = walk
    return verify_trajectory(trajectory, robot=robot or base_robot, settings=options)


def _failed(report):
    return {c.name for c in report.failed}


def _recomputed(robot, trajectory, **arrays):
    """Knot arrays replaced, with tau, feet and com recomputed from (q, v, a, forces)."""
    kn = trajectory.knots
    grid = {n: getattr(kn, n) for n in ("q", "v", "a", "forces")} | arrays
    ids = foot_frame_ids(robot.model, trajectory.foot_names)
    dyn = evaluate_grid(robot.model, grid["q"], grid["v"], grid["a"], grid["forces"], ids)
    return trajectory.with_knots(**arrays, tau=dyn.residual[:, 6:], feet=dyn.feet, com=dyn.com)


def _rebalanced(robot, q, forces, foot, new_force, others):
    """Forces with ``forces[foot] = new_force`` and the least change on ``others`` that keeps
    the base rows of sum J^T f (the base wrench) unchanged."""
    ids = foot_frame_ids(robot.model, tuple(robot.foot_frames))
    dyn = evaluate_grid(robot.model, q[None], np.zeros((1, robot.nv)), np.zeros((1, robot.nv)),
                        forces[None], ids)  # fmt: skip
    jac = dyn.jacobians[0][:, :, :6]  # [nf, 3, 6]
    out = forces.copy()
    delta = new_force - forces[foot]
    out[foot] = new_force
    target = -jac[foot].T @ delta
    matrix = np.hstack([jac[i].T for i in others])  # [6, 3 len(others)]
    change = np.linalg.lstsq(matrix, target, rcond=None)[0].reshape(len(others), 3)
    assert np.allclose(matrix @ change.ravel(), target, atol=1e-9)
    out[list(others)] += change
    return out


def _squeezed(trajectory, magnitude):
    """Internal squeeze between two loaded feet at every knot where both are loaded: forces
    along the line between the feet, equal and opposite (no net force, no net moment)."""
    kn = trajectory.knots
    loaded = loaded_feet(kn.contact)
    together = loaded.T.astype(int) @ loaded.astype(int)
    np.fill_diagonal(together, -1)
    i, j = np.unravel_index(np.argmax(together), together.shape)
    both = loaded[:, i] & loaded[:, j]
    forces = kn.forces.copy()
    line = kn.feet[:, i] - kn.feet[:, j]
    line /= np.linalg.norm(line, axis=1, keepdims=True)
    forces[both, i] += magnitude * line[both]
    forces[both, j] -= magnitude * line[both]
    return forces, both


def test_the_walk_has_swing_phases_and_passes(walk):
    """The fixture walk swings feet (so swing checks are not vacuous) and passes every check."""
    _, _, trajectory = walk
    assert (~trajectory.knots.contact).any()
    report = _verify(walk, trajectory)
    assert report.passed, report.format_table()


def test_base_wrench_residual(walk):
    """Forces scaled by 1.2 at one knot (torques recomputed): only the base wrench fails."""
    robot, _, trajectory = walk
    forces = trajectory.knots.forces.copy()
    forces[3] *= 1.2
    report = _verify(walk, _recomputed(robot, trajectory, forces=forces))
    assert _failed(report) == {"base_wrench_residual"}


def test_friction_cone_squeeze(walk):
    """An internal squeeze between two stance feet (torques recomputed) leaves the cone."""
    robot, _, trajectory = walk
    forces, both = _squeezed(trajectory, 60.0)
    assert both.sum() >= 2
    report = _verify(walk, _recomputed(robot, trajectory, forces=forces))
    assert "friction_cone" in _failed(report)
    assert _failed(report) <= {"friction_cone", "torque_limits"}


def test_squeeze_with_mu_lie_fails_hexopt_verify_naming_friction(walk, tmp_path, capsys):
    """The issue's file: a squeeze outside the robot's mu = 0.9 cone, with mu = 10 (and a
    looser tau_scale) written into the file, fails ``hexopt verify`` naming friction."""
    from hexopt.cli import main
    from hexopt.io.trajectory_file import write_trajectory

    robot, _, trajectory = walk
    forces, _ = _squeezed(trajectory, 40.0)
    lie = _recomputed(robot, trajectory, forces=forces)
    lie = replace(lie, mu=10.0, settings={**lie.settings, "tau_scale": 100.0})
    path = write_trajectory(tmp_path / "lie.npz", lie)
    code = main(["verify", str(path), "--dense", "2"])
    out = capsys.readouterr()
    assert code == 5
    assert "FAIL  friction_cone" in out.out
    assert "friction_cone" in out.err
    assert "the file claims mu = 10" in out.out
    assert "the file claims tau_scale = 100" in out.out


def test_min_normal_force(walk):
    """One foot of the final all-feet stance unloaded to 0.5 N, the others take its load."""
    robot, _, trajectory = walk
    kn = trajectory.knots
    k = kn.n - 1
    assert kn.contact[k].all()
    new = kn.forces[k, 0] * 0.5 / kn.forces[k, 0, 2]
    forces = kn.forces.copy()
    forces[k] = _rebalanced(robot, kn.q[k], kn.forces[k], 0, new, range(1, kn.forces.shape[1]))
    report = _verify(walk, _recomputed(robot, trajectory, forces=forces))
    assert _failed(report) == {"min_normal_force"}
    assert trajectory.foot_names[0] in report["min_normal_force"].where


def test_swing_force_zero(walk):
    """A 2 N push on a swinging foot, balanced by the stance feet: only swing force fails."""
    robot, _, trajectory = walk
    kn = trajectory.knots
    loaded = loaded_feet(kn.contact)
    k = int(np.flatnonzero((~kn.contact).any(axis=1))[1])
    foot = int(np.flatnonzero(~kn.contact[k])[0])
    forces = kn.forces.copy()
    forces[k] = _rebalanced(robot, kn.q[k], kn.forces[k], foot, np.array([0.0, 0.0, 2.0]),
                            np.flatnonzero(loaded[k]))  # fmt: skip
    report = _verify(walk, _recomputed(robot, trajectory, forces=forces))
    assert _failed(report) == {"swing_force_zero"}


def test_torque_limits_from_a_stricter_claim(walk):
    """The file claims torque limits at 20 %: the stricter claim is used and torques fail
    (at the knots and, as the dense copy contains the knots, in the dense copy too)."""
    _, _, trajectory = walk
    claim = replace(trajectory, settings={**trajectory.settings, "tau_scale": 0.2})
    report = _verify(walk, claim)
    assert _failed(report) == {"torque_limits", "dense_torque_limits"}
    assert any("tau_scale" in note for note in report.notes)


def test_dense_torque_limits(walk):
    """Limits between the knot and the dense peak torque fail only the dense copy's check."""
    _, _, trajectory = walk
    first = _verify(walk, trajectory)
    knot, dense = first["torque_limits"].value, first["dense_torque_limits"].value
    assert dense > knot
    scale = trajectory.settings["tau_scale"] * (knot + dense) / 2
    claim = replace(trajectory, settings={**trajectory.settings, "tau_scale": scale})
    report = _verify(walk, claim)
    assert _failed(report) == {"dense_torque_limits"}


def test_torque_consistency(walk):
    """A file torque 0.01 N·m off the recomputed one fails only torque consistency."""
    _, _, trajectory = walk
    tau = trajectory.knots.tau.copy()
    tau[4, 2] += 0.01
    assert _failed(_verify(walk, trajectory.with_knots(tau=tau))) == {"torque_consistency"}


def test_kinematics_consistency(walk):
    """A file foot position 1 mm off forward kinematics fails only kinematics consistency."""
    _, _, trajectory = walk
    feet = trajectory.knots.feet.copy()
    feet[2, 1, 0] += 1e-3
    assert _failed(_verify(walk, trajectory.with_knots(feet=feet))) == {"kinematics_consistency"}


def test_quaternion_norm(walk):
    """A base quaternion of norm 1 + 1e-7 fails only the quaternion-norm check."""
    robot, _, trajectory = walk
    q = trajectory.knots.q.copy()
    q[3, 3:7] *= 1.0 + 1e-7
    report = _verify(walk, _recomputed(robot, trajectory, q=q))
    assert _failed(report) == {"quaternion_norm"}


def test_stance_foot_velocity(walk):
    """A swinging foot declared in contact at one knot mid-swing moves: stance velocity fails."""
    _, _, trajectory = walk
    kn = trajectory.knots
    swing = ~kn.contact
    k = next(k for k in range(1, kn.n - 1) if (swing[k - 1] & swing[k] & swing[k + 1]).any())
    foot = int(np.flatnonzero(swing[k - 1] & swing[k] & swing[k + 1])[0])
    contact = kn.contact.copy()
    contact[k, foot] = True
    report = _verify(walk, trajectory.with_knots(contact=contact))
    assert "stance_foot_velocity" in _failed(report)
    # the swing is now two shorter ones, whose clearance ramps up sooner after lift-off
    assert _failed(report) <= {"stance_foot_velocity", "swing_clearance"}


def test_support_polygon(walk):
    """The file claims a 0.5 m CoM margin: the stricter claim is used and the check fails."""
    _, _, trajectory = walk
    claim = replace(trajectory, settings={**trajectory.settings, "com_margin": 0.5})
    assert _failed(_verify(walk, claim)) == {"support_polygon"}


def test_stance_drift(walk):
    """A stance foothold moved 5 mm sideways over its whole stance: only stance drift fails."""
    _, _, trajectory = walk
    footholds = trajectory.knots.footholds.copy()
    foot = 0
    footholds[:, foot, 1] += 0.005
    report = _verify(walk, trajectory.with_knots(footholds=footholds))
    assert "stance_drift" in _failed(report)
    assert trajectory.foot_names[foot] in report["stance_drift"].where
    assert _failed(report) <= {"stance_drift", "support_polygon"}


def _with_terrain(trajectory, heights):
    from hexopt.terrain.heightmap import HeightMap

    old = trajectory.terrain
    return replace(trajectory, terrain=HeightMap(heights, old.resolution, old.origin, old.name))


def _cell(terrain, x, y):
    return (int(round((y - terrain.origin[1]) / terrain.resolution)),
            int(round((x - terrain.origin[0]) / terrain.resolution)))  # fmt: skip


def test_swing_clearance(walk):
    """A bump in the file's terrain under a swing foot's path fails only swing clearance."""
    robot, _, trajectory = walk
    de = trajectory.dense
    ids = foot_frame_ids(robot.model, trajectory.foot_names)
    feet = evaluate_grid(robot.model, de.q, de.v, de.a, de.forces, ids).feet
    holds = trajectory.knots.footholds[..., :2].reshape(-1, 2)
    away = np.linalg.norm(feet[..., None, :2] - holds, axis=-1).min(axis=-1)
    away = np.where(de.contact, 0.0, away)  # swing samples only
    k, foot = np.unravel_index(np.argmax(away), away.shape)
    assert away[k, foot] > 0.025
    x, y, z = feet[k, foot]
    heights = np.array(trajectory.terrain.heights)
    iy, ix = _cell(trajectory.terrain, x, y)
    heights[iy - 1 : iy + 2, ix - 1 : ix + 2] = z + 0.005
    report = _verify(walk, _with_terrain(trajectory, heights))
    assert _failed(report) == {"swing_clearance"}
    assert trajectory.foot_names[foot] in report["swing_clearance"].where


def test_footholds_on_terrain(walk):
    """A 5 mm pit in the file's terrain under one foothold fails only footholds-on-terrain."""
    _, _, trajectory = walk
    x, y, _ = trajectory.knots.footholds[0, 0]
    heights = np.array(trajectory.terrain.heights)
    iy, ix = _cell(trajectory.terrain, x, y)
    heights[iy - 3 : iy + 4, ix - 3 : ix + 4] -= 0.005
    report = _verify(walk, _with_terrain(trajectory, heights))
    assert _failed(report) == {"footholds_on_terrain"}


def _robot_with_limit(tmp_path, walk, attribute, shrink):
    """A copy of the robot whose joint with the largest use of ``attribute`` is narrowed."""
    robot, _, trajectory = walk
    folder = tmp_path / "robot"
    shutil.copytree(robots_dir() / "snake_monster", folder)
    urdf = folder / "snake_monster.urdf"
    qj, vj = trajectory.dense.q[:, 7:], trajectory.dense.v[:, 6:]
    if attribute == "velocity":
        j = int(np.argmax(np.abs(vj).max(axis=0) / robot.v_max))
    else:
        j = int(np.argmax(qj.max(axis=0)))
    name = robot.joint_names[j]
    text = urdf.read_text()
    start = text.index(f'<joint name="{name}"')
    end = text.index("</joint>", start)
    block = text[start:end]
    if attribute == "velocity":
        value = float(block.split('velocity="')[1].split('"')[0])
        new = block.replace(f'velocity="{block.split("velocity=")[1].split(chr(34))[1]}"',
                            f'velocity="{value * shrink}"')  # fmt: skip
    else:
        upper = block.split('upper="')[1].split('"')[0]
        new = block.replace(f'upper="{upper}"', f'upper="{qj[:, j].max() - shrink}"')
    urdf.write_text(text[:start] + new + text[end:])
    return load_robot(str(folder / "robot.toml")), name


def test_joint_position_limits(walk, tmp_path):
    """Verified with the robot's upper limit 0.01 rad below the walk's peak angle."""
    _, _, trajectory = walk
    robot, name = _robot_with_limit(tmp_path, walk, "position", 0.01)
    report = _verify(walk, trajectory, robot=robot)
    assert _failed(report) == {"joint_position_limits"}
    assert name in report["joint_position_limits"].where
    assert any("robot description changed" in n or "no robot hash" in n for n in report.notes)


def test_joint_velocity_limits(walk, tmp_path):
    """Verified with the robot's velocity limit halved on the fastest joint."""
    _, _, trajectory = walk
    robot, name = _robot_with_limit(tmp_path, walk, "velocity", 0.5)
    report = _verify(walk, trajectory, robot=robot)
    assert _failed(report) == {"joint_velocity_limits"}
    assert name in report["joint_velocity_limits"].where


@pytest.mark.parametrize(("name", "column"), [("q", 9), ("v", 8)])
def test_integration_rule_at_the_knots(walk, name, column):
    """The last knot's joint angle (rate) moved by 1e-5 (and the dense copy's last sample with
    it, torques, feet and CoM recomputed): only the integration of q (v) fails."""
    robot, _, trajectory = walk
    values = getattr(trajectory.knots, name).copy()
    values[-1, column] += 1e-5
    tampered = _recomputed(robot, trajectory, **{name: values})
    dense = getattr(tampered.dense, name).copy()
    dense[-1] = values[-1]
    report = _verify(walk, tampered.with_dense(**{name: dense}))
    assert _failed(report) == {f"integration_{name}"}


def test_dense_copy_rule(walk):
    """A dense sample's joint angle off the integration rule by 1e-5 rad fails only that rule."""
    _, _, trajectory = walk
    q = trajectory.dense.q.copy()
    q[5, 10] += 1e-5
    assert _failed(_verify(walk, trajectory.with_dense(q=q))) == {"dense_copy_rule"}


def test_dense_base_wrench_residual(walk):
    """Dense forces scaled by 1.2 at one sample fail only the dense base-wrench check."""
    _, _, trajectory = walk
    forces = trajectory.dense.forces.copy()
    forces[7] *= 1.2
    report = _verify(walk, trajectory.with_dense(forces=forces))
    assert _failed(report) == {"dense_base_wrench_residual"}


def test_dense_friction_cone(walk):
    """A squeeze between two stance feet at one dense sample fails only the dense cone."""
    _, _, trajectory = walk
    de = trajectory.dense
    k = int(np.flatnonzero(de.contact.sum(axis=1) >= 3)[3])
    i, j = np.flatnonzero(de.contact[k])[:2]
    robot = walk[0]
    ids = foot_frame_ids(robot.model, trajectory.foot_names)
    feet = evaluate_grid(robot.model, de.q[k : k + 1], de.v[k : k + 1], de.a[k : k + 1],
                         de.forces[k : k + 1], ids).feet[0]  # fmt: skip
    line = (feet[i] - feet[j]) / np.linalg.norm(feet[i] - feet[j])
    forces = de.forces.copy()
    forces[k, i] += 80.0 * line
    forces[k, j] -= 80.0 * line
    report = _verify(walk, trajectory.with_dense(forces=forces))
    assert "dense_friction_cone" in _failed(report)
    assert _failed(report) <= {"dense_friction_cone", "dense_torque_limits"}


def test_dense_min_normal_force(walk):
    """A dense foot pulling the ground (normal force < 0, balanced by the others) fails the
    dense minimum-normal-force check (and, a pull being outside every cone, the dense cone)."""
    robot, _, trajectory = walk
    de = trajectory.dense
    k = de.n - 1
    assert de.contact[k].all()
    forces = de.forces.copy()
    forces[k] = _rebalanced(robot, de.q[k], de.forces[k], 0, np.array([0.0, 0.0, -0.5]),
                            range(1, de.forces.shape[1]))  # fmt: skip
    report = _verify(walk, trajectory.with_dense(forces=forces))
    assert _failed(report) == {"dense_min_normal_force", "dense_friction_cone"}


def test_dense_swing_force_zero(walk):
    """A 2 N push on a swinging foot at a dense sample, balanced by the stance feet."""
    robot, _, trajectory = walk
    de = trajectory.dense
    k = int(np.flatnonzero((~de.contact).any(axis=1))[5])
    foot = int(np.flatnonzero(~de.contact[k])[0])
    forces = de.forces.copy()
    forces[k] = _rebalanced(robot, de.q[k], de.forces[k], foot, np.array([0.0, 0.0, 2.0]),
                            np.flatnonzero(de.contact[k]))  # fmt: skip
    report = _verify(walk, trajectory.with_dense(forces=forces))
    assert _failed(report) == {"dense_swing_force_zero"}


def test_force_qp_residual(walk):
    """No feet loaded at a knot mid-stance (forces removed): no contact forces can carry the
    robot there, so the force QP fails, whatever the file's forces (the base wrench with them)."""
    robot, _, trajectory = walk
    kn = trajectory.knots
    k = 3
    contact = kn.contact.copy()
    contact[k] = False
    forces = kn.forces.copy()
    forces[k - 1 : k + 1] = np.where(contact[k - 1 : k + 1, :, None], forces[k - 1 : k + 1], 0.0)
    forces[k - 1] = np.where(loaded_feet(contact)[k - 1, :, None], forces[k - 1], 0.0)
    tampered = _recomputed(robot, trajectory, forces=forces).with_knots(contact=contact)
    report = _verify(walk, tampered)
    assert "force_qp_residual" in _failed(report)
    assert not report["force_qp_residual"].passed
    assert report["force_qp_residual"].where.startswith(f"knot {k}")


@pytest.mark.parametrize("key", ["min_normal_force", "clearance", "com_margin"])
def test_empty_settings_do_not_drop_checks(walk, key):
    """A file with ``settings = {}`` is still checked with the problem's minimum normal force,
    clearance and CoM margin (the checks do not silently drop out)."""
    _, options, trajectory = walk
    bare = replace(trajectory, settings={})
    report = verify_trajectory(bare, robot=walk[0])
    assert report.limits[key] == getattr(options, key)
    assert {"min_normal_force", "swing_clearance", "support_polygon"} <= {
        c.name for c in report.checks
    }
