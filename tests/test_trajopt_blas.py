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
