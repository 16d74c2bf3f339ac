r"""Local coordinates of the free-flyer configuration around a reference (CasADi).

The NLP's configuration variable at a knot is a tangent-like vector ``δ = [δp, δθ, δq_j]`` about
a fixed reference configuration ``q_ref`` (the initial guess):

.. math::

    p = p_{ref} + δp,\qquad
    \mathrm{quat} = \mathrm{quat}_{ref} \otimes
        \frac{[\,δθ/2,\ 1\,]}{\lVert [\,δθ/2,\ 1\,] \rVert},\qquad q_j = q_{j,ref} + δq_j .

The map is smooth and one-to-one for rotations of less than π away from the reference, so the
orientation has no singularity in the range used and the quaternion stays unit by construction.
Its inverse is ``δθ = 2 r_{xyz} / r_w`` with ``r = quat_ref^{-1} ⊗ quat``. Quaternions are
``[x, y, z, w]`` as in Pinocchio's ``q``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca


def quat_mul(a: Any, b: Any) -> Any:
    """Hamilton product ``a ⊗ b`` of quaternions ``[x, y, z, w]``."""
    av, aw = a[:3], a[3]
    bv, bw = b[:3], b[3]
    vec = aw * bv + bw * av + ca.cross(av, bv)
    return ca.vertcat(vec, aw * bw - ca.dot(av, bv))


def quat_conj(a: Any) -> Any:
    """Conjugate (inverse of a unit quaternion) ``[-x, -y, -z, w]``."""
    return ca.vertcat(-a[:3], a[3])


def from_chart(q_ref: Any, delta: Any) -> Any:
    """Map local coordinates ``delta`` [nv] about ``q_ref`` to the configuration ``q`` [nq]."""
    r = ca.vertcat(0.5 * delta[3:6], 1.0)
    r = r / ca.sqrt(ca.sumsqr(r))
    return ca.vertcat(q_ref[:3] + delta[:3], quat_mul(q_ref[3:7], r), q_ref[7:] + delta[6:])


def to_chart(q_ref: Any, q: Any) -> Any:
    """Local coordinates ``delta`` [nv] of configuration ``q`` about ``q_ref`` (inverse map)."""
    r = quat_mul(quat_conj(q_ref[3:7]), q[3:7])
    return ca.vertcat(q[:3] - q_ref[:3], 2.0 * r[:3] / r[3], q[7:] - q_ref[7:])


def chart_functions(nq: int) -> tuple[ca.Function, ca.Function]:
    """CasADi functions ``from_chart(q_ref, delta) -> q`` and ``to_chart(q_ref, q) -> delta``."""
    nv = nq - 1
    q_ref = ca.SX.sym("q_ref", nq)
    delta = ca.SX.sym("delta", nv)
    q = ca.SX.sym("q", nq)
    return (
        ca.Function("from_chart", [q_ref, delta], [from_chart(q_ref, delta)]),
        ca.Function("to_chart", [q_ref, q], [to_chart(q_ref, q)]),
    )
