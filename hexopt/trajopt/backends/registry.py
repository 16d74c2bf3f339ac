"""The back-ends by name."""

from __future__ import annotations

from hexopt.trajopt.backends.backend import Backend
from hexopt.trajopt.backends.fatrop_ import FatropBackend
from hexopt.trajopt.backends.ipopt_ import IpoptBackend
from hexopt.trajopt.backends.sqpmethod_ import SqpmethodBackend
from hexopt.trajopt.options import TrajoptOptions

BACKENDS: dict[str, Backend] = {b.name: b for b in (IpoptBackend(), FatropBackend(),
                                                    SqpmethodBackend())}  # fmt: skip


def backend_for(options: TrajoptOptions) -> Backend:
    """The back-end ``options.solver`` names (validated by :class:`TrajoptOptions`)."""
    return BACKENDS[options.solver]
