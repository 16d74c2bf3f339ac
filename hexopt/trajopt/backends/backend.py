"""The interface every solver back-end implements (the qpsolvers shape: one adapter a solver)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

from hexopt.trajopt.options import TrajoptOptions


@dataclass(frozen=True)
class Capabilities:
    """What a back-end can use or needs.

    Attributes:
        custom_derivatives: Takes the structured ``grad_f``/``jac_g``/``hess_lag`` of
            :mod:`hexopt.trajopt.derivatives` (else CasADi differentiates the NLP graph).
        iteration_callback: Calls CasADi's ``iteration_callback`` after every iteration (so
            ``on_iteration`` progress and stopping work).
        stagewise_hessian: Needs a Lagrangian Hessian without coupling between knots, so the
            transcription leaves out cost terms that couple neighbouring knots (force rate).
        variable_scaling: Can work on scaled variables (:mod:`hexopt.trajopt.scaling`); a
            back-end given the stage structure cannot (its gap rows must keep an identity
            block on the next knot's state).
        stance_band: Smallest ``stance_position_tolerance`` [m] the back-end needs: > 0 for
            one that cannot take equality rows on a knot's state alone (fatrop); the
            transcription for it uses at least this band.
        min_dynamics_samples: Fewest ``dynamics_samples`` per interval the back-end converges
            with (measured); the transcription for it uses at least this many.

    """

    custom_derivatives: bool
    iteration_callback: bool
    stagewise_hessian: bool
    variable_scaling: bool = False
    stance_band: float = 0.0
    min_dynamics_samples: int = 0

    def adjust(self, options: TrajoptOptions) -> TrajoptOptions:
        """``options`` as the transcription for this back-end needs them.

        At least :attr:`stance_band` and :attr:`min_dynamics_samples`; no structured
        derivatives for a back-end that differentiates the NLP graph itself (so no kernels are
        built or compiled for nothing).
        """
        changes: dict[str, Any] = {}
        if self.stance_band > options.stance_position_tolerance:
            changes["stance_position_tolerance"] = self.stance_band
        if self.min_dynamics_samples > options.dynamics_samples:
            changes["dynamics_samples"] = self.min_dynamics_samples
        if options.structured_derivatives and not self.custom_derivatives:
            changes["structured_derivatives"] = False
        return options.with_(**changes) if changes else options


class Backend(ABC):
    """One NLP solver reached through CasADi ``nlpsol``."""

    #: Name in ``TrajoptOptions.solver``.
    name: str
    #: The CasADi plugin.
    plugin: str
    capabilities: Capabilities

    def capabilities_for(self, options: TrajoptOptions) -> Capabilities:
        """The capabilities with these options (a QP solver may add needs)."""
        return self.capabilities

    def display_name(self, options: TrajoptOptions) -> str:
        """Name in results (e.g. ``sqpmethod/hpipm``)."""
        return self.name

    def available(self, options: TrajoptOptions) -> bool:
        """Whether the CasADi plugins this back-end needs load here."""
        import casadi as ca

        return bool(ca.has_nlpsol(self.plugin))

    @abstractmethod
    def settings(self, nlp: Any, options: TrajoptOptions) -> dict[str, Any]:
        """The plugin options for ``nlp`` (a :class:`~hexopt.trajopt.transcription.WalkingNLP`)."""
