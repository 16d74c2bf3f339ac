r"""The symbolic twin: CasADi functions of a :class:`Robot` built by walking its Pinocchio tree.

The PyPI Pinocchio wheel has no ``pinocchio.casadi``, so kinematics and dynamics are re-derived
here from the model's joint placements, joint types and axes, and body inertias (nothing is
re-typed). Every function is built once per robot from SX expressions and can be called on
numbers, SX or MX. Conventions are Pinocchio's: ``q = [x y z qx qy qz qw, joints]``, ``v`` with
the base twist in the base frame, gravity from ``model.gravity``, contact forces 3-D in the world
frame at the foot-frame origins. Inverse dynamics is the recursive Newton–Euler algorithm:

.. math:: \tau = \mathrm{RNEA}(q, v, a) - \sum_i J_i(q)^\top F_i

whose first six rows are the (unactuated) base rows. As in Pinocchio, the base rotation is
read from the quaternion assuming it is unit: an NLP that has ``q`` as decision variables should
keep it unit (a norm constraint, or states updated through :attr:`SymbolicTwin.integrate`).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin

from hexopt.robot import spatial as sp
from hexopt.robot.joints import joint_kind
from hexopt.robot.robot import Robot


@dataclass(frozen=True)
class _Functions:
    foot_positions: ca.Function
    foot_jacobians: ca.Function
    foot_velocities: ca.Function
    com: ca.Function
    centroidal_momentum: ca.Function
    rnea: ca.Function
    integrate: ca.Function
    difference: ca.Function
    foot_com_rnea: ca.Function


_CACHE: weakref.WeakKeyDictionary[Robot, _Functions] = weakref.WeakKeyDictionary()


def _placement(m: pin.SE3) -> tuple[np.ndarray, np.ndarray]:
    return np.array(m.rotation), np.array(m.translation).reshape(3, 1)


def _joint_transform(model: pin.Model, joint_id: int, q: ca.SX) -> tuple:
    """``(R, p)`` of the joint motion and its motion subspace ``(S_lin, S_ang)`` [6, nv_j]."""
    kind = joint_kind(model, joint_id)
    iq = model.idx_qs[joint_id]
    if kind.kind == "free_flyer":
        return (sp.quat_to_rot(q[iq + 3 : iq + 7]), q[iq : iq + 3]), None
    angle = q[iq]
    assert kind.axis is not None
    axis = kind.axis.reshape(3, 1)
    if kind.kind == "revolute":
        return (sp.axis_rotation(kind.axis, angle), ca.SX.zeros(3, 1)), (np.zeros((3, 1)), axis)
    return (np.eye(3), axis * angle), (axis, np.zeros((3, 1)))


class _Tree:
    """Forward pass over the kinematic tree: placements, world poses, velocities, accelerations."""

    def __init__(self, model: pin.Model, q: ca.SX, v: ca.SX | None, a: ca.SX | None) -> None:
        n = model.njoints
        self.model = model
        self.local: list = [None] * n
        self.world: list = [None] * n
        self.subspace: list = [None] * n
        self.vel: list = [None] * n
        self.acc: list = [None] * n
        zero = ca.SX.zeros(3, 1)
        self.world[0] = (np.eye(3), np.zeros((3, 1)))
        self.vel[0] = (zero, zero)
        self.acc[0] = (-np.array(model.gravity.linear).reshape(3, 1), zero)
        for i in range(1, n):
            motion, subspace = _joint_transform(model, i, q)
            self.local[i] = sp.compose(_placement(model.jointPlacements[i]), motion)
            self.world[i] = sp.compose(self.world[model.parents[i]], self.local[i])
            self.subspace[i] = subspace
            if v is None:
                continue
            iv = model.idx_vs[i]
            vp = sp.motion_inverse_act(self.local[i], *self.vel[model.parents[i]])
            if subspace is None:  # free-flyer: S = identity, v x (S qd) = v x v = 0
                self.vel[i] = (vp[0] + v[iv : iv + 3], vp[1] + v[iv + 3 : iv + 6])
            else:
                js = (subspace[0] * v[iv], subspace[1] * v[iv])
                self.vel[i] = (vp[0] + js[0], vp[1] + js[1])
            if a is None:
                continue
            ap = sp.motion_inverse_act(self.local[i], *self.acc[model.parents[i]])
            if subspace is None:
                self.acc[i] = (ap[0] + a[iv : iv + 3], ap[1] + a[iv + 3 : iv + 6])
            else:
                bias = sp.motion_cross(self.vel[i][0], self.vel[i][1], js[0], js[1])
                self.acc[i] = (
                    ap[0] + subspace[0] * a[iv] + bias[0],
                    ap[1] + subspace[1] * a[iv] + bias[1],
                )

    def frame_point(self, frame_id: int) -> tuple[int, np.ndarray]:
        """Parent joint and translation of a frame in that joint's frame."""
        frame = self.model.frames[frame_id]
        return frame.parentJoint, np.array(frame.placement.translation).reshape(3, 1)

    def point_position(self, frame_id: int) -> ca.SX:
        """World position of a frame origin."""
        joint, p = self.frame_point(frame_id)
        r, t = self.world[joint]
        return t + r @ p

    def point_velocity(self, frame_id: int) -> ca.SX:
        """World-aligned linear velocity of a frame origin."""
        joint, p = self.frame_point(frame_id)
        lin, ang = self.vel[joint]
        return self.world[joint][0] @ (lin + ca.cross(ang, p))


def _inertia(model: pin.Model, i: int) -> tuple[float, np.ndarray, np.ndarray]:
    inertia = model.inertias[i]
    return float(inertia.mass), np.array(inertia.lever).reshape(3, 1), np.array(inertia.inertia)


def _com(model: pin.Model, tree: _Tree) -> ca.SX:
    total = sum(model.inertias[i].mass for i in range(1, model.njoints))
    weighted = ca.SX.zeros(3, 1)
    for i in range(1, model.njoints):
        mass, lever, _ = _inertia(model, i)
        r, t = tree.world[i]
        weighted += mass * (t + r @ lever)
    return weighted / total


def _centroidal(model: pin.Model, tree: _Tree, com: ca.SX) -> ca.SX:
    linear = ca.SX.zeros(3, 1)
    angular = ca.SX.zeros(3, 1)
    for i in range(1, model.njoints):
        mass, lever, rot_inertia = _inertia(model, i)
        r, t = tree.world[i]
        lin, ang = tree.vel[i]
        p_lin = r @ (mass * (lin + ca.cross(ang, lever)))
        linear += p_lin
        angular += ca.cross(t + r @ lever - com, p_lin) + r @ (rot_inertia @ ang)
    return ca.vertcat(linear, angular)


def _rnea(model: pin.Model, tree: _Tree, feet: tuple[int, ...], forces: ca.SX) -> ca.SX:
    n = model.njoints
    f: list = [None] * n
    for i in range(1, n):
        mass, lever, rot_inertia = _inertia(model, i)
        ia = sp.inertia_times(mass, lever, rot_inertia, *tree.acc[i])
        iv = sp.inertia_times(mass, lever, rot_inertia, *tree.vel[i])
        bias = sp.force_cross(tree.vel[i][0], tree.vel[i][1], iv[0], iv[1])
        f[i] = (ia[0] + bias[0], ia[1] + bias[1])
    for k, frame_id in enumerate(feet):
        joint, p = tree.frame_point(frame_id)
        local = tree.world[joint][0].T @ forces[:, k]
        f[joint] = (f[joint][0] - local, f[joint][1] - ca.cross(p, local))
    tau: list[Any] = [None] * n
    for i in range(n - 1, 0, -1):
        if tree.subspace[i] is None:
            tau[i] = ca.vertcat(f[i][0], f[i][1])
        else:
            s_lin, s_ang = tree.subspace[i]
            tau[i] = s_lin.T @ f[i][0] + s_ang.T @ f[i][1]
        parent = model.parents[i]
        if parent > 0:
            up = sp.force_act(tree.local[i], *f[i])
            f[parent] = (f[parent][0] + up[0], f[parent][1] + up[1])
    order = sorted(range(1, n), key=lambda i: model.idx_vs[i])
    return ca.vertcat(*[tau[i] for i in order])


def _lie_group(model: pin.Model) -> tuple[ca.Function, ca.Function]:
    """``integrate(q, dv)`` and ``difference(q0, q1)`` for a free-flyer root + 1-DoF joints."""
    nq, nv = model.nq, model.nv
    q = ca.SX.sym("q", nq)
    dv = ca.SX.sym("dv", nv)
    quat = q[3:7]
    w = dv[3:6]
    position = q[:3] + sp.quat_to_rot(quat) @ (sp.se3_left_jacobian(w) @ dv[:3])
    new_quat = sp.quat_multiply(quat, sp.quat_exp(w))
    new_quat = new_quat / ca.norm_2(new_quat)
    # same hemisphere as q (as Pinocchio): matters only for rotations beyond pi
    new_quat = ca.if_else(ca.dot(new_quat, quat) < 0, -new_quat, new_quat)
    q_next = ca.vertcat(position, new_quat, q[7:] + dv[6:])
    integrate = ca.Function("integrate", [q, dv], [q_next], ["q", "dv"], ["q_next"])
    q1 = ca.SX.sym("q1", nq)
    conj = ca.vertcat(-quat[:3], quat[3])
    relative = sp.quat_multiply(conj, q1[3:7])
    omega = sp.quat_log(relative)
    linear = sp.se3_left_jacobian_inverse(omega) @ (sp.quat_to_rot(quat).T @ (q1[:3] - q[:3]))
    diff = ca.vertcat(linear, omega, q1[7:] - q[7:])
    difference = ca.Function("difference", [q, q1], [diff], ["q0", "q1"], ["dv"])
    return integrate, difference


def _build(robot: Robot) -> _Functions:
    model = robot.model
    feet = robot.foot_frame_ids
    nf = len(feet)
    q = ca.SX.sym("q", model.nq)
    v = ca.SX.sym("v", model.nv)
    a = ca.SX.sym("a", model.nv)
    forces = ca.SX.sym("F", 3, nf)
    tree = _Tree(model, q, v, a)
    positions = ca.horzcat(*[tree.point_position(f) for f in feet])
    velocities = ca.horzcat(*[tree.point_velocity(f) for f in feet])
    jacobian = ca.jacobian(ca.vec(velocities), v)
    com = _com(model, tree)
    tau = _rnea(model, tree, feet, forces)
    integrate, difference = _lie_group(model)
    fn = ca.Function
    return _Functions(
        foot_positions=fn("foot_positions", [q], [positions], ["q"], ["P"]),
        foot_jacobians=fn("foot_jacobians", [q], [jacobian], ["q"], ["J"]),
        foot_velocities=fn("foot_velocities", [q, v], [velocities], ["q", "v"], ["Pdot"]),
        com=fn("com", [q], [com], ["q"], ["com"]),
        centroidal_momentum=fn(
            "centroidal_momentum", [q, v], [_centroidal(model, tree, com)], ["q", "v"], ["h"]
        ),
        rnea=fn("rnea", [q, v, a, forces], [tau], ["q", "v", "a", "F"], ["tau"]),
        integrate=integrate,
        difference=difference,
        foot_com_rnea=fn(
            "foot_com_rnea",
            [q, v, a, forces],
            [positions, com, tau],
            ["q", "v", "a", "F"],
            ["P", "com", "tau"],
        ),
    )


class SymbolicTwin:
    """CasADi functions of a robot's kinematics and dynamics (built once per robot, cached).

    Attributes:
        foot_positions: ``q [nq] -> P [3, n_feet]``, world [m].
        foot_jacobians: ``q -> J [3 n_feet, nv]``; rows ``3i..3i+2`` map v to foot i's world
            velocity (Pinocchio ``LOCAL_WORLD_ALIGNED`` linear part).
        foot_velocities: ``(q, v) -> [3, n_feet]``, world [m/s].
        com: ``q -> [3]``, world [m].
        centroidal_momentum: ``(q, v) -> [6]``: linear [kg m/s] and angular about the CoM
            [kg m^2/s], world axes (as ``pin.computeCentroidalMomentum``).
        rnea: ``(q, v, a, F [3, n_feet]) -> tau [nv]`` = RNEA(q, v, a) − Σ J_iᵀ F_i [N, N m].
        integrate: ``(q, dv [nv]) -> q_next`` (SE(3) exponential for the base, unit quaternion).
        difference: ``(q0, q1) -> dv`` with ``integrate(q0, dv) = q1``.
        foot_com_rnea: ``(q, v, a, F) -> (P, com, tau)`` in one call (for benchmarks, NLPs).

    """

    def __init__(self, robot: Robot) -> None:
        functions = _CACHE.get(robot)
        if functions is None:
            functions = _build(robot)
            _CACHE[robot] = functions
        self.robot = robot
        self.foot_positions = functions.foot_positions
        self.foot_jacobians = functions.foot_jacobians
        self.foot_velocities = functions.foot_velocities
        self.com = functions.com
        self.centroidal_momentum = functions.centroidal_momentum
        self.rnea = functions.rnea
        self.integrate = functions.integrate
        self.difference = functions.difference
        self.foot_com_rnea = functions.foot_com_rnea

    @property
    def n_feet(self) -> int:
        """Number of feet (columns of :attr:`foot_positions`)."""
        return len(self.robot.foot_frame_ids)
