"""Solver configurations of a comparison: a name, a back-end and its settings.

A configuration is either a CasADi back-end of :mod:`hexopt.trajopt` (overrides applied to the
problem's own ``[trajopt]`` options) or a peer outside CasADi
(:mod:`hexopt.comparison.peers`). A configuration known not to converge on the shipped
problems carries a CPU-time limit of its own for the solve (:attr:`cpu_limit_s`), so a sweep
records the status it reaches without spending the full budget on it; fatrop, which converges
but has no iteration callback, carries one set well above its measured solve times, so that
only a hang stops it. The measurements are in ``docs/solver-comparison.md``. Configurations
that this installation cannot run are kept and say why (:attr:`SolverConfiguration.unavailable`):
a sweep records them as runs with status ``unavailable``, never drops them silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hexopt.errors import ConfigError

KINDS = ("casadi", "peer")


@dataclass(frozen=True)
class SolverConfiguration:
    """One solver configuration.

    Attributes:
        name: Name used on the command line and in the results (``ipopt-amd``, ...).
        kind: ``"casadi"`` (a :class:`hexopt.trajopt.TrajoptOptions` back-end) or ``"peer"``.
        overrides: :class:`TrajoptOptions` fields set on top of the problem's (a peer reads
            ``max_iter`` and the limits); a ``peer`` also names its solver: ``{"peer": name}``
            (a key of :data:`hexopt.comparison.peers.solve.PEER_SOLVERS`).
        description: One line for the summary.
        unavailable: Why this installation cannot run it (empty when it can).
        cpu_limit_s: CPU-time limit of this configuration's solve [s] (from the moment the
            solver is set up), for configurations known not to converge or, above their
            measured solve times, as a backstop; ``None``: only the sweep's limit on the whole
            run.
    """

    name: str
    kind: str
    overrides: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    unavailable: str = ""
    cpu_limit_s: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError("kind", self.kind, f"must be one of {', '.join(KINDS)}")
        if not self.name or "," in self.name:
            raise ConfigError("name", self.name, "must be a non-empty name without commas")
        if self.kind == "peer" and "peer" not in self.overrides:
            raise ConfigError("overrides", self.overrides, "a peer configuration names its peer")
        if self.cpu_limit_s is not None and not self.cpu_limit_s > 0:
            raise ConfigError("cpu_limit_s", self.cpu_limit_s, "must be a positive time [s]")

    def trajopt_options(self, base: Any) -> Any:
        """The problem's options ``base`` with this configuration's overrides.

        The elastic diagnosis of failed solves is switched off: it is not part of the solve
        being compared and can take longer than it.
        """
        from dataclasses import replace

        overrides = {k: v for k, v in self.overrides.items() if k != "peer"}
        return replace(base, **overrides, diagnose=False)


def _casadi(
    name: str, description: str, cpu_limit_s: float | None = None, **overrides: Any
) -> SolverConfiguration:
    return SolverConfiguration(name, "casadi", overrides, description, cpu_limit_s=cpu_limit_s)


def _hpipm() -> SolverConfiguration:
    from hexopt.trajopt.options import QP_SOLVERS

    reason = ""
    if "hpipm" not in QP_SOLVERS:
        reason = (
            "hexopt.trajopt's sqpmethod adapter accepts qp_solver "
            f"{' / '.join(QP_SOLVERS)} only (CasADi's hpipm plugin loads, but no hexopt "
            "adapter passes it the stage structure)"
        )
    overrides = {"solver": "sqpmethod", "qp_solver": "hpipm"} if not reason else {}
    # capped like the other SQP runs: from the initial guess HPIPM does not solve its QPs (see
    # hexopt.trajopt.backends.sqpmethod_); on `flat` 7 SQP iterations in 60 s of solve CPU
    return SolverConfiguration(
        "sqpmethod-hpipm", "casadi", overrides, "SQP, HPIPM QPs (structure-exploiting IPM)",
        reason, cpu_limit_s=30.0,
    )  # fmt: skip


def all_configurations() -> dict[str, SolverConfiguration]:
    """Every configuration hexopt knows, by name (the MUMPS orderings of IPOPT included)."""
    from hexopt.comparison.peers.solve import PEER_SOLVERS  # no Crocoddyl import

    found = [
        _casadi("ipopt-amd", "IPOPT + MUMPS, AMD ordering, Gauss-Newton then exact Hessian "
                "(hexopt's default)"),
        _casadi("ipopt-exact", "IPOPT + MUMPS (AMD), exact Hessian from the first iteration",
                hessian="exact"),
        _casadi("ipopt-auto", "IPOPT + MUMPS, ordering chosen by MUMPS",
                linear_solver_ordering="auto"),
        _casadi("ipopt-qamd", "IPOPT + MUMPS, QAMD ordering", linear_solver_ordering="qamd"),
        _casadi("ipopt-amf", "IPOPT + MUMPS, AMF ordering", linear_solver_ordering="amf"),
        _casadi("ipopt-pord", "IPOPT + MUMPS, PORD ordering", linear_solver_ordering="pord"),
        _casadi("ipopt-gauss-newton", "IPOPT + MUMPS (AMD), Gauss-Newton Hessian of the costs",
                hessian="gauss_newton"),
        # 300 iterations (its limit) without converging on a 15 cm walk (measured before
        # variable scaling and compiled kernels; not re-measured since): capped
        _casadi("ipopt-lbfgs", "IPOPT + MUMPS (AMD), limited-memory (L-BFGS) Hessian",
                hessian="limited_memory", cpu_limit_s=30.0),
        # converges and verifies (stance band, two dynamics samples) on 12 of the 13 shipped
        # problems, in 46-154 s of solve CPU (62-232 iterations); it reports no
        # iterations, so this cap, about 3 times the longest solve, is what stops a hang
        _casadi("fatrop", "fatrop (structure-exploiting interior point)", solver="fatrop",
                cpu_limit_s=450.0),
        # not one SQP iteration done in 60 s of solve CPU on `flat` (dense active set): capped
        _casadi("sqpmethod-qpoases", "SQP, qpOASES QPs (active set)", solver="sqpmethod",
                qp_solver="qpoases", cpu_limit_s=15.0),
        # the first QP not solved in 60 s of solve CPU on `flat` (OSQP's inexact QPs keep SQP
        # from converging where it gets that far, see hexopt.trajopt.backends.sqpmethod_): capped
        _casadi("sqpmethod-osqp", "SQP, OSQP QPs (ADMM)", solver="sqpmethod", qp_solver="osqp",
                cpu_limit_s=30.0),
        _hpipm(),
    ]  # fmt: skip
    descriptions = {
        "crocoddyl-boxfddp": "Crocoddyl Box-FDDP, limits as barrier costs (outside CasADi)",
        "mim-csqp": "mim-solvers CSQP, limits as constraints (outside CasADi)",
    }
    # CSQP: an SQP iteration costs ~2 s of CPU on a 15 cm walk (1000 ADMM iterations per QP)
    limits = {"mim-csqp": 45.0}
    for peer in PEER_SOLVERS:
        found.append(
            SolverConfiguration(peer, "peer", {"peer": peer}, descriptions[peer],
                                cpu_limit_s=limits.get(peer))
        )  # fmt: skip
    return {c.name: c for c in found}


#: The configurations a sweep runs when ``--solvers`` is not given.
DEFAULT_CONFIGURATIONS = (
    "ipopt-amd",
    "ipopt-auto",
    "ipopt-gauss-newton",
    "fatrop",
    "sqpmethod-qpoases",
    "sqpmethod-hpipm",
    "crocoddyl-boxfddp",
    "mim-csqp",
)


def select_configurations(names: str | None) -> tuple[SolverConfiguration, ...]:
    """The configurations named in a comma-separated list (default :data:`DEFAULT_CONFIGURATIONS`).

    Raises:
        ConfigError: an unknown name (the message lists the known ones).
    """
    known = all_configurations()
    wanted = [n.strip() for n in names.split(",") if n.strip()] if names else []
    wanted = wanted or list(DEFAULT_CONFIGURATIONS)
    unknown = [n for n in wanted if n not in known]
    if unknown:
        raise ConfigError(
            "--solvers", ",".join(unknown), "unknown solver configuration",
            hint=f"known: {', '.join(known)}",
        )  # fmt: skip
    return tuple(known[n] for n in dict.fromkeys(wanted))
