"""Torque limits hold between knots on the torque-tight hexapod, not only at the knots."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import linprog

from hexopt.robot import load_robot
from hexopt.robot.contact_geometry import pyramid_rows
from hexopt.terrain.registry import make_terrain
from hexopt.trajopt.optimize import optimize_plan
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.standard_plans import tripod_walk_plan


def least_torque_ratio(robot, q, v, a, stance, mu, sides, outer):
    """Oracle (an LP, HiGHS): the smallest max |τⱼ|/τⱼ,max over all contact forces of the
    ``stance`` feet that realise the base rows of RNEA(q, v, a) inside a ``sides``-sided
    pyramid about the vertical: one circumscribing the friction cone (``outer``), or the
    inscribed one the NLP itself uses (:func:`hexopt.robot.contact_geometry.pyramid_rows`,
    faces at 0°, 90°, ...; a pyramid turned by half a face would be a different set)."""
    model = robot.model
    data = model.createData()
    gen = pin.rnea(model, data, q, v, a).copy()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = [pin.getFrameJacobian(model, data, robot.foot_frame_ids[i], pin.LOCAL_WORLD_ALIGNED)[:3]
           for i in stance]  # fmt: skip
    ns, lim = len(stance), np.asarray(robot.tau_max)
    jt = np.hstack([j.T for j in jac])  # [nv, 3 ns]
    if outer:
        angles = 2 * np.pi * (np.arange(sides) + 0.5) / sides
        faces = np.column_stack([np.cos(angles), np.sin(angles), -np.full(sides, mu)])
    else:
        faces = -pyramid_rows(np.array([0.0, 0.0, 1.0]), mu, sides)[1:]
    cone = np.kron(np.eye(ns), faces)  # faces · f <= 0
    # variables [f (3 ns), t]: min t, |gen_j - (Jᵀf)_j| <= t lim_j
    a_ub = np.vstack([
        np.hstack([cone, np.zeros((len(cone), 1))]),
        np.hstack([-jt[6:], -lim[:, None]]),
        np.hstack([jt[6:], -lim[:, None]]),
    ])  # fmt: skip
    b_ub = np.r_[np.zeros(len(cone)), -gen[6:], gen[6:]]
    res = linprog(np.r_[np.zeros(3 * ns), 1.0], A_ub=a_ub, b_ub=b_ub,
                  A_eq=np.hstack([jt[:6], np.zeros((6, 1))]), b_eq=gen[:6],
                  bounds=[(None, None)] * (3 * ns) + [(0, None)], method="highs")  # fmt: skip
    return res.fun if res.success else np.inf


def worst_interval_end(robot, trajectory, **cone):
    """Largest least-torque ratio over the interval ends (q_k+1, v_k+1 with a_k)."""
    kn = trajectory.knots
    worst = 0.0
    for k in range(kn.n - 1):
        dt = kn.t[k + 1] - kn.t[k]
        q = pin.integrate(robot.model, kn.q[k], kn.v[k] * dt + 0.5 * kn.a[k] * dt * dt)
        stance = np.flatnonzero(kn.contact[k] & kn.contact[k + 1])
        ratio = least_torque_ratio(robot, q, kn.v[k] + kn.a[k] * dt, kn.a[k], stance,
                                   trajectory.mu, **cone)  # fmt: skip
        worst = max(worst, ratio)
    return worst


@pytest.fixture(scope="module")
def walk():
    robot = load_robot("daisy_like")
    terrain = make_terrain("flat", length=2.0, width=1.2)
    plan = tripod_walk_plan(robot, terrain, 2, 0.12, phase_duration=0.4, step_height=0.05)
    return robot, terrain, plan


def _solve(walk, samples):
    robot, terrain, plan = walk
    options = TrajoptOptions(kernels="sx", knots_per_phase=3, dynamics_samples=samples,
                             diagnose=False)  # fmt: skip
    result = optimize_plan(plan, terrain, robot, options)
    assert result.converged, result.summary()
    return result.trajectory


@pytest.mark.slow
def test_knot_only_limits_are_broken_at_the_interval_ends(walk):
    """A fast Daisy-like walk with torque limits at the knots only: just before a knot (the
    state of the next knot, the acceleration still the interval's) no contact forces at all,
    even in a pyramid circumscribing the friction cone, keep the torques inside the limits."""
    ratio = worst_interval_end(walk[0], _solve(walk, 0), sides=16, outer=True)
    assert ratio > 1.01


@pytest.mark.slow
def test_dynamics_samples_keep_the_limits_at_the_interval_ends(walk):
    """The same walk with the default dynamics samples: at every interval end some forces
    inside the NLP's own inscribed pyramid keep every torque within its limit."""
    samples = TrajoptOptions().dynamics_samples
    assert samples >= 1
    ratio = worst_interval_end(walk[0], _solve(walk, samples), sides=4, outer=False)
    assert ratio <= 1.0 + 1e-6
