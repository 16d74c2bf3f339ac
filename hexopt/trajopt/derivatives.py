"""The NLP's functions assembled from its knot and interval kernels, mapped over the knots.

CasADi's automatic Jacobian and Hessian of the whole NLP differentiate ``N`` inlined copies of
the rigid-body dynamics (seconds to minutes of set-up, growing with ``N``). Here the kernels of
one knot and one interval (:mod:`hexopt.trajopt.kernels`) are mapped over the knots, and the
block-diagonal (knots) and block-tridiagonal (intervals) pieces are assembled into the sparse
Jacobian of the constraints and the Hessian of the Lagrangian, passed to the solver as
``grad_f``, ``jac_g`` and ``hess_lag``. With the terrain as data, each evaluation first computes
the terrain data at the feet from ``w`` (:mod:`hexopt.trajopt.ground`), to the derivative order
the evaluation needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sps

from hexopt.trajopt.ground import ground_data_function
from hexopt.trajopt.kernels import StageKernels


def _block_triplets(
    sparsity: ca.Sparsity, blocks: int, row_step: int, col_step: int, row_start: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Global ``(rows, cols)`` of the nonzeros of ``blocks`` mapped copies of a kernel output.

    Copy ``j`` sits at rows ``row_start + j·row_step`` and columns ``j·col_step``; the order is
    that of the nonzeros of the mapped output (copy by copy, each in CCS order).
    """
    r, c = (np.asarray(v, dtype=np.int64) for v in sparsity.get_triplet())
    j = np.repeat(np.arange(blocks), r.size)
    return row_start + np.tile(r, blocks) + j * row_step, np.tile(c, blocks) + j * col_step


def _summed(
    rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]
) -> tuple[ca.Sparsity, ca.DM]:
    """The sparsity of the entries ``(rows, cols)`` and the 0/1 matrix summing into its nonzeros.

    ``nonzeros = S @ values`` adds up values that land on the same entry (the diagonal blocks
    that a knot and its two intervals share); a value whose row is negative is left out.
    """
    kept = np.flatnonzero(rows >= 0)
    linear = cols[kept] * shape[0] + rows[kept]  # CCS order: by column, then row
    unique, where = np.unique(linear, return_inverse=True)
    sparsity = ca.Sparsity.triplet(
        shape[0], shape[1], (unique % shape[0]).tolist(), (unique // shape[0]).tolist()
    )
    summing = sps.csc_matrix((np.ones(kept.size), (where, kept)), shape=(unique.size, rows.size))
    return sparsity, _casadi_matrix(summing)


def _casadi_matrix(matrix: sps.csc_matrix) -> ca.DM:
    """``matrix`` as a sparse ``ca.DM``, built from its CCS arrays.

    ``ca.DM(scipy_matrix)`` and ``ca.DM(sparsity, ndarray)`` convert entry by entry (about a
    second for the Hessian's summing matrix of the default problem); Python lists take 1/15 of
    that.
    """
    matrix = sps.csc_matrix(matrix).sorted_indices()  # a copy: the caller's matrix stays
    sparsity = ca.Sparsity(
        matrix.shape[0], matrix.shape[1], matrix.indptr.tolist(), matrix.indices.tolist()
    )
    return ca.DM(sparsity, matrix.data.tolist())


@dataclass(frozen=True)
class Assembly:
    """How the kernels combine into the NLP (see :func:`assemble`).

    Attributes:
        kernels: The stage kernels.
        height_fn: The terrain's B-spline (for the terrain data; unused when inline).
        knot_params, interval_params: ``[n_p, N]`` and ``[n_pi, N-1]`` parameters.
        index: Rows of ``[vec(knot rows); vec(interval rows)]`` that form ``g``, in order.
        knot_weight: Factor of each knot's cost sum in the objective (1 / N).
        rate_weight: Factor of each interval's force-rate cost (1 / duration).

    """

    kernels: StageKernels
    height_fn: ca.Function
    knot_params: np.ndarray
    interval_params: np.ndarray
    index: list[int]
    knot_weight: float
    rate_weight: float

    @property
    def n(self) -> int:
        """Knots."""
        return int(self.knot_params.shape[1])

    def terrain_data(self, W: Any, order: int) -> tuple[Any, Any]:
        """Terrain data ``[per_point nf, N]`` at the knots and at the interval samples."""
        k = self.kernels
        n = self.n
        if k.knot_points is None or k.interval_points is None:
            return ca.DM(0, n), ca.DM(0, n - 1)
        ground = ground_data_function(self.height_fn, order)
        per = k.ground_per_point
        xy_k = k.knot_points.map(n)(W, ca.DM(self.knot_params))
        data_k = ground.map(xy_k.numel() // 2)(ca.reshape(xy_k, 2, -1))
        t_k = ca.reshape(data_k, per * xy_k.shape[0] // 2, n)
        xy_i = k.interval_points.map(n - 1)(W[:, :-1], ca.DM(self.interval_params))
        if xy_i.shape[0] == 0:
            return t_k, ca.DM(0, n - 1)
        data_i = ground.map(xy_i.numel() // 2)(ca.reshape(xy_i, 2, -1))
        return t_k, ca.reshape(data_i, per * xy_i.shape[0] // 2, n - 1)

    def values(self, W: Any) -> tuple[Any, Any, Any]:
        """``(g, objective, cost vector)`` at ``W`` ``[nw, N]`` (cost terms: knots' means, rate)."""
        k, n = self.kernels, self.n
        t_k, t_i = self.terrain_data(W, 0)
        P, PI = ca.DM(self.knot_params), ca.DM(self.interval_params)
        G_k, C_k = k.knot_eval.map(n)(W, P, t_k)
        G_i, C_i = k.interval_eval.map(n - 1)(W[:, :-1], W[:, 1:], PI, t_i)
        g = ca.vertcat(ca.vec(G_k), ca.vec(G_i))[self.index]
        cost_vector = ca.vertcat(ca.sum2(C_k) * self.knot_weight, ca.sum2(C_i) * self.rate_weight)
        return g, ca.sum1(cost_vector), cost_vector

    def _symbols(self) -> tuple[int, Any, Any, Any, ca.DM, ca.DM]:
        """``(nw, w, p, W, P, PI)``: the variables (flat, then ``[nw, N]``) and parameters."""
        nw = self.kernels.knot_eval.size1_in(0)
        w = ca.MX.sym("x", nw * self.n)
        W = ca.reshape(w, nw, self.n)
        P, PI = ca.DM(self.knot_params), ca.DM(self.interval_params)
        return nw, w, ca.MX.sym("p", 0), W, P, PI

    def derivative_functions(self) -> dict[str, ca.Function]:
        """``grad_f``, ``jac_g`` and (unless limited-memory) ``hess_lag`` for nlpsol."""
        k, n = self.kernels, self.n
        nw, w, p, W, P, PI = self._symbols()
        W0, W1 = W[:, :-1], W[:, 1:]
        kw, rw = self.knot_weight, self.rate_weight

        t_k, t_i = self.terrain_data(W, 1)
        f_k, grad_k = k.knot_grad.map(n)(W, P, t_k)
        f_i, grad_i = k.interval_grad.map(n - 1)(W0, W1, PI, t_i)
        f = kw * ca.sum2(f_k) + rw * ca.sum2(f_i)
        grad = kw * grad_k + rw * (
            ca.horzcat(grad_i[:nw, :], ca.MX(nw, 1)) + ca.horzcat(ca.MX(nw, 1), grad_i[nw:, :])
        )
        out = {
            "grad_f": ca.Function(
                "nlp_grad_f", [w, p], [f, ca.vec(grad)], ["x", "p"], ["f", "grad_f_x"]
            )
        }

        G_k, J_k = k.knot_jac.map(n)(W, P, t_k)
        G_i, J_i = k.interval_jac.map(n - 1)(W0, W1, PI, t_i)
        g = ca.vertcat(ca.vec(G_k), ca.vec(G_i))[self.index]
        out["jac_g"] = ca.Function(
            "nlp_jac_g", [w, p], [g, self._jacobian(J_k, J_i, nw)], ["x", "p"], ["g", "jac_g_x"]
        )
        if k.knot_hess is None or k.interval_hess is None:
            return out
        out["hess_lag"] = self.hessian_function(k.knot_hess, k.interval_hess)
        return out

    def gauss_newton_hessian_function(self) -> ca.Function | None:
        """``hess_lag`` of the Gauss–Newton kernels kept beside the exact ones, if any."""
        k = self.kernels
        if k.knot_hess_gauss_newton is None or k.interval_hess_gauss_newton is None:
            return None
        return self.hessian_function(k.knot_hess_gauss_newton, k.interval_hess_gauss_newton)

    def hessian_function(self, knot_hess: ca.Function, interval_hess: ca.Function) -> ca.Function:
        """``hess_lag`` (upper triangle) from a knot and an interval Hessian kernel."""
        k, n = self.kernels, self.n
        nw, w, p, W, P, PI = self._symbols()
        W0, W1 = W[:, :-1], W[:, 1:]
        kw, rw = self.knot_weight, self.rate_weight
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", len(self.index))
        n_k, n_i = k.knot_eval.size1_out(0), k.interval_eval.size1_out(0)
        n_all = n_k * n + n_i * (n - 1)
        scatter = sps.csc_matrix(
            (np.ones(len(self.index)), (np.asarray(self.index), np.arange(len(self.index)))),
            shape=(n_all, len(self.index)),
        )
        lam_all = ca.mtimes(_casadi_matrix(scatter), lam_g)
        lam_kk = ca.reshape(lam_all[: n_k * n], n_k, n)
        lam_ii = ca.reshape(lam_all[n_k * n :], n_i, n - 1)
        t_k2, t_i2 = self.terrain_data(W, 2)
        H_k = knot_hess.map(n)(W, P, t_k2, lam_f * kw, lam_kk)
        H_i = interval_hess.map(n - 1)(W0, W1, PI, t_i2, lam_f * rw, lam_ii)
        # the kernels give upper triangles; an interval's block spans its two knots' variables,
        # so every kernel entry lands in the upper triangle, shared diagonal blocks summed
        rows_k, cols_k = _block_triplets(knot_hess.sparsity_out(0), n, nw, nw)
        rows_i, cols_i = _block_triplets(interval_hess.sparsity_out(0), n - 1, nw, nw)
        sparsity, summing = _summed(
            np.concatenate([rows_k, rows_i]), np.concatenate([cols_k, cols_i]), (nw * n, nw * n)
        )
        hess = ca.MX(sparsity, ca.mtimes(summing, ca.vertcat(H_k.nz[:], H_i.nz[:])))
        return ca.Function(
            "nlp_hess_l",
            [w, p, lam_f, lam_g],
            [hess],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        )

    def _jacobian(self, J_k: Any, J_i: Any, nw: int) -> Any:
        """The constraint Jacobian (rows in ``g`` order) from the mapped kernels' Jacobians."""
        k, n = self.kernels, self.n
        n_k = k.knot_jac.size1_out(0)
        rows_k, cols_k = _block_triplets(k.knot_jac.sparsity_out(1), n, n_k, nw)
        rows_i, cols_i = _block_triplets(
            k.interval_jac.sparsity_out(1), n - 1, k.interval_jac.size1_out(0), nw, n_k * n
        )
        position = np.full(n_k * n + k.interval_jac.size1_out(0) * (n - 1), -1)
        position[np.asarray(self.index)] = np.arange(len(self.index))  # row of g per kernel row
        sparsity, summing = _summed(
            position[np.concatenate([rows_k, rows_i])],
            np.concatenate([cols_k, cols_i]),
            (len(self.index), nw * n),
        )
        return ca.MX(sparsity, ca.mtimes(summing, ca.vertcat(J_k.nz[:], J_i.nz[:])))
