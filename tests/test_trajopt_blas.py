import subprocess
import sys

import pytest

from hexopt.trajopt.blas import set_solver_blas_threads, solver_blas_threads


@pytest.fixture
def restore_threads():
    """Put CasADi's OpenBLAS back to its own thread count after the test."""
    yield
    set_solver_blas_threads(0)


def test_thread_count_reaches_casadis_openblas_and_zero_restores_its_default(restore_threads):
    """The count set is the count CasADi's bundled OpenBLAS reports; 0 restores OpenBLAS's own
    count (the same one however often the count was changed in between)."""
    if solver_blas_threads() is None:
        pytest.skip("this casadi has no bundled OpenBLAS")
    set_solver_blas_threads(0)
    default = solver_blas_threads()
    assert default is not None and default >= 1
    assert set_solver_blas_threads(1)
    assert solver_blas_threads() == 1
    set_solver_blas_threads(0)
    assert solver_blas_threads() == default


def test_thread_count_reaches_the_openblas_that_ipopts_mumps_links():
    """The threads are set on the OpenBLAS copy MUMPS runs on: the wheel ships three identical
    copies under different names, and setting another one's count changed nothing (its worker
    thread then spun for a whole core through every solve). Checked in a fresh process: once
    an IPOPT solver exists and the count is set, one CasADi OpenBLAS file is mapped, not two."""
    script = (
        "import casadi as ca\n"
        "from hexopt.trajopt.blas import set_solver_blas_threads\n"
        "x = ca.SX.sym('x')\n"
        "ca.nlpsol('s', 'ipopt', {'x': x, 'f': x * x}, {'print_time': False,"
        " 'ipopt': {'print_level': 0, 'sb': 'yes'}})\n"
        "if not set_solver_blas_threads(1):\n"
        "    print('NO-OPENBLAS')\n"
        "maps = {line.split()[-1] for line in open('/proc/self/maps') if 'tp-openblas' in line}\n"
        "print(len(maps), *sorted(maps))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.split()
    if out[0] == "NO-OPENBLAS":
        pytest.skip("this casadi has no bundled OpenBLAS")
    assert out[0] == "1", out
