"""Structure-exploiting derivatives of the walking NLP: differentiate one knot, map, assemble.

CasADi's automatic Jacobian and Hessian of the whole NLP differentiate ``N`` inlined copies of
the rigid-body dynamics (seconds to minutes of set-up, growing with ``N``). Here the knot and
interval functions are differentiated once (SX), mapped over the knots, and the block-diagonal
(knots) and block-tridiagonal (intervals) pieces are assembled into the sparse Jacobian of the
constraints and the Hessian of the Lagrangian, passed to the solver as ``grad_f``, ``jac_g`` and
``hess_lag``. The values are exactly those of automatic differentiation of the same functions.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sps


def _shift_pair(first: list[Any], second: list[Any], nw: int) -> Any:
    """Place blocks ``first[k]`` at block column k and ``second[k]`` at k+1; sum them."""
    rows = first[0].shape[0] * len(first)
    zero = ca.MX(rows, nw)
    return ca.horzcat(ca.diagcat(*first), zero) + ca.horzcat(zero, ca.diagcat(*second))


def structured_derivatives(
    knot_fn: ca.Function,
    interval_fn: ca.Function,
    knot_params: np.ndarray,
    interval_params: np.ndarray,
    index: list[int],
    knot_weight: float,
    rate_weight: float,
) -> dict[str, ca.Function]:
    """Build ``grad_f``, ``jac_g`` and ``hess_lag`` (upper triangle) for :func:`casadi.nlpsol`.

    Args:
        knot_fn: ``(w_k, p_k) -> (rows, costs)``.
        interval_fn: ``(w_k, w_k+1, p) -> (rows, rate)``.
        knot_params: ``[n_p, N]`` knot parameters.
        interval_params: ``[n_pi, N-1]`` interval parameters.
        index: Rows of ``[vec(knot rows); vec(interval rows)]`` that form ``g``, in order.
        knot_weight: Factor of each knot's cost sum in the objective (1 / N).
        rate_weight: Factor of each interval's force-rate cost (1 / duration).

    """
    nw = knot_fn.size1_in(0)
    n = knot_params.shape[1]
    n_k, n_i = knot_fn.size1_out(0), interval_fn.size1_out(0)
    wk, pk = ca.SX.sym("w", nw), ca.SX.sym("p", knot_fn.size1_in(1))
    w0, w1 = ca.SX.sym("w0", nw), ca.SX.sym("w1", nw)
    pi = ca.SX.sym("p", interval_fn.size1_in(2))
    sigma, lam_k, lam_i = ca.SX.sym("sigma"), ca.SX.sym("lam", n_k), ca.SX.sym("lam", n_i)
    rows_k, costs = knot_fn(wk, pk)
    rows_i, rate = interval_fn(w0, w1, pi)
    cost_k = ca.sum1(costs)
    w01 = ca.vertcat(w0, w1)
    grad_k = ca.Function("grad_k", [wk, pk], [ca.gradient(cost_k, wk)]).map(n)
    grad_i = ca.Function("grad_i", [w0, w1, pi], [ca.gradient(rate, w01)]).map(n - 1)
    jac_k = ca.Function("jac_k", [wk, pk], [ca.jacobian(rows_k, wk)]).map(n)
    jac_i = ca.Function("jac_i", [w0, w1, pi], [ca.jacobian(rows_i, w01)]).map(n - 1)
    lag_k = sigma * cost_k + ca.dot(lam_k, rows_k)
    lag_i = sigma * rate + ca.dot(lam_i, rows_i)
    hess_k = ca.Function("hess_k", [wk, pk, sigma, lam_k], [ca.hessian(lag_k, wk)[0]]).map(n)
    hess_i = ca.Function("hess_i", [w0, w1, pi, sigma, lam_i], [ca.hessian(lag_i, w01)[0]]).map(
        n - 1
    )

    w = ca.MX.sym("x", nw * n)
    p = ca.MX.sym("p", 0)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", len(index))
    W = ca.reshape(w, nw, n)
    P, PI = ca.DM(knot_params), ca.DM(interval_params)
    G_k, C_k = knot_fn.map(n)(W, P)
    G_i, C_i = interval_fn.map(n - 1)(W[:, :-1], W[:, 1:], PI)
    f = knot_weight * ca.sum2(ca.sum1(C_k)) + rate_weight * ca.sum2(C_i)
    g = ca.vertcat(ca.vec(G_k), ca.vec(G_i))[index]

    gi = grad_i(W[:, :-1], W[:, 1:], PI)
    grad = knot_weight * grad_k(W, P) + rate_weight * (
        ca.horzcat(gi[:nw, :], ca.MX(nw, 1)) + ca.horzcat(ca.MX(nw, 1), gi[nw:, :])
    )
    grad_f = ca.Function("nlp_grad_f", [w, p], [f, ca.vec(grad)], ["x", "p"], ["f", "grad_f_x"])

    jk_blocks = ca.horzsplit(jac_k(W, P), nw)
    ji = ca.horzsplit(jac_i(W[:, :-1], W[:, 1:], PI), 2 * nw)
    jac_all = ca.vertcat(
        ca.diagcat(*jk_blocks),
        _shift_pair([b[:, :nw] for b in ji], [b[:, nw:] for b in ji], nw),
    )
    jac_g = ca.Function("nlp_jac_g", [w, p], [g, jac_all[index, :]], ["x", "p"], ["g", "jac_g_x"])

    n_all = n_k * n + n_i * (n - 1)
    scatter = sps.csc_matrix(
        (np.ones(len(index)), (np.asarray(index), np.arange(len(index)))), shape=(n_all, len(index))
    )
    lam_all = ca.mtimes(ca.DM(scatter), lam_g)
    lam_kk = ca.reshape(lam_all[: n_k * n], n_k, n)
    lam_ii = ca.reshape(lam_all[n_k * n :], n_i, n - 1)
    hk = ca.horzsplit(hess_k(W, P, lam_f * knot_weight, lam_kk), nw)
    hi = ca.horzsplit(hess_i(W[:, :-1], W[:, 1:], PI, lam_f * rate_weight, lam_ii), 2 * nw)
    diag_i = ca.diagcat(*[b[:nw, :nw] for b in hi], ca.MX(nw, nw)) + ca.diagcat(
        ca.MX(nw, nw), *[b[nw:, nw:] for b in hi]
    )
    upper = ca.diagcat(*[b[:nw, nw:] for b in hi])
    off = ca.vertcat(ca.horzcat(ca.MX((n - 1) * nw, nw), upper), ca.MX(nw, n * nw))
    hess = ca.diagcat(*hk) + diag_i + off + off.T
    hess_lag = ca.Function(
        "nlp_hess_l",
        [w, p, lam_f, lam_g],
        [ca.triu(hess)],
        ["x", "p", "lam_f", "lam_g"],
        ["triu_hess_gamma_x_x"],
    )
    return {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}
