"""What the terms of one knot or one interval are written in: the stage's symbolic quantities.

Computed once per stage function and shared by every term (so the rigid-body dynamics, the foot
kinematics and the terrain heights each appear once in the expression graph).
"""

from __future__ import annotations

from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from hexopt.trajopt.chart import from_chart, to_chart
from hexopt.trajopt.formulation.term import Dims
from hexopt.trajopt.ground import InterpolantGround, LocalQuadraticGround

Ground = InterpolantGround | LocalQuadraticGround
GRAVITY = 9.81


def split_stage(w: Any, dims: Dims) -> tuple[Any, Any, Any, Any, list[Any]]:
    """``(δ, v, a, f, [g_1 … g_m])`` of one knot's variables."""
    nv, nf = dims.nv, dims.nf
    f_end = 3 * nv + 3 * nf
    samples = [w[f_end + 3 * nf * j : f_end + 3 * nf * (j + 1)] for j in range(dims.force_samples)]
    return w[:nv], w[nv : 2 * nv], w[2 * nv : 3 * nv], w[3 * nv : f_end], samples


class KnotQuantities:
    """The symbolic quantities of one knot.

    Attributes:
        robot, twin, ground, dims: The robot, its CasADi twin, the terrain model, the sizes.
        w: The knot's variables; delta, v, a, f: its chart coordinates, velocity,
            acceleration and contact forces [m·g].
        p: Parameter name → its symbol (see :class:`~hexopt.trajopt.formulation.term.Parameter`).
        t: Terrain data under the feet (``ground.per_point`` values per foot).

    """

    def __init__(
        self, robot: Any, twin: Any, ground: Ground, dims: Dims, w: Any, p: dict[str, Any], t: Any
    ) -> None:
        self.robot, self.twin, self.ground, self.dims = robot, twin, ground, dims
        self.w, self.p, self.t = w, p, t
        self.delta, self.v, self.a, self.f, _ = split_stage(w, dims)

    @property
    def weight(self) -> float:
        """``m·g`` [N]."""
        return float(self.robot.mass) * GRAVITY

    @cached_property
    def q(self) -> Any:
        """Configuration."""
        return from_chart(self.p["q_ref"], self.delta)

    @cached_property
    def tau(self) -> Any:
        """``RNEA(q, v, a) − Σ Jᵢᵀ fᵢ`` [N, N·m]: base rows, then the joint torques."""
        forces = ca.reshape(self.f * self.weight, 3, self.dims.nf)
        return self.twin.rnea(self.q, self.v, self.a, forces)

    @cached_property
    def feet(self) -> Any:
        """Foot positions ``[3 nf]`` (foot major) [m]."""
        return ca.vec(self.twin.foot_positions(self.q))

    @cached_property
    def foot_velocities(self) -> Any:
        """Foot velocities ``[3 nf]`` [m/s]."""
        return ca.vec(self.twin.foot_velocities(self.q, self.v))

    @cached_property
    def com(self) -> Any:
        """Centre of mass [m]."""
        return self.twin.com(self.q)

    def _along(self, name: str) -> Any:
        d, f = self.p[name], self.f
        return ca.vertcat(
            *[ca.dot(d[3 * i : 3 * i + 3], f[3 * i : 3 * i + 3]) for i in range(self.dims.nf)]
        )

    @cached_property
    def normal_forces(self) -> Any:
        """``[nf]`` force components along the terrain normals [m·g]."""
        return self._along("contact_normals")

    @cached_property
    def tangent_forces(self) -> tuple[Any, Any]:
        """``([nf], [nf])`` force components along the two tangents [m·g]."""
        return self._along("contact_tangents_1"), self._along("contact_tangents_2")

    @cached_property
    def terrain_under_feet(self) -> Any:
        """``[nf]`` terrain height under each foot [m]."""
        per, feet = self.ground.per_point, self.feet
        return ca.vertcat(
            *[
                self.ground.height(feet[3 * i : 3 * i + 2], self.t[per * i : per * (i + 1)])
                for i in range(self.dims.nf)
            ]
        )


class IntervalQuantities:
    """The symbolic quantities of the interval from knot ``k`` to ``k+1``.

    Attributes:
        w0, w1: The variables of knots ``k`` and ``k+1``.
        p: Parameter name → symbol (``q_ref_0``, ``q_ref_1``, ``dt`` and the terms' own).
        t: Terrain data at the clearance samples (sample major, then foot).
        swing_samples: Clearance samples inside the interval.

    """

    def __init__(
        self,
        robot: Any,
        twin: Any,
        ground: Ground,
        dims: Dims,
        w0: Any,
        w1: Any,
        p: dict[str, Any],
        t: Any,
        swing_samples: int,
    ) -> None:
        self.robot, self.twin, self.ground, self.dims = robot, twin, ground, dims
        self.w0, self.w1, self.p, self.t = w0, w1, p, t
        self.swing_samples = swing_samples
        self._states: dict[float, tuple[Any, Any]] = {}
        self.delta0, self.v0, self.a0, self.f0, self.g0 = split_stage(w0, dims)
        self.delta1, self.v1, self.a1, self.f1, _ = split_stage(w1, dims)

    @property
    def weight(self) -> float:
        """``m·g`` [N]."""
        return float(self.robot.mass) * GRAVITY

    @property
    def dt(self) -> Any:
        """Interval length [s]."""
        return self.p["dt"]

    @cached_property
    def q0(self) -> Any:
        """Configuration at knot ``k``."""
        return from_chart(self.p["q_ref_0"], self.delta0)

    def state_at(self, fraction: float) -> tuple[Any, Any]:
        """``(q, v)`` at ``s = fraction · Δt`` into the interval by the integration rule."""
        if fraction not in self._states:
            s = self.dt * fraction
            self._states[fraction] = (
                self.twin.integrate(self.q0, self.v0 * s + 0.5 * self.a0 * s * s),
                self.v0 + self.a0 * s,
            )
        return self._states[fraction]

    @cached_property
    def integration_q(self) -> Any:
        """``δ_{k+1}`` minus the chart of ``integrate(q_k, v_k Δt + a_k Δt²/2)``."""
        return self.delta1 - to_chart(self.p["q_ref_1"], self.state_at(1.0)[0])

    @cached_property
    def sample_dynamics(self) -> list[Any]:
        """``RNEA(q_s, v_s, a_k) − Σ J(q_s)ᵀ g_j`` at the dynamics samples ``s = Δt·j/m``.

        ``g_j`` are the interval's sample forces [m·g] (the last sample is the interval's end,
        with the interval's acceleration).
        """
        m, nf = len(self.g0), self.dims.nf
        out = []
        for j, g in enumerate(self.g0, start=1):
            q, v = self.state_at(j / m)
            out.append(self.twin.rnea(q, v, self.a0, ca.reshape(g * self.weight, 3, nf)))
        return out

    def along(self, name: str, forces: Any) -> Any:
        """``[nf]`` components of ``forces [3 nf]`` along the per-foot directions ``p[name]``."""
        d = self.p[name]
        return ca.vertcat(*[ca.dot(d[3 * i : 3 * i + 3], forces[3 * i : 3 * i + 3])
                            for i in range(self.dims.nf)])  # fmt: skip

    @cached_property
    def swing_sample_feet(self) -> list[Any]:
        """Foot positions ``[3, nf]`` at the clearance samples ``Δt·j/(m+1)``, ``j = 1…m``."""
        m = self.swing_samples
        return [self.twin.foot_positions(self.state_at((j + 1) / (m + 1))[0]) for j in range(m)]

    def swing_sample_heights(self) -> list[Any]:
        """Foot height above the terrain at each clearance sample, sample major then foot."""
        per, nf = self.ground.per_point, self.dims.nf
        out = []
        for j, feet in enumerate(self.swing_sample_feet):
            for i in range(nf):
                data = self.t[per * (j * nf + i) : per * (j * nf + i + 1)]
                out.append(feet[2, i] - self.ground.height(feet[:2, i], data))
        return out


def per_foot(mask: Any) -> Any:
    """A 0/1 mask per foot ``[nf]`` repeated over each foot's 3 rows."""
    return ca.vec(ca.repmat(mask.T, 3, 1))


def limits(values: Any) -> ca.DM:
    """A numeric column as a CasADi constant."""
    return ca.DM(np.asarray(values, dtype=float))
