"""The ``hexopt`` command.

Each stage registers its sub-commands from a module of :mod:`hexopt.commands`: a module there
defines ``register(subparsers)``, adding parsers whose ``func(args) -> int`` runs the command.
A command is a thin layer over the library (:mod:`hexopt.api`): it parses options, calls the
library and prints. :class:`~hexopt.errors.HexoptError` becomes one line on stderr and the exit
status :func:`exit_code` gives its type; the statuses are defined in
:mod:`hexopt.commands._exit_codes` and nowhere else.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

import hexopt.commands
from hexopt import __version__
from hexopt.commands._exit_codes import EXIT_BAD_INPUT, EXIT_INTERRUPTED, exit_code
from hexopt.errors import HexoptError

__all__ = ["build_parser", "exit_code", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command."""
    parser = argparse.ArgumentParser(
        prog="hexopt",
        description="Whole-body reference trajectories for legged robots on rough terrain.",
    )
    parser.add_argument("--version", action="version", version=f"hexopt {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_info in sorted(pkgutil.iter_modules(hexopt.commands.__path__), key=lambda m: m.name):
        if module_info.name.startswith("_"):
            continue
        module = importlib.import_module(f"hexopt.commands.{module_info.name}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hexopt`` command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return int(args.func(args) or 0)
    except HexoptError as error:
        print(f"hexopt: error: {error.message}", file=sys.stderr)
        if error.hint:
            print(f"hexopt: hint: {error.hint}", file=sys.stderr)
        return exit_code(error)
    except KeyboardInterrupt:
        print("hexopt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
