"""Tests of hexopt.trajopt.solvers: which NLP graph each back-end is given."""

from types import SimpleNamespace

from hexopt.trajopt.options import TrajoptOptions
from hexopt.trajopt.solvers import expands_graph

DERIVATIVES = {"grad_f": object(), "jac_g": object(), "hess_lag": object()}


def test_graph_is_expanded_only_for_back_ends_that_differentiate_it():
    """IPOPT given the structured derivatives gets the unexpanded graph; CasADi's AD gets SX."""
    structured = SimpleNamespace(derivatives=DERIVATIVES)
    plain = SimpleNamespace(derivatives=None)
    assert not expands_graph(structured, TrajoptOptions(solver="ipopt"))
    assert expands_graph(plain, TrajoptOptions(solver="ipopt", structured_derivatives=False))
    for name in ("fatrop", "sqpmethod"):
        assert expands_graph(structured, TrajoptOptions(solver=name)), name
        assert not expands_graph(structured, TrajoptOptions(solver=name, expand=False)), name
