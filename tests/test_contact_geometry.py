"""The friction-cone geometry the optimiser and the verifier share (robot.contact_geometry)."""

from __future__ import annotations

import numpy as np
import pytest

from hexopt.robot.contact_geometry import pyramid_rows, tangent_basis


def _normals(rng: np.random.Generator, count: int) -> np.ndarray:
    """Random normals of the upper half-space, plus the axes and one near x̂ (helper switch)."""
    random = rng.normal(size=(count, 3))
    random[:, 2] = np.abs(random[:, 2])
    special = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0], [0.95, 0, 0.31], [0.3, -0.2, 2.0]])
    return np.vstack([special, random])


def test_tangent_basis_is_right_handed_orthonormal():
    """(t1, t2, n̂) is an orthonormal right-handed frame for any normal of any length."""
    for normal in _normals(np.random.default_rng(0), 200):
        n = normal / np.linalg.norm(normal)
        t1, t2 = tangent_basis(normal)
        frame = np.column_stack([t1, t2, n])
        np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
        assert np.linalg.det(frame) == pytest.approx(1.0, abs=1e-12)


def test_pyramid_rows_are_inscribed_in_the_cone():
    """Row 0 is the unit normal; a force passes all rows iff it pushes and lies in the pyramid:
    every such force is inside the exact cone, every force inside the cone of μ cos(π/n) passes,
    and a force just outside the exact cone fails."""
    rng = np.random.default_rng(1)
    mu, n_sides = 0.7, 16
    mu_in = mu * np.cos(np.pi / n_sides)
    for normal in _normals(rng, 50):
        rows = pyramid_rows(3.0 * normal, mu, n_sides)
        n = normal / np.linalg.norm(normal)
        t1, t2 = tangent_basis(normal)
        assert rows.shape == (n_sides + 1, 3)
        np.testing.assert_allclose(rows[0], n, atol=1e-15)
        for angle in rng.uniform(0, 2 * np.pi, 20):
            d = np.cos(angle) * t1 + np.sin(angle) * t2
            inside = 2.0 * n + 0.999 * mu_in * 2.0 * d
            outside = 2.0 * n + 1.001 * mu * 2.0 * d
            assert np.all(rows @ inside >= 0)
            assert np.any(rows @ outside < 0)
        forces = rng.normal(size=(500, 3))
        accepted = forces[np.all(forces @ rows.T >= 0, axis=1)]
        normal_part = accepted @ n
        tangential = np.linalg.norm(accepted - normal_part[:, None] * n, axis=1)
        assert len(accepted) > 0 and np.all(tangential <= mu * normal_part + 1e-12)
        assert rows[0] @ -n < 0  # a pulling force fails the normal row
