"""Solver configurations of a comparison: a name, a back-end and its settings.

A configuration is either a CasADi back-end of :mod:`hexopt.trajopt` (overrides applied to the
problem's own ``[trajopt]`` options) or a peer outside CasADi
(:mod:`hexopt.comparison.peers`). Configurations that this installation cannot run are kept
and say why (:attr:`SolverConfiguration.unavailable`): a sweep records them as runs with
status ``unavailable``, never drops them silently.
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
        overrides: For ``casadi``: :class:`TrajoptOptions` fields set on top of the problem's.
            For ``peer``: ``{"peer": name}`` (a key of
            :data:`hexopt.comparison.peers.solve.PEER_SOLVERS`).
        description: One line for the summary.
        unavailable: Why this installation cannot run it (empty when it can).
    """

    name: str
    kind: str
    overrides: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    unavailable: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError("kind", self.kind, f"must be one of {', '.join(KINDS)}")
        if not self.name or "," in self.name:
            raise ConfigError("name", self.name, "must be a non-empty name without commas")
        if self.kind == "peer" and "peer" not in self.overrides:
            raise ConfigError("overrides", self.overrides, "a peer configuration names its peer")

    def trajopt_options(self, base: Any) -> Any:
        """The problem's options ``base`` with this configuration's overrides.

        The elastic diagnosis of failed solves is switched off: it is not part of the solve
        being compared and can take longer than it.
        """
        from dataclasses import replace

        if self.kind != "casadi":
            return replace(base, diagnose=False)
        return replace(base, **self.overrides, diagnose=False)


def _casadi(name: str, description: str, **overrides: Any) -> SolverConfiguration:
    return SolverConfiguration(name, "casadi", overrides, description)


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
    return SolverConfiguration(
        "sqpmethod-hpipm", "casadi", overrides, "SQP, HPIPM QPs (structure-exploiting IPM)", reason
    )


def all_configurations() -> dict[str, SolverConfiguration]:
    """Every configuration hexopt knows, by name (the MUMPS orderings of IPOPT included)."""
    from hexopt.comparison.peers.solve import PEER_SOLVERS  # no Crocoddyl import

    found = [
        _casadi("ipopt-amd", "IPOPT + MUMPS, AMD ordering (hexopt's default)"),
        _casadi("ipopt-auto", "IPOPT + MUMPS, ordering chosen by MUMPS",
                linear_solver_ordering="auto"),
        _casadi("ipopt-qamd", "IPOPT + MUMPS, QAMD ordering", linear_solver_ordering="qamd"),
        _casadi("ipopt-amf", "IPOPT + MUMPS, AMF ordering", linear_solver_ordering="amf"),
        _casadi("ipopt-pord", "IPOPT + MUMPS, PORD ordering", linear_solver_ordering="pord"),
        _casadi("fatrop", "fatrop (structure-exploiting interior point)", solver="fatrop"),
        _casadi("sqpmethod-qpoases", "SQP, qpOASES QPs (active set)", solver="sqpmethod",
                qp_solver="qpoases"),
        _casadi("sqpmethod-osqp", "SQP, OSQP QPs (ADMM)", solver="sqpmethod", qp_solver="osqp"),
        _hpipm(),
    ]  # fmt: skip
    descriptions = {
        "crocoddyl-boxfddp": "Crocoddyl Box-FDDP, limits as barrier costs (outside CasADi)",
        "mim-csqp": "mim-solvers CSQP, limits as constraints (outside CasADi)",
    }
    for peer in PEER_SOLVERS:
        found.append(SolverConfiguration(peer, "peer", {"peer": peer}, descriptions[peer]))
    return {c.name: c for c in found}


#: The configurations a sweep runs when ``--solvers`` is not given.
DEFAULT_CONFIGURATIONS = (
    "ipopt-amd",
    "ipopt-auto",
    "fatrop",
    "sqpmethod-qpoases",
    "sqpmethod-osqp",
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
