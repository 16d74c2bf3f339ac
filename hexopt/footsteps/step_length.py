r"""Step lengths: the nominal stride, each leg's reach-derived longest step, the stretch levels.

The search walks at the **nominal stride** :math:`s_0` (``planner.stride``, default
:meth:`LegGeometry.default_stride`: short, even steps the trajectory optimiser tracks easily)
and stretches only where it must.

* **Per leg.** Each leg's **longest step** :math:`s^{\max}_l` comes from its own IK-derived
  reachable region: 80 % of the region's length along x at the nominal foot height, capped by
  ``planner.max_stride`` when set. A swing leg may pick any reachable candidate within
  :math:`s^{\max}_l` of its old foot, and each step longer than nominal costs

  .. math:: w_{stretch} \, \max(0, |p^{new}_l - p^{old}_l| - s_0) / s_0,

  so a leg takes a long step only where no foothold as good lies within the nominal stride
  (a gap, a missing stone) and the other legs keep their nominal steps.
* **Per phase.** The body advances at most :math:`d = s / n_{phases}` per phase at stride
  level :math:`s`; the levels run from :math:`s_0` to :math:`\max_l s^{\max}_l` in
  ``planner.stretch_levels`` even steps. A layer of the search is expanded at the nominal
  level first and at the next level (with the lattice's detour turns) only when no child
  gets closer to the goal than the beam's best, so the body hurries only where it must
  (e.g. while the legs straddle a trench) and returns to nominal after. An advance beyond
  :math:`d_0 = s_0 / n_{phases}` costs :math:`w_{stretch} \max(0, a - d_0) / d_0`, more
  than the phase it saves while ``w_stretch > w_phase``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError

#: Fraction of a leg's reachable length along x it may step in one swing.
REACH_FRACTION = 0.8


@dataclass(frozen=True, eq=False)
class StepLengths:
    """The step lengths one search uses [m].

    Attributes:
        nominal: The stride the search walks at where it can.
        longest: ``[n_legs]`` each leg's longest step (≥ ``nominal``).
        levels: Strides tried in turn, ``nominal`` first, up to ``longest.max()``.
        n_phases: Phases per gait cycle (the body advances up to ``stride / n_phases`` per
            phase).

    """

    nominal: float
    longest: NDArray[np.float64]
    levels: tuple[float, ...]
    n_phases: int

    def __post_init__(self) -> None:
        if not self.nominal > 0:
            raise ConfigError("stride", self.nominal, "must be > 0 [m]")
        if self.n_phases < 1:
            raise ConfigError("n_phases", self.n_phases, "must be >= 1")
        if not self.levels or self.levels[0] != self.nominal:
            raise ConfigError("levels", self.levels, "must start at the nominal stride")

    @staticmethod
    def build(
        nominal: float,
        reach_lengths: NDArray[np.float64],
        n_phases: int,
        max_stride: float | None = None,
        stretch_levels: int = 3,
    ) -> StepLengths:
        """Step lengths from the legs' reachable lengths along x [m].

        Args:
            nominal: Nominal stride [m].
            reach_lengths: ``[n_legs]`` length [m] of each leg's reachable region along x at
                the nominal foot height (:meth:`LegGeometry.reach_lengths`).
            n_phases: Phases per gait cycle.
            max_stride: Cap [m] on every leg's longest step; None: reach only.
            stretch_levels: Levels above nominal (0: never stretch).

        """
        longest = REACH_FRACTION * np.asarray(reach_lengths, dtype=float)
        if max_stride is not None:
            longest = np.minimum(longest, max_stride)
        longest = np.maximum(np.nan_to_num(longest, nan=nominal), nominal)
        top = float(longest.max())
        if stretch_levels < 1 or top <= nominal * (1 + 1e-6):
            levels: tuple[float, ...] = (nominal,)
        else:
            grid = np.linspace(nominal, top, stretch_levels + 1)
            levels = (nominal, *(float(s) for s in grid[1:]))
        return StepLengths(float(nominal), longest, levels, int(n_phases))

    @property
    def advance(self) -> float:
        """Nominal body advance per phase [m]."""
        return self.nominal / self.n_phases

    @property
    def longest_step(self) -> float:
        """Longest step of any leg [m]."""
        return float(self.longest.max())

    def step_cost(self, step: NDArray[np.float64]) -> NDArray[np.float64]:
        """Stretch cost (without the weight) of horizontal steps ``step`` [m]."""
        return np.maximum(0.0, step - self.nominal) / self.nominal

    def advance_cost(self, advance: NDArray[np.float64]) -> NDArray[np.float64]:
        """Stretch cost (without the weight) of body advances ``advance`` [m] in one phase."""
        return np.maximum(0.0, advance - self.advance) / self.advance
