"""Peers outside CasADi on the same whole-body problem: Crocoddyl Box-FDDP, mim-solvers CSQP.

Only :mod:`hexopt.comparison.peers.solve`'s names table is importable without Crocoddyl; the
other modules need the peers environment (:mod:`hexopt.comparison.peer_environment`).
"""
