"""Thread count of the BLAS under CasADi's solvers (the OpenBLAS bundled with the casadi wheel).

MUMPS (IPOPT's linear solver) calls this OpenBLAS for its dense frontal matrices. The walking
NLP's fronts are small (one knot's variables and rows, about 100), so OpenBLAS's worker threads
mostly wait: with one thread a solve takes less process CPU for the same wall time, which
matters on a machine whose cores are shared (``hexopt bench trajopt`` measures it). The count is
set through OpenBLAS's ``openblas_set_num_threads``; it is a property of the process.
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
    for path in sorted(folder.glob("libcasadi-tp-openblas*")):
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
