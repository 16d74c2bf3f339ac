"""Report the NLP solver's iterations as they happen (CasADi ``iteration_callback``).

:func:`iteration_callback` wraps a plain ``on_iteration(k)`` function into the
:class:`casadi.Callback` that ``nlpsol`` calls after every iteration of IPOPT (and sqpmethod),
so that a progress bar can count iterations instead of showing only the elapsed time. It also
stops the solver after the iteration in which Ctrl-C was pressed (see :mod:`hexopt.interrupt`),
or after one where ``stop(k)`` says so (the Gauss–Newton restart rule of
:mod:`hexopt.trajopt.hessian_switch`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import casadi as ca

from hexopt.interrupt import interrupt_requested


class _IterationCallback(ca.Callback):
    """A CasADi callback that ignores the iterate and counts calls."""

    def __init__(
        self,
        nx: int,
        ng: int,
        on_iteration: Callable[[int], None],
        stop: Callable[[int], bool] | None = None,
    ) -> None:
        ca.Callback.__init__(self)
        self._sizes = {"x": nx, "lam_x": nx, "g": ng, "lam_g": ng, "f": 1}
        self._on_iteration = on_iteration
        self._stop = stop
        self.calls = 0
        self.construct("hexopt_iterations", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        size = self._sizes.get(ca.nlpsol_out(i), 0)
        return ca.Sparsity.dense(size, 1) if size else ca.Sparsity(0, 0)

    def eval(self, arg: Sequence[ca.DM]) -> list:
        k = self.calls  # the first call is iteration 0, the initial point
        self._on_iteration(k)
        self.calls += 1
        asked = self._stop is not None and self._stop(k)
        return [1 if interrupt_requested() or asked else 0]  # non-zero: the solver stops


def iteration_callback(
    nx: int,
    ng: int,
    on_iteration: Callable[[int], None],
    stop: Callable[[int], bool] | None = None,
) -> ca.Callback:
    """A callback for ``nlpsol``'s ``iteration_callback`` option that calls ``on_iteration(k)``.

    Args:
        nx: Number of decision variables of the NLP.
        ng: Number of constraint rows.
        on_iteration: Called with the iteration number: 0 at the initial point, then 1, 2, ...
            up to the solver's final iteration count.
        stop: Called after ``on_iteration`` with the iteration number; True stops the solver
            (status ``User_Requested_Stop``).

    """
    return _IterationCallback(nx, ng, on_iteration, stop)
