"""Thread count of the BLAS under CasADi's solvers (the OpenBLAS bundled with the casadi wheel).

MUMPS (IPOPT's linear solver) calls this OpenBLAS for its dense frontal matrices. The walking
NLP's fronts are small (one knot's variables and rows, a few hundred), so OpenBLAS's worker
threads gain no wall time and, idle, spin in ``sched_yield``: with one thread a solve takes half
the process CPU for the same wall time, which matters on a machine whose cores are shared (CI
runs two solves at once; ``hexopt bench trajopt`` measures it). The count is set through
OpenBLAS's ``openblas_set_num_threads`` on the copy MUMPS links; it is a property of the
process.
"""

from __future__ import annotations

import ctypes
from functools import cache
from pathlib import Path


@cache
def _openblas() -> tuple[ctypes.CDLL, int] | None:
    """CasADi's OpenBLAS and its thread count before hexopt changed it (None: not found)."""
    import casadi as ca

    folder = Path(ca.__file__).parent
    # The wheel ships three copies (not links): ``.so``, ``.so.0`` and ``.so.0.3``. MUMPS and
    # IPOPT link the soname ``.so.0``; setting the threads of another copy changes nothing.
    for path in sorted(folder.glob("libcasadi-tp-openblas*"), key=lambda p: p.suffix != ".0"):
        try:
            lib = ctypes.CDLL(str(path))
            return lib, int(lib.openblas_get_num_threads())
        except (OSError, AttributeError):
            continue
    return None


def set_solver_blas_threads(threads: int) -> bool:
    """Use ``threads`` BLAS threads in CasADi's solvers (0: OpenBLAS's own default).

    Returns:
        Whether CasADi's OpenBLAS was found (elsewhere, e.g. a casadi built against another
        BLAS, nothing is changed).
    """
    found = _openblas()
    if found is None:
        return False
    lib, default = found
    lib.openblas_set_num_threads(ctypes.c_int(threads if threads > 0 else default))
    return True


def solver_blas_threads() -> int | None:
    """The thread count CasADi's OpenBLAS uses now (None: not found)."""
    found = _openblas()
    return None if found is None else int(found[0].openblas_get_num_threads())
