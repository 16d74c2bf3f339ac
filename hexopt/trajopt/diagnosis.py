r"""Which limits make a failed NLP infeasible: an elastic (L1-relaxed) re-solve.

When the solver fails, the violations at its last iterate say little: mid-way, any block may be
the worst. The elastic problem keeps the physics hard (dynamics, integration, stance contact)
and lets every *limit* row ``lo ≤ g ≤ up`` give way by a slack ``s ≥ 0`` paid for in the cost;
which rows are limits, and their σ, is each constraint class's ``relaxation``
(:mod:`hexopt.trajopt.formulation`, carried by every :class:`~hexopt.trajopt.constraints.RowInfo`):

.. math:: \min\ J(w) + \rho \sum_j s_j / \sigma_j \quad
    \text{s.t. physics}(w) = 0,\ \ lo_j - s_j \le g_j(w) \le up_j + s_j

(``σ_j`` the row's ``relaxation``, a typical size of a meaningful relaxation). The
exact-penalty property makes the slacks zero when the limits can be met; the rows whose slack
stays positive are the limits the plan cannot meet, reported by name, knot and time with the
amount they must give.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hexopt.trajopt.constraints import RowInfo, Violation, summarise
from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.solvers import make_solver, run_solver
from hexopt.trajopt.transcription import WalkingNLP

PENALTY = 10.0
SLACK_THRESHOLD = 1e-5  # relaxations below this (in σ units) count as zero


@dataclass(frozen=True)
class Diagnosis:
    """Outcome of the elastic re-solve.

    Attributes:
        status: Status of the elastic solve.
        relaxed: Limits that had to give way (worst per block and knot first); empty when the
            limits can all be met (then the original failure is numerical, not infeasibility).
        iterations: Iterations of the elastic solve.
        solve_time: Its wall time [s].

    """

    status: str
    relaxed: tuple[Violation, ...]
    iterations: int
    solve_time: float

    @property
    def infeasible(self) -> bool:
        """Whether some limit cannot be met."""
        return bool(self.relaxed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "status": self.status,
            "infeasible": self.infeasible,
            "iterations": self.iterations,
            "solve_time": self.solve_time,
            "relaxed": [v.to_dict() for v in self.relaxed],
        }


def _sides(
    lower: np.ndarray, upper: np.ndarray, rows: list[RowInfo]
) -> tuple[list[int], list[int], list[tuple[RowInfo, float]]]:
    """Find the indices of the elastic rows' finite lower and upper sides, and their infos."""
    lo_idx, up_idx, lo_info, up_info = [], [], [], []
    for j, info in enumerate(rows):
        sigma = info.relaxation
        if sigma is None or lower[j] == upper[j]:
            continue
        if np.isfinite(lower[j]):
            lo_idx.append(j)
            lo_info.append((info, sigma))
        if np.isfinite(upper[j]):
            up_idx.append(j)
            up_info.append((info, sigma))
    return lo_idx, up_idx, lo_info + up_info


def _elastic_rows(
    values: Any, lower: np.ndarray, upper: np.ndarray, rows: list[RowInfo], name: str
) -> tuple[Any, Any, np.ndarray, np.ndarray, list[tuple[RowInfo, float]]]:
    lo_idx, up_idx, infos = _sides(lower, upper, rows)
    s_lo, s_up = ca.MX.sym(f"{name}_lo", len(lo_idx)), ca.MX.sym(f"{name}_up", len(up_idx))
    exprs = ca.vertcat(values[lo_idx] + s_lo, values[up_idx] - s_up)
    lo = np.r_[lower[lo_idx], np.full(len(up_idx), -np.inf)]
    up = np.r_[np.full(len(lo_idx), np.inf), upper[up_idx]]
    return exprs, ca.vertcat(s_lo, s_up), lo, up, infos


def diagnose(nlp: WalkingNLP, options: TrajoptOptions, w_start: np.ndarray) -> Diagnosis:
    """Re-solve ``nlp`` with its limits made elastic, from ``w_start``; name what must give."""
    w, g = nlp.nlp["x"], nlp.nlp["g"]
    hard = [j for j, r in enumerate(nlp.rows) if r.relaxation is None]
    g_ex, g_s, g_lo, g_up, g_info = _elastic_rows(g, nlp.lbg, nlp.ubg, nlp.rows, "sg")
    v_ex, v_s, v_lo, v_up, v_info = _elastic_rows(w, nlp.lbw, nlp.ubw, nlp.var_rows, "sw")
    relaxed_vars = {j for j, r in enumerate(nlp.var_rows) if r.relaxation is not None}
    lbw = np.array([-np.inf if j in relaxed_vars else b for j, b in enumerate(nlp.lbw)])
    ubw = np.array([np.inf if j in relaxed_vars else b for j, b in enumerate(nlp.ubw)])
    slacks = ca.vertcat(g_s, v_s)
    infos = g_info + v_info
    sigma = np.array([s for _, s in infos])
    cost = nlp.nlp["f"] + PENALTY * ca.dot(ca.DM(1.0 / sigma), slacks)
    elastic = WalkingNLP(
        nlp={"x": ca.vertcat(w, slacks), "f": cost, "g": ca.vertcat(g[hard], g_ex, v_ex)},
        w0=np.r_[w_start, np.zeros(slacks.shape[0])],
        lbw=np.r_[lbw, np.zeros(slacks.shape[0])],
        ubw=np.r_[ubw, np.full(slacks.shape[0], np.inf)],
        lbg=np.r_[nlp.lbg[hard], g_lo, v_lo],
        ubg=np.r_[nlp.ubg[hard], g_up, v_up],
        rows=[nlp.rows[j] for j in hard] + [i for i, _ in infos],
        var_rows=[],
        outputs=nlp.outputs,
        q_ref=nlp.q_ref,
        cost_names=nlp.cost_names,
        stage_size=nlp.stage_size,
    )
    settings = options.with_(solver="ipopt", max_iter=max(options.max_iter, 500))
    solver, setup = make_solver(elastic, settings)
    out = run_solver(solver, elastic, settings, setup)
    values = out.w[w.shape[0] :]
    found = []
    for (info, sig), s in zip(infos, values):
        if np.isfinite(s) and s / sig > SLACK_THRESHOLD:
            found.append(Violation(info.block, info.knot, info.time, info.detail, float(s),
                                   info.unit, float(s / sig)))  # fmt: skip
    found.sort(key=lambda v: -v.relative)
    return Diagnosis(out.status, tuple(summarise(found)), out.iterations, out.solve_time)
