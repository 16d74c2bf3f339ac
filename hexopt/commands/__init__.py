"""Sub-commands of ``hexopt``: one module a command group, each with ``register(subparsers)``.

Modules import their stage lazily inside the command functions, so ``hexopt --help`` stays fast.
"""
