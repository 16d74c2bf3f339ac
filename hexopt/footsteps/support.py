r"""Static stability: the support polygon of the stance feet and the margin of a point in it.

The support polygon is the convex hull of the stance feet projected on the ground plane. The
*stability margin* of a point ``p`` (the centre-of-mass projection) is

.. math::

    m(p) = \min_{e \in \text{hull edges}} n_e^\top (p - a_e),

with ``n_e`` the inward unit normal of edge ``e`` and ``a_e`` one of its ends: the distance from
``p`` to the polygon boundary when ``p`` is inside, negative when it is outside, and ≤ 0 for a
degenerate polygon (fewer than three feet, or all on a line). Everything here is vectorised
over a batch of polygons of at most a handful of feet: a pair of feet ``(i, j)`` is a hull edge
when every other stance foot lies on one side of the line through them, so no hull has to be
built one by one.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

_EPS = 1e-12


@lru_cache(maxsize=16)
def _pairs(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
    """Index pairs ``(i, j)``, ``i < j``, of ``n`` feet and ``[P, n]`` "another foot" masks."""
    pairs = np.array(list(combinations(range(n), 2)), dtype=np.int64).reshape(-1, 2)
    others = np.ones((len(pairs), n), dtype=bool)
    others[np.arange(len(pairs)), pairs[:, 0]] = False
    others[np.arange(len(pairs)), pairs[:, 1]] = False
    for array in (pairs, others):
        array.setflags(write=False)
    return pairs[:, 0], pairs[:, 1], others


def _edge_normals(
    feet: NDArray[np.float64], stance: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]:
    """Compute unit normals, anchors and hull-edge flags of every pair of feet, batched.

    Returns:
        ``normals [B, P, 2]``, ``anchors [B, P, 2]``, ``inward_pos [B, P]`` (the pair is a hull
        edge with the polygon on the side its normal points to), ``inward_neg [B, P]``.

    """
    i, j, others = _pairs(feet.shape[1])
    a = feet[:, i]
    dx, dy = feet[:, j, 0] - a[..., 0], feet[:, j, 1] - a[..., 1]
    length = np.sqrt(dx * dx + dy * dy)
    inv = 1.0 / np.maximum(length, _EPS)
    nx, ny = -dy * inv, dx * inv
    # side[b, p, k] = n_p · (foot_k - a_p)
    side = nx[..., None] * (feet[:, None, :, 0] - a[..., 0, None])
    side += ny[..., None] * (feet[:, None, :, 1] - a[..., 1, None])
    tol = 1e-9 * max(1.0, float(np.abs(feet).max()))
    other = stance[:, None, :] & others[None]
    used = stance[:, i] & stance[:, j] & (length > _EPS)
    pos = used & ~((side < -tol) & other).any(axis=-1)
    neg = used & ~((side > tol) & other).any(axis=-1)
    return np.stack([nx, ny], axis=-1), a, pos, neg


def stability_margins(feet: ArrayLike, stance: ArrayLike, points: ArrayLike) -> NDArray[np.float64]:
    """Stability margin [m] of ``points`` in the support polygons of ``feet``, batched.

    Args:
        feet: ``[B, n, 2+]`` foot positions [m] (only x, y are used), or ``[n, 2+]``.
        stance: ``[B, n]`` or ``[n]`` True for the feet that are down.
        points: ``[B, 2+]`` or ``[2+]`` the points (centre-of-mass projections) [m].

    Returns:
        ``[B]`` (or a scalar for unbatched input): distance to the boundary inside, negative
        outside, ``-inf`` with fewer than two stance feet.

    """
    feet_a = np.asarray(feet, dtype=float)
    single = feet_a.ndim == 2
    feet_a = (feet_a[None] if single else feet_a)[..., :2]
    batch, n = feet_a.shape[:2]
    stance_a = np.broadcast_to(np.asarray(stance, dtype=bool), (batch, n))
    pts = np.broadcast_to(np.asarray(points, dtype=float)[..., :2], (batch, 2))
    if n < 2:
        out = np.full(batch, -np.inf)
        return out[0] if single else out
    normals, anchors, pos, neg = _edge_normals(feet_a, stance_a)
    dist = np.einsum("bpc,bpc->bp", normals, pts[:, None, :] - anchors)
    cand = np.minimum(np.where(pos, dist, np.inf), np.where(neg, -dist, np.inf))
    margin = cand.min(axis=1)
    margin[~np.isfinite(margin)] = -np.inf
    return margin[0] if single else margin


def stability_margin(feet: ArrayLike, stance: ArrayLike, point: ArrayLike) -> float:
    """Stability margin [m] of one point in one support polygon (see :func:`stability_margins`)."""
    return float(stability_margins(feet, stance, point))


def support_halfplanes(
    feet: ArrayLike, stance: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Support polygon as half-planes: ``p`` is inside with margin ``m`` iff ``A p <= b - m``.

    Args:
        feet: ``[n, 2+]`` foot positions [m].
        stance: ``[n]`` True for feet that are down (default: all).

    Returns:
        ``A [E, 2]`` (rows: outward unit normals) and ``b [E]`` [m], one row per hull edge
        (a degenerate polygon yields both sides of its line).

    """
    feet_a = np.asarray(feet, dtype=float)[None, :, :2]
    n = feet_a.shape[1]
    stance_a = np.ones((1, n), bool) if stance is None else np.asarray(stance, bool)[None]
    normals, anchors, pos, neg = _edge_normals(feet_a, stance_a)
    rows = np.concatenate([-normals[0][pos[0]], normals[0][neg[0]]])
    anchor = np.concatenate([anchors[0][pos[0]], anchors[0][neg[0]]])
    return _distinct_halfplanes(rows, np.einsum("ec,ec->e", rows, anchor))


def _distinct_halfplanes(
    rows: NDArray[np.float64], offsets: NDArray[np.float64], tol: float = 1e-9
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Drop repeated half-planes: feet collinear on a hull edge give one edge per foot pair."""
    keep: list[int] = []
    for e in range(len(rows)):
        if not any(
            np.abs(rows[e] - rows[k]).max() <= tol and abs(offsets[e] - offsets[k]) <= tol
            for k in keep
        ):
            keep.append(e)
    return rows[keep], offsets[keep]


def polygon_centroid(feet: ArrayLike, stance: ArrayLike | None = None) -> NDArray[np.float64]:
    """Area centroid ``[2]`` [m] of the support polygon (vertex mean if degenerate)."""
    pts = np.asarray(feet, dtype=float)[:, :2]
    if stance is not None:
        pts = pts[np.asarray(stance, bool)]
    centre = pts.mean(axis=0)
    if len(pts) < 3:
        return centre
    try:
        hull = ConvexHull(pts)
    except QhullError:  # all feet on a line
        return centre
    ordered = pts[hull.vertices]  # counter-clockwise in 2-D
    x, y = ordered[:, 0], ordered[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)
