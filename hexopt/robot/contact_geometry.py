r"""Geometry of a point contact's friction cone about a terrain normal, defined once.

The optimiser (dense contact forces, the NLP's contact frames) and the verifier (the second-
opinion force QP) both build on it; it lives below both, as the verifier never imports the
optimiser. A force ``f`` is in the friction cone of coefficient ``μ`` about the unit normal
``n`` when

.. math:: \lVert f - (f \cdot n)\, n \rVert \le \mu\, f \cdot n .

The ``n_sides``-faced pyramid inscribed in that cone (its faces touch the cone from inside, so
every force in the pyramid is in the cone) has the faces

.. math:: \mu \cos(\pi / n_{sides})\, f \cdot n - f \cdot d_j \ge 0, \quad
    d_j = \cos\theta_j\, t_1 + \sin\theta_j\, t_2,\ \theta_j = 2\pi j / n_{sides}.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def tangent_basis(normal: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors ``(t1, t2)`` orthogonal to ``normal`` and to each other.

    ``(t1, t2, n)`` is right-handed. The basis is a fixed function of the normal (``t1`` is
    ``n × x̂``, or ``n × ŷ`` when ``n`` is within about 25° of ``x̂``), so the optimiser and the
    verifier, calling it alike, agree on the tangent directions.

    Args:
        normal: ``[3]`` surface normal, any length > 0.
    """
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def pyramid_rows(normal: NDArray[np.float64], mu: float, n_sides: int) -> NDArray[np.float64]:
    """Rows ``C [n_sides + 1, 3]`` of the inscribed friction pyramid about ``normal``.

    Row 0 is the unit normal (``C[0] · f`` is the normal force [N]); rows 1.. are the faces, so
    ``C f >= 0`` iff ``f`` pushes and is inside the pyramid (hence inside the cone).

    Args:
        normal: ``[3]`` surface normal, any length > 0.
        mu: Friction coefficient of the cone.
        n_sides: Faces of the inscribed pyramid (≥ 3).
    """
    n = normal / np.linalg.norm(normal)
    t1, t2 = tangent_basis(n)
    mu_in = mu * np.cos(np.pi / n_sides)
    angles = 2.0 * np.pi * np.arange(n_sides) / n_sides
    dirs = np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2
    return np.vstack([n, mu_in * n - dirs])
