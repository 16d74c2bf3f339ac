"""The individual verification checks, as pure functions of numeric arrays.

Each returns :class:`~hexopt.verify.report.Check` objects whose ``where`` names the knot (or
dense sample), time and foot/joint of the worst value.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hexopt.verify.report import Check


def _where(t: NDArray[np.float64], k: int | np.integer, label: str = "") -> str:
    return f"sample {k}, t={t[k]:.3f} s" + (f", {label}" if label else "")


def base_wrench(t: NDArray, residual: NDArray, weight: float, rel_tol: float) -> Check:
    """Check the base rows of RNEA − Σ Jᵀf at every knot (∞-norm) against ``rel_tol · m·g``."""
    base = np.abs(residual[:, :6]).max(axis=1)
    k = int(np.argmax(base))
    return Check.bound(
        "base_wrench_residual",
        base[k],
        rel_tol * weight,
        unit="N|N·m",
        where=_where(t, k),
        description="base rows of RNEA(q, v, a) - sum J^T f at every knot",
    )


def contact_forces(
    t: NDArray,
    forces: NDArray,
    contact: NDArray,
    normals: NDArray,
    mu: float,
    min_normal: float,
    tol: float,
    foot_names: tuple[str, ...],
) -> list[Check]:
    """Check the exact friction cone and minimum normal force on stance feet, zero on swing feet.

    Args:
        t: ``[N]`` sample times [s].
        forces: ``[N, nf, 3]`` world forces [N].
        contact: ``[N, nf]`` True for stance feet.
        normals: ``[N, nf, 3]`` unit terrain normals at the footholds.
        mu: Friction coefficient.
        min_normal: Minimum normal force [N].
        tol: Absolute tolerance [N].
        foot_names: Foot names, for ``where``.

    """
    fn = np.einsum("nfi,nfi->nf", forces, normals)
    ft = np.linalg.norm(forces - fn[..., None] * normals, axis=-1)
    cone = np.where(contact, ft - mu * fn, -np.inf)
    normal = np.where(contact, fn, np.inf)
    swing = np.where(contact, 0.0, np.linalg.norm(forces, axis=-1))
    kc, ic = np.unravel_index(np.argmax(cone), cone.shape)
    kn, in_ = np.unravel_index(np.argmin(normal), normal.shape)
    ks, is_ = np.unravel_index(np.argmax(swing), swing.shape)
    return [
        Check.bound(
            "friction_cone",
            cone[kc, ic],
            tol,
            unit="N",
            where=_where(t, kc, foot_names[ic]),
            description="max over stance feet of |f_t| - mu f_n (exact cone about the normal)",
        ),
        Check.bound(
            "min_normal_force",
            normal[kn, in_],
            min_normal - tol,
            sense=">=",
            unit="N",
            where=_where(t, kn, foot_names[in_]),
            description="min normal force over loaded stance feet (down at this knot and the next)",
        ),
        Check.bound(
            "swing_force_zero",
            swing[ks, is_],
            tol,
            unit="N",
            where=_where(t, ks, foot_names[is_]),
            description="max force norm on feet not loaded (swing, or lifting off at this knot)",
        ),
    ]


def ratio_limit(
    name: str,
    t: NDArray,
    values: NDArray,
    limits: NDArray,
    joint_names: tuple[str, ...],
    description: str,
    rel_tol: float = 1e-6,
) -> Check:
    """``max |value| / limit`` over samples and joints, against ``1 + rel_tol``."""
    ratio = np.abs(values) / limits
    k, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    return Check.bound(
        name,
        ratio[k, j],
        1.0 + rel_tol,
        unit="of limit",
        where=_where(t, k, joint_names[j]),
        description=description,
    )


def position_limits(
    t: NDArray,
    qj: NDArray,
    lower: NDArray,
    upper: NDArray,
    joint_names: tuple[str, ...],
    tol: float = 1e-6,
) -> Check:
    """Largest excursion of the joint angles beyond their limits [rad] (0 inside)."""
    excess = np.maximum(lower - qj, qj - upper)
    k, j = np.unravel_index(np.argmax(excess), excess.shape)
    return Check.bound(
        "joint_position_limits",
        max(float(excess[k, j]), 0.0),
        tol,
        unit="rad",
        where=_where(t, k, joint_names[j]),
        description="max excursion beyond the URDF position limits (knots and dense samples)",
    )


def stance_drift(
    t: NDArray, feet: NDArray, footholds: NDArray, stance: NDArray, foot_names: tuple, tol: float
) -> Check:
    """Largest distance of a stance foot from its foothold over the (dense) samples [m]."""
    dist = np.where(stance, np.linalg.norm(feet - footholds, axis=-1), 0.0)
    k, i = np.unravel_index(np.argmax(dist), dist.shape)
    return Check.bound(
        "stance_drift",
        dist[k, i],
        tol,
        unit="m",
        where=_where(t, k, foot_names[i]),
        description="max distance of stance feet from their footholds, sampled densely",
    )


def swing_profile(
    t_knots: NDArray, contact: NDArray, t: NDArray, ramp: float
) -> tuple[NDArray, NDArray]:
    """Swing mask and required-clearance fraction at samples ``t`` from the knot contacts.

    A swing of foot i runs from the last contact knot before a run of swing knots to the first
    contact knot after it; the fraction ramps quadratically from 0 at both ends to 1 after
    ``ramp`` of the swing: ``min(1, (min(τ, 1 − τ) / ramp)²)``.

    Returns:
        ``(swing [len(t), nf] bool, fraction [len(t), nf])``.

    """
    n, nf = contact.shape
    swing = np.zeros((len(t), nf), dtype=bool)
    frac = np.zeros((len(t), nf))
    for i in range(nf):
        k = 0
        while k < n:
            if contact[k, i]:
                k += 1
                continue
            start = k
            while k < n and not contact[k, i]:
                k += 1
            t0 = t_knots[max(start - 1, 0)]
            t1 = t_knots[min(k, n - 1)]
            inside = (t > t0) & (t < t1)
            tau = (t[inside] - t0) / (t1 - t0)
            swing[inside, i] = True
            frac[inside, i] = np.minimum(1.0, (np.minimum(tau, 1.0 - tau) / ramp) ** 2)
    return swing, frac


def swing_clearance(
    t: NDArray,
    feet: NDArray,
    terrain_height: NDArray,
    swing: NDArray,
    required: NDArray,
    foot_names: tuple,
    tol: float,
) -> Check:
    """Smallest margin of swing feet above terrain + required clearance, over dense samples [m]."""
    margin = np.where(swing, feet[..., 2] - terrain_height - required, np.inf)
    k, i = np.unravel_index(np.argmin(margin), margin.shape)
    value = float(margin[k, i]) if np.isfinite(margin[k, i]) else 0.0
    return Check.bound(
        "swing_clearance",
        value,
        -tol,
        sense=">=",
        unit="m",
        where=_where(t, k, foot_names[i]),
        description="min over dense swing samples of foot height - terrain - required clearance",
    )


def support_margin(
    t: NDArray, com: NDArray, footholds: NDArray, contact: NDArray, margin: float, tol: float
) -> Check:
    """Smallest distance of the CoM ground projection inside the stance polygon [m].

    The polygon is the convex hull (scipy/Qhull) of the stance footholds at each knot; knots with
    fewer than three stance feet are skipped. Negative values are outside.
    """
    from scipy.spatial import ConvexHull

    worst, where = np.inf, 0
    for k in range(len(t)):
        pts = footholds[k, contact[k], :2]
        if len(pts) < 3:
            continue
        hull = ConvexHull(pts)
        # hull.equations: n·x + d <= 0 inside, with unit outward normals n
        dist = -(hull.equations[:, :2] @ com[k, :2] + hull.equations[:, 2])
        if dist.min() < worst:
            worst, where = float(dist.min()), k
    value = worst if np.isfinite(worst) else 0.0
    return Check.bound(
        "support_polygon",
        value,
        margin - tol,
        sense=">=",
        unit="m",
        where=_where(t, where),
        description="min over knots of the CoM projection's distance inside the stance polygon",
    )
