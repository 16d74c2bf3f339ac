"""Tests of hexopt.viz: every picture renders headless from real kinematics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from PIL import Image

from hexopt.footsteps.plan import BodyPose, FootstepPlan, Phase
from hexopt.terrain.heightmap import HeightMap
from hexopt.viz import (
    JointLimits,
    SkeletonModel,
    TrajectoryData,
    build_view3d,
    leg_joint_groups,
    plot_body_motion,
    plot_contact_forces,
    plot_joints,
    plot_top_view,
    quaternion_to_rpy,
    render_animation,
    save_figure,
    support_polygon,
    swing_intervals,
    trajectory_data,
    write_view3d,
)
from hexopt.viz.forces import force_decomposition

ERD = Path(pin.__file__).parents[4] / "share/example-robot-data/robots"
SOLO = ERD / "solo_description/robots/solo12.urdf"
FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
STAND = np.array([0.1, 0.8, -1.6, -0.1, 0.8, -1.6, 0.1, -0.8, 1.6, -0.1, -0.8, 1.6])


@pytest.fixture(scope="module")
def model() -> pin.Model:
    return pin.buildModelFromUrdf(str(SOLO), pin.JointModelFreeFlyer())


@pytest.fixture(scope="module")
def terrain() -> HeightMap:
    x = np.arange(-0.6, 1.2, 0.01)
    y = np.arange(-0.5, 0.5, 0.01)
    gx, gy = np.meshgrid(x, y)
    heights = 0.02 * np.sin(3 * gx) * np.cos(4 * gy)
    return HeightMap(heights, 0.01, (x[0], y[0]), name="bumps")


def walk_arrays(model: pin.Model, terrain: HeightMap, n: int = 41) -> dict[str, np.ndarray]:
    """A trot of solo12 in the trajectory-file format: real FK, real CoM, simple forces."""
    data = model.createData()
    t = np.linspace(0.0, 2.0, n)
    phase = (t // 0.5).astype(int) % 2
    swing_pair = np.where(phase[:, None] == 0, [1, 0, 0, 1], [0, 1, 1, 0]).astype(bool)
    swing_pair[(t >= 1.999)] = False
    lift = np.sin(np.pi * (t % 0.5) / 0.5)
    q = np.zeros((n, model.nq))
    q[:, 0] = 0.2 * t
    q[:, 2] = 0.235 + 0.01 * np.sin(2 * np.pi * t)
    yaw = 0.05 * np.sin(np.pi * t)
    q[:, 5], q[:, 6] = np.sin(yaw / 2), np.cos(yaw / 2)
    q[:, 7:] = STAND
    for leg in range(4):
        sign = 1.0 if leg < 2 else -1.0
        q[:, 7 + 3 * leg + 1] += sign * 0.3 * lift * swing_pair[:, leg]
        q[:, 7 + 3 * leg + 2] -= sign * 0.6 * lift * swing_pair[:, leg]
    feet = np.zeros((n, 4, 3))
    com = np.zeros((n, 3))
    ids = [model.getFrameId(f) for f in FEET]
    for k in range(n):
        pin.framesForwardKinematics(model, data, q[k])
        feet[k] = [data.oMf[i].translation for i in ids]
        com[k] = pin.centerOfMass(model, data, q[k])
    contact = ~swing_pair
    weight = sum(i.mass for i in model.inertias) * 9.81
    forces = np.zeros((n, 4, 3))
    forces[..., 2] = contact * weight / contact.sum(axis=1, keepdims=True)
    forces[..., 0] = 0.1 * forces[..., 2] * np.cos(3 * t)[:, None]
    v = np.gradient(q[:, 1:], t, axis=0)
    tau = 1.5 * np.sin(np.outer(t, np.arange(1, 13)))
    return {
        "t": t,
        "q": q,
        "v": v,
        "a": np.gradient(v, t, axis=0),
        "tau": tau,
        "forces": forces,
        "contact": contact,
        "feet": feet,
        "com": com,
        "mu": np.float64(0.8),
        "joint_names": np.array(model.names[2:]),
        "foot_names": np.array(FEET),
        "terrain_heights": terrain.heights,
        "terrain_resolution": terrain.resolution,
        "terrain_origin": np.array(terrain.origin),
    }


def walk_plan(arrays: dict[str, np.ndarray]) -> FootstepPlan:
    """The footstep plan of :func:`walk_arrays`: one phase per 0.5 s swing of a diagonal pair."""
    t, feet, q = arrays["t"], arrays["feet"], arrays["q"]
    phases = []
    for k, (a, b) in enumerate([(0.0, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 2.0)]):
        end = int(np.argmin(np.abs(t - b)))
        swing = ("FL", "HR") if k % 2 == 0 else ("FR", "HL")
        phases.append(
            Phase(
                b - a, swing, feet[end].copy(), np.full(4, 0.1), BodyPose(tuple(q[end, :3])), 0.05
            )
        )
    return FootstepPlan(
        "solo12",
        ("FL", "FR", "HL", "HR"),
        feet[0].copy(),
        BodyPose(tuple(q[0, :3])),
        tuple(phases),
        "terrain.npz",
        0.8,
        {},
    )


@pytest.fixture(scope="module")
def arrays(model: pin.Model, terrain: HeightMap) -> dict[str, np.ndarray]:
    return walk_arrays(model, terrain)


@pytest.fixture(scope="module")
def traj(arrays: dict[str, np.ndarray]) -> TrajectoryData:
    return trajectory_data(arrays)


def test_trajectory_data_reads_npz_file_and_mapping_alike(tmp_path, arrays):
    """A written trajectory.npz and the mapping it came from give the same arrays and terrain."""
    path = tmp_path / "trajectory.npz"
    np.savez(path, **arrays)
    from_file, from_dict = trajectory_data(path), trajectory_data(arrays)
    np.testing.assert_array_equal(from_file.q, from_dict.q)
    np.testing.assert_array_equal(from_file.terrain.heights, arrays["terrain_heights"])
    assert from_file.foot_names == FEET and from_file.mu == pytest.approx(0.8)


def test_trajectory_data_names_the_missing_array(arrays):
    """A trajectory without an array the pictures need is a clear error naming that array."""
    from hexopt.errors import InputFileError

    broken = {k: v for k, v in arrays.items() if k != "forces"}
    with pytest.raises(InputFileError, match="'forces'"):
        trajectory_data(broken)


def test_quaternion_to_rpy_inverts_pinocchio():
    """quaternion_to_rpy recovers the ZYX angles Pinocchio's rpyToMatrix was built from."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        rpy = rng.uniform([-1.0, -1.4, -3.0], [1.0, 1.4, 3.0])
        quat = pin.Quaternion(pin.rpy.rpyToMatrix(*rpy)).coeffs()
        np.testing.assert_allclose(quaternion_to_rpy(quat), rpy, atol=1e-9)


def test_swing_intervals_cover_exactly_the_swing_samples():
    """Each swing run [False...] maps to the interval from the last stance to the next stance."""
    t = np.arange(8.0)
    contact = np.array([1, 1, 0, 0, 1, 0, 1, 1], dtype=bool)
    assert swing_intervals(t, contact) == [(1.0, 4.0), (4.0, 6.0)]
    assert swing_intervals(t, np.ones(8, dtype=bool)) == []


def test_support_polygon_is_the_convex_hull():
    """Interior points are dropped; the hull of a square's corners and centre is the square."""
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float)
    hull = support_polygon(pts)
    assert len(hull) == 4 and not any(np.allclose(p, [0.5, 0.5]) for p in hull)
    area = 0.5 * abs(
        np.dot(hull[:, 0], np.roll(hull[:, 1], 1)) - np.dot(hull[:, 1], np.roll(hull[:, 0], 1))
    )
    assert area == pytest.approx(1.0)


def test_skeleton_matches_pinocchio_feet_and_links(model, arrays):
    """The stick figure's feet are Pinocchio's foot frames and every foot ends one link."""
    skel = SkeletonModel(model, FEET)
    shape = skel(arrays["q"][7])
    np.testing.assert_allclose(shape.feet, arrays["feet"][7], atol=1e-12)
    ends = shape.links[:, 1]
    for foot in shape.feet:
        assert np.min(np.linalg.norm(ends - foot, axis=1)) < 1e-12
    assert len(shape.base) == 5 and np.allclose(shape.base[0], shape.base[-1])


def test_skeleton_rejects_unknown_foot(model):
    """A foot frame that the model lacks is a RobotModelError naming it."""
    from hexopt.errors import RobotModelError

    with pytest.raises(RobotModelError, match="NOPE"):
        SkeletonModel(model, ["NOPE"])


def test_leg_joint_groups_follow_the_tree(model):
    """solo12's joints group per leg as HAA, HFE, KFE of that leg, found from the tree alone."""
    groups = leg_joint_groups(model, FEET)
    names = list(model.names[2:])
    for foot, group in zip(FEET, groups):
        assert [names[i] for i in group] == [foot[:2] + s for s in ("_HAA", "_HFE", "_KFE")]


def test_force_decomposition_on_flat_ground(traj):
    """On flat ground (no stored terrain) the normal force is f_z and the tangential part |f_xy|."""
    flat = TrajectoryData(**{**traj.__dict__, "terrain": None})
    fn, ft = force_decomposition(flat)
    np.testing.assert_allclose(fn, flat.forces[..., 2])
    np.testing.assert_allclose(ft, np.linalg.norm(flat.forces[..., :2], axis=-1))


def _look(path: Path, min_size: tuple[int, int]) -> Image.Image:
    image = Image.open(path)
    assert image.size[0] >= min_size[0] and image.size[1] >= min_size[1]
    pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels.std() > 10, "picture is blank"
    return image


def test_top_view_draws_every_foothold_number_and_both_panels(tmp_path, terrain, arrays, traj):
    """The top view has a terrain and a cost panel, one step number per new foothold, a CoM line."""
    plan = walk_plan(arrays)
    cost = np.clip(np.abs(terrain.heights) * 40, 0, 1)
    fig = plot_top_view(terrain, plan=plan, costmap=cost, trajectory=traj, goal=(0.4, 0.0))
    maps = [ax for ax in fig.axes if ax.images]
    assert len(maps) == 2
    labels = [t.get_text() for t in maps[0].texts]
    expected = [str(k + 1) for k, p in enumerate(plan.phases) for _ in p.swing_legs]
    assert sorted(labels) == sorted(expected)
    np.testing.assert_allclose(maps[0].lines[-2].get_xydata(), traj.com[:, :2])
    _look(save_figure(fig, tmp_path / "top.png"), (600, 300))


def test_joint_plot_marks_limits_and_peak_use(tmp_path, model, traj):
    """Each leg row shows its joints with dashed limits and the peak fraction of limit used."""
    limits = JointLimits.from_model(model)
    fig = plot_joints(traj, limits, leg_joint_groups(model, FEET), ["FL", "FR", "HL", "HR"])
    axes = [ax for ax in fig.axes if ax.lines]
    assert len(axes) == 4 * 3
    peak = [t.get_text() for t in axes[0].texts if t.get_text().startswith("peak")][0]
    expected = np.max(
        np.abs(traj.q[:, 7:10] - (limits.q_upper[:3] + limits.q_lower[:3]) / 2)
        / ((limits.q_upper[:3] - limits.q_lower[:3]) / 2)
    )
    assert peak == f"peak {100 * expected:.0f} %"
    _look(save_figure(fig, tmp_path / "joints.png"), (500, 400))


def test_force_plot_reports_the_friction_margin(tmp_path, arrays):
    """The force figure states min(mu f_n - |f_t|) over the loaded knots of each foot.

    Not over every stance knot: at its lift-off knot a foot is down but carries no force (as
    the NLP makes it), so the margin there is 0 N for every foot that ever lifts.
    """
    contact = np.asarray(arrays["contact"], dtype=bool)[:, 0]
    loaded = contact & np.r_[contact[1:], True]
    assert (loaded != contact).any()  # the foot lifts off: the two sets differ
    forces = np.array(arrays["forces"], dtype=float)
    forces[contact & ~loaded, 0] = 0.0
    traj = trajectory_data({**arrays, "forces": forces})
    fig = plot_contact_forces(traj)
    fn, ft = force_decomposition(traj)
    margin = np.min(0.8 * fn[loaded, 0] - ft[loaded, 0])
    assert margin > 0.05
    cone_panel = fig.axes[1]  # row of foot 0: normal force, then cone use
    assert [t.get_text() for t in cone_panel.texts] == [f"min margin {margin:.1f} N"]
    _look(save_figure(fig, tmp_path / "forces.png"), (500, 400))


def test_body_plot_renders(tmp_path, traj):
    """The body figure has height, position and angle panels and renders to a non-blank PNG."""
    fig = plot_body_motion(traj)
    assert [ax.get_ylabel() for ax in fig.axes] == [
        "height [m]",
        "position [m]",
        "base angle [deg]",
    ]
    _look(save_figure(fig, tmp_path / "body.png"), (500, 300))


def test_animation_writes_a_gif_with_the_requested_frames(tmp_path, model, traj):
    """The GIF has one frame per sample (real time at fps, capped), and moves between frames."""
    path = render_animation(
        tmp_path / "walk.gif", traj, model, FEET, fps=5, max_frames=6, progress=False
    )
    image = Image.open(path)
    assert image.n_frames == 6
    image.seek(0)
    first = np.asarray(image.convert("L"), dtype=float)
    image.seek(5)
    last = np.asarray(image.convert("L"), dtype=float)
    assert np.abs(first - last).mean() > 0.5
    assert not list(tmp_path.glob(".walk-*"))


def test_view3d_is_self_contained_html(tmp_path, model, traj, arrays):
    """The 3-D view embeds plotly.js (no network needed) and has one frame per animation sample."""
    fig = build_view3d(traj, model, FEET, footholds=arrays["feet"][0], max_frames=5)
    assert len(fig.frames) == 5
    path = write_view3d(tmp_path / "view.html", fig)
    text = path.read_text()
    assert '<script src="http' not in text and "plotly" in text.lower()
    assert path.stat().st_size > 1_000_000
    json.loads(fig.to_json())
