"""NLP solver back-ends: one module per solver, each declaring what it can do.

A back-end (:class:`~hexopt.trajopt.backends.backend.Backend`) turns the transcribed NLP and the
options into a CasADi ``nlpsol`` plugin and its settings, and declares its capabilities
(custom derivatives, an iteration callback, whether its Hessian must be stage-wise). The
transcription knows no solver; :func:`backend_for` picks the module named by
``TrajoptOptions.solver``.
"""

from hexopt.trajopt.backends.backend import Backend, Capabilities
from hexopt.trajopt.backends.registry import BACKENDS, backend_for

__all__ = ["BACKENDS", "Backend", "Capabilities", "backend_for"]
