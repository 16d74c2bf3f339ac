"""The whole-body walking problem as a Crocoddyl shooting problem, from the same plan.

One node per knot interval of :func:`hexopt.trajopt.schedule.knot_schedule` (the NLP's grid):
the robot's Pinocchio model, contact-constrained forward dynamics with 3-D point contacts on
the feet that carry load at the knot (down at this knot and the next, as in the NLP), and the
same limits the NLP and the verifier use — friction pyramid inscribed in the cone of the plan's
μ about the terrain normal with the minimum normal force, URDF joint position, velocity and
effort limits (scaled as the options say), swing clearance over the terrain, footholds.

Two flavours of the same limits:

- ``soft`` (Crocoddyl FDDP / Box-FDDP): limits are quadratic barriers and footholds quadratic
  penalties (torque bounds are Box-FDDP's control box);
- ``hard`` (mim-solvers CSQP): limits are inequality constraints, touch-down position and
  velocity equality constraints.

The costs mirror the NLP's terms (torque, posture and body path towards the initial guess,
swing arcs, CoM over the support) with weights of this module's own: the peer is judged on what
the verifier checks, not on matching the NLP's objective.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import crocoddyl
import numpy as np
import pinocchio as pin

from hexopt.comparison.peers.rule_integrator import ConstantAccelerationIntegrator

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot

FLAVOURS = ("soft", "hard")
BIG = np.inf  # a bound that does not bind
BAUMGARTE_GAINS = np.array([0.0, 30.0])  # contact stabilisation [1/s², 1/s]
MARGIN = 0.02  # barrier bounds sit this fraction inside the joint-velocity and effort limits
WEIGHTS = {
    "state": 1.0,
    "torque": 1e-1,
    "swing": 1e3,
    "foothold": 1e4,
    "stance_velocity": 1e5,
    "touch_down": 1e6,
    "com": 1e2,
    "friction": 1e3,
    "limits": 1e3,
    "clearance": 1e3,
    "rest": 1e3,
}


@dataclass(frozen=True)
class WalkLimits:
    """The limits the peer must meet (from the robot and the problem's trajopt options).

    Attributes:
        mu: Friction coefficient; min_normal_force: [N]; clearance: swing height [m] with
            ``clearance_ramp`` (fraction of a swing at each end); tau_max: [N·m]; v_max [rad/s];
            q_lower, q_upper [rad].
    """

    mu: float
    min_normal_force: float
    clearance: float
    clearance_ramp: float
    tau_max: np.ndarray
    v_max: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray


def _rotation_from_normal(normal: np.ndarray) -> np.ndarray:
    """A rotation whose third column is the unit ``normal``."""
    z = normal / np.linalg.norm(normal)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _quad(state: Any, residual: Any, weights: Sequence[float] | np.ndarray | None = None) -> Any:
    activation = (
        crocoddyl.ActivationModelQuad(residual.nr)
        if weights is None
        else crocoddyl.ActivationModelWeightedQuad(np.asarray(weights, dtype=float))
    )
    return crocoddyl.CostModelResidual(state, activation, residual)


def _barrier(state: Any, residual: Any, lb: np.ndarray, ub: np.ndarray) -> Any:
    bounds = crocoddyl.ActivationBounds(np.asarray(lb, float), np.asarray(ub, float))
    return crocoddyl.CostModelResidual(
        state, crocoddyl.ActivationModelQuadraticBarrier(bounds), residual
    )


class WalkModelBuilder:
    """Builds the per-knot action models of one plan.

    Args:
        robot: Loaded :class:`hexopt.robot.Robot`.
        terrain: The plan's height map.
        schedule: Knot grid in the robot's leg order.
        guess: :class:`hexopt.trajopt.guess.InitialGuess` of the schedule (the references).
        limits: The limits to meet.
        flavour: ``"soft"`` or ``"hard"``.
    """

    def __init__(
        self,
        robot: Robot,
        terrain: Any,
        schedule: Any,
        guess: Any,
        limits: WalkLimits,
        flavour: str,
    ) -> None:
        """Prepare the state, actuation and references."""
        if flavour not in FLAVOURS:
            raise ValueError(f"flavour must be one of {FLAVOURS}, got {flavour!r}")
        self.robot, self.terrain, self.schedule, self.guess = robot, terrain, schedule, guess
        self.limits, self.flavour = limits, flavour
        self.state = crocoddyl.StateMultibody(robot.model)
        self.actuation = crocoddyl.ActuationModelFloatingBase(self.state)
        self.nu = self.actuation.nu
        self.foot_ids = list(robot.foot_frame_ids)
        self.names = list(robot.foot_frames)
        nv = robot.nv
        v_max = (1.0 - MARGIN) * limits.v_max
        self.x_lower = np.r_[np.full(6, -BIG), limits.q_lower + 1e-3, np.full(6, -BIG), -v_max]
        self.x_upper = np.r_[np.full(6, BIG), limits.q_upper - 1e-3, np.full(6, BIG), v_max]
        self.state_weights = np.r_[
            np.full(3, 1e2), np.full(3, 1e1), np.full(nv - 6, 1e-1), np.full(nv, 1e-2)
        ]

    def x_reference(self, k: int) -> np.ndarray:
        """The initial guess's state at knot ``k`` (Pinocchio ``[q, v]``)."""
        return np.r_[self.guess.q[k], self.guess.v[k]]

    def _required_height(self, k: int, i: int) -> float:
        s = self.schedule
        tau = float(s.swing_fraction[k, i])
        frac = min(1.0, (min(tau, 1.0 - tau) / self.limits.clearance_ramp) ** 2)
        ref = s.swing_reference[k, i]
        return float(self.terrain.height(ref[0], ref[1])) + frac * self.limits.clearance + 2e-3

    def _contacts(self, k: int, loaded: np.ndarray) -> Any:
        contacts = crocoddyl.ContactModelMultiple(self.state, self.nu)
        for i in np.flatnonzero(loaded):
            contact = crocoddyl.ContactModel3D(
                self.state, self.foot_ids[i], np.asarray(self.schedule.footholds[k, i], float),
                pin.LOCAL_WORLD_ALIGNED, self.nu, BAUMGARTE_GAINS,
            )  # fmt: skip
            contacts.addContact(self.names[i], contact)
        return contacts

    def _limit(
        self, costs: Any, constraints: Any, name: str, residual: Any, lb: Any, ub: Any
    ) -> None:
        """Add ``lb <= residual <= ub`` as a barrier cost (soft) or a constraint (hard)."""
        lb, ub = np.asarray(lb, float), np.asarray(ub, float)
        if self.flavour == "hard":
            constraints.addConstraint(
                name, crocoddyl.ConstraintModelResidual(self.state, residual, lb, ub)
            )
        else:
            weight = WEIGHTS["friction" if name.startswith("friction") else "limits"]
            costs.addCost(name, _barrier(self.state, residual, lb, ub), weight)

    def _equal(self, costs: Any, constraints: Any, name: str, residual: Any, mask: Any) -> None:
        """Ask ``residual = 0`` on the ``mask`` rows (constraint if hard, penalty if soft)."""
        mask = np.asarray(mask, dtype=bool)
        if self.flavour == "hard":
            lb = np.where(mask, 0.0, -BIG)
            constraints.addConstraint(
                name, crocoddyl.ConstraintModelResidual(self.state, residual, lb, -lb)
            )
        else:
            activation = _quad(self.state, residual, mask.astype(float))
            costs.addCost(name, activation, WEIGHTS["touch_down"])

    def node(self, k: int, terminal: bool = False) -> Any:
        """The differential action model of knot ``k``."""
        s, st, nu = self.schedule, self.state, self.nu
        loaded = s.contact[k] if terminal else s.loaded[k]
        costs = crocoddyl.CostModelSum(st, nu)
        constraints = crocoddyl.ConstraintModelManager(st, nu)
        costs.addCost(
            "state", _quad(st, crocoddyl.ResidualModelState(st, self.x_reference(k), nu),
                           self.state_weights), WEIGHTS["state"],
        )  # fmt: skip
        costs.addCost(
            "torque",
            _quad(st, crocoddyl.ResidualModelControl(st, nu), 1.0 / self.limits.tau_max**2),
            WEIGHTS["torque"],
        )
        self._limit(costs, constraints, "joint_limits", crocoddyl.ResidualModelState(st, nu),
                    self.x_lower, self.x_upper)  # fmt: skip
        if self.flavour == "hard" and not terminal:
            self._limit(costs, constraints, "torque_limits", crocoddyl.ResidualModelControl(st, nu),
                        -self.limits.tau_max, self.limits.tau_max)  # fmt: skip
        feet_down = s.footholds[k][loaded]
        if len(feet_down):
            centre = np.r_[feet_down[:, :2].mean(axis=0), 0.0]
            costs.addCost(
                "com", _quad(st, crocoddyl.ResidualModelCoMPosition(st, centre, nu), [1, 1, 0]),
                WEIGHTS["com"],
            )  # fmt: skip
        for i, (fid, name) in enumerate(zip(self.foot_ids, self.names)):
            if s.contact[k, i]:
                touch_down = k > 0 and not s.contact[k - 1, i]
                place = crocoddyl.ResidualModelFrameTranslation(st, fid, s.footholds[k, i], nu)
                speed = crocoddyl.ResidualModelFrameVelocity(
                    st, fid, pin.Motion.Zero(), pin.LOCAL, nu
                )
                if touch_down or k == 0:
                    self._equal(costs, constraints, f"{name}_position", place, [1, 1, 1])
                    self._equal(costs, constraints, f"{name}_velocity", speed, [1, 1, 1, 0, 0, 0])
                else:
                    costs.addCost(f"{name}_position", _quad(st, place), WEIGHTS["foothold"])
                    costs.addCost(
                        f"{name}_velocity",
                        _quad(st, speed, [1, 1, 1, 0, 0, 0]),
                        WEIGHTS["stance_velocity"],
                    )
            else:
                ref = s.swing_reference[k, i]
                arc = crocoddyl.ResidualModelFrameTranslation(st, fid, ref, nu)
                costs.addCost(f"{name}_swing", _quad(st, arc), WEIGHTS["swing"])
                low = np.array([-BIG, -BIG, self._required_height(k, i) - ref[2]])
                self._limit(costs, constraints, f"{name}_clearance", arc, low, np.full(3, BIG))
            if loaded[i] and not terminal:
                normal = self.terrain.normal(
                    np.array([s.footholds[k, i, 0]]), np.array([s.footholds[k, i, 1]])
                )[0]
                cone = crocoddyl.FrictionCone(
                    _rotation_from_normal(np.asarray(normal, float)), self.limits.mu, 4, True,
                    self.limits.min_normal_force,
                )  # fmt: skip
                residual = crocoddyl.ResidualModelContactFrictionCone(st, fid, cone, nu)
                self._limit(costs, constraints, f"friction_{name}", residual, cone.lb, cone.ub)
        if terminal:
            rest = crocoddyl.ResidualModelState(st, self.x_reference(k), nu)
            costs.addCost("rest", _quad(st, rest, np.r_[np.zeros(st.nv), np.ones(st.nv)]),
                          WEIGHTS["rest"])  # fmt: skip
        model = crocoddyl.DifferentialActionModelContactFwdDynamics(
            st, self.actuation, self._contacts(k, loaded), costs, constraints, 0.0, True
        )
        if self.flavour == "soft":
            model.u_lb = -(1.0 - MARGIN) * self.limits.tau_max
            model.u_ub = (1.0 - MARGIN) * self.limits.tau_max
        return model

    def shooting_problem(self) -> Any:
        """The shooting problem from the guess's first state (at rest)."""
        s = self.schedule
        running = [
            ConstantAccelerationIntegrator(self.node(k), float(s.t[k + 1] - s.t[k]))
            for k in range(s.n - 1)
        ]
        terminal = crocoddyl.IntegratedActionModelEuler(self.node(s.n - 1, terminal=True), 0.0)
        x0 = np.r_[self.guess.q[0], np.zeros(self.robot.nv)]
        return crocoddyl.ShootingProblem(x0, running, terminal)
