r"""Limits between knots: the dynamics, torque limits and friction at samples inside intervals.

The NLP holds the acceleration ``a_k`` constant over ``[t_k, t_{k+1})`` and the dense
trajectory follows the same rule, so between knots the motion is known exactly:
``q(s) = integrate(q_k, v_k s + a_k s²/2)``, ``v(s) = v_k + a_k s``. At the knots alone the
torques it needs are unchecked: just before ``t_{k+1}`` the state is ``(q_{k+1}, v_{k+1})`` but
the acceleration still ``a_k``, so the base wrench (and with it the contact forces and the joint
torques) can differ from the knot's by the jump of the acceleration. The verifier checks the
dense trajectory (:mod:`hexopt.verify`), where a torque-tight robot then fails.

So each interval has ``m = dynamics_samples`` instants ``s_j = Δt·j/m``, ``j = 1…m`` (the last
the interval's end, with ``a_k``), each with contact forces ``g_j`` of its own (decision
variables of knot ``k``; zero on feet not down over the whole interval) and the rows

.. math:: \mathrm{RNEA}_b(q(s_j), v(s_j), a_k) - \textstyle\sum_i J_{i,b}^\top g_{ij} = 0,\quad
    |\tau_j| \le \tau_{max},\quad g_{ij} \in \text{friction pyramid},\ g_{ij} \cdot n_i \ge 0.

The dense copy of the trajectory (:mod:`hexopt.trajopt.output`) takes these forces at these
instants (a multiple of ``m`` dense samples per interval puts a dense sample on each), and
between them the forces nearest the piecewise-linear path through them that realise the base
wrench within the friction and torque limits. Joint velocity limits need no samples: ``v(s)``
is linear in ``s``, so it stays between its bounded values at the two knots.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hexopt.trajopt.formulation.contact import FrictionCone, friction_rows
from hexopt.trajopt.formulation.dynamics import BASE_AXES
from hexopt.trajopt.formulation.quantities import IntervalQuantities, limits
from hexopt.trajopt.formulation.term import (
    INF,
    Constraint,
    Dims,
    ProblemData,
    RowBound,
    VariableBound,
    VariableBox,
)


def sample_times(data: ProblemData, k: int, m: int) -> list[float]:
    """Times [s] of interval ``k``'s ``m`` dynamics samples."""
    t, dt = float(data.schedule.t[k]), float(data.schedule.dt[k])
    return [t + dt * j / m for j in range(1, m + 1)]


def _stack(parts: list[Any]) -> Any:
    return ca.vertcat(*parts) if parts else ca.SX(0, 1)


@dataclass(frozen=True)
class SampledDynamicsBase(Constraint):
    """The 6 base rows of the dynamics vanish at every sample [m·g] (sample major)."""

    samples: int = 2

    name = "interval_dynamics_base"
    unit = "m·g"

    def size(self, dims: Dims) -> int:
        """Six rows per sample."""
        return 6 * self.samples

    def rows(self, x: IntervalQuantities) -> Any:
        """Base rows over ``m·g``."""
        return _stack([tau[:6] / x.weight for tau in x.sample_dynamics])

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Equalities at every sample of every interval."""
        times = sample_times(data, k, self.samples)
        return [RowBound(6 * j + a, 0.0, 0.0, f"{axis} s{j + 1}", times[j])
                for j in range(self.samples) for a, axis in enumerate(BASE_AXES)]  # fmt: skip


@dataclass(frozen=True)
class SampledTorqueLimits(Constraint):
    """Joint torques within the effort limits times ``tau_scale`` at every sample."""

    samples: int = 2

    name = "interval_torque_limits"
    unit = "of URDF limit"
    relaxation = 1e-2

    def size(self, dims: Dims) -> int:
        """One row per joint and sample."""
        return dims.nj * self.samples

    def rows(self, x: IntervalQuantities) -> Any:
        """Joint torques over their limits."""
        tau_max = limits(np.asarray(x.robot.tau_max))
        return _stack([tau[6:] / tau_max for tau in x.sample_dynamics])

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Every joint at every sample."""
        s, names = data.options.tau_scale, data.robot.joint_names
        times, nj = sample_times(data, k, self.samples), len(names)
        return [RowBound(nj * j + i, -s, s, f"{name} s{j + 1}", times[j])
                for j in range(self.samples) for i, name in enumerate(names)]  # fmt: skip


@dataclass(frozen=True)
class SampledFrictionCone(FrictionCone):
    """Sample forces of the feet down over the interval inside the friction cone, pushing.

    Per foot and sample: the friction rows of
    :class:`~hexopt.trajopt.formulation.contact.FrictionCone`, then ``g · n ≥ 0``.
    """

    samples: int = 2

    name = "interval_friction_cone"

    def size(self, dims: Dims) -> int:
        """Friction rows and one normal row per foot and sample."""
        return self._per_sample_rows(dims.nf) * self.samples

    def rows(self, x: IntervalQuantities) -> Any:  # type: ignore[override]
        """Per sample: the friction rows of all feet, then their normal forces."""
        out = []
        for g in x.g0:
            fn = x.along("contact_normals", g)
            ft1, ft2 = x.along("contact_tangents_1", g), x.along("contact_tangents_2", g)
            out += [friction_rows(fn, ft1, ft2, x.p["mu"], self.pyramid), fn]
        return _stack(out)

    def bounds(self, data: ProblemData, k: int) -> list[RowBound]:
        """Non-negative for the feet loaded over the interval."""
        loaded = data.schedule.loaded[k]
        nf, times = len(loaded), sample_times(data, k, self.samples)
        per, faces = self._per_sample_rows(nf), 4 if self.pyramid else 1
        out = []
        for j in range(self.samples):
            for i, leg in enumerate(data.robot.leg_names):
                if not loaded[i]:
                    continue
                out += [RowBound(per * j + faces * i + c, 0.0, INF, f"{leg} face {c} s{j + 1}",
                                 times[j]) for c in range(faces)]  # fmt: skip
                out.append(RowBound(per * j + faces * nf + i, 0.0, INF, f"{leg} normal s{j + 1}",
                                    times[j]))  # fmt: skip
        return out

    def _per_sample_rows(self, nf: int) -> int:
        return (5 if self.pyramid else 2) * nf


@dataclass(frozen=True)
class SampleForceZero(VariableBound):
    """Sample forces are zero on feet not down over the whole interval [m·g].

    Also on the last knot, which starts no interval.
    """

    samples: int = 2

    name = "swing_force_zero"
    component = "g"
    unit = "m·g"

    def box(self, data: ProblemData, k: int) -> VariableBox:
        """Zero except for the feet loaded over interval ``k``."""
        s = data.schedule
        loaded = s.loaded[k] if k < s.n - 1 else np.zeros(s.contact.shape[1], dtype=bool)
        free = np.tile(np.repeat(loaded, 3), self.samples)
        names = [f"{leg} {c} s{j + 1}" for j in range(self.samples)
                 for leg in data.robot.leg_names for c in "xyz"]  # fmt: skip
        return VariableBox(np.where(free, -INF, 0.0), np.where(free, INF, 0.0), names)


def sample_force_guess(data: ProblemData, k: int, samples: int) -> np.ndarray:
    """Initial sample forces of interval ``k`` [m·g]: linear from the knot's guess to the end's.

    The end of the interval carries the guess's
    :attr:`~hexopt.trajopt.guess.InitialGuess.interval_end_forces` (the static forces of the
    feet loaded over the interval), or the next knot's forces where that knot loads the same
    feet (equal in the plan's guess; a receding window's overlap brings solved ones there).
    The next knot's forces alone would be zero on every loaded foot at the end of a phase's
    last interval, where the next knot already loads the other feet.
    """
    s, forces = data.schedule, data.guess.forces / data.weight
    if k == s.n - 1 or samples == 0:
        return np.zeros(3 * s.contact.shape[1] * samples)
    loaded = s.loaded[k][:, None]
    same_feet = bool(np.array_equal(s.loaded[k], s.loaded[k + 1]))
    end = forces[k + 1] if same_feet else data.guess.interval_end_forces[k] / data.weight
    return np.concatenate([np.where(loaded, (1 - j / samples) * forces[k] + j / samples * end,
                                    0.0).ravel() for j in range(1, samples + 1)])  # fmt: skip
