"""``hexopt bench NAME``: run a benchmark script from ``tests/benchmarks/``.

A benchmark is ``tests/benchmarks/bench_<name>.py`` defining ``DESCRIPTION``,
``add_arguments(parser)`` and ``run(args) -> dict``; the result is printed and written to JSON
together with the machine facts (``nproc``, CPU), see :mod:`hexopt.benchmarking`.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType

from hexopt.errors import HexoptError
from hexopt.paths import benchmarks_dir


def _benchmark_files() -> dict[str, Path]:
    try:
        folder = benchmarks_dir()
    except HexoptError:
        return {}
    return {p.stem.removeprefix("bench_"): p for p in sorted(folder.glob("bench_*.py"))}


def _load(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"hexopt_bench_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt bench`` and one sub-command per benchmark script."""
    parser = subparsers.add_parser("bench", help="run a benchmark (tests/benchmarks/bench_*.py)")
    bench_sub = parser.add_subparsers(dest="benchmark", metavar="NAME")
    for name, path in _benchmark_files().items():
        module = _load(name, path)
        sub = bench_sub.add_parser(name, help=getattr(module, "DESCRIPTION", name))
        module.add_arguments(sub)
        sub.add_argument("--json", type=Path, help="also write the result to this JSON file")
        sub.set_defaults(func=_runner(module))
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def _runner(module: ModuleType):  # noqa: ANN202 - closure over the benchmark module
    def run(args: argparse.Namespace) -> int:
        from hexopt.benchmarking import machine_facts
        from hexopt.io.atomic import write_json_atomic

        result = {"machine": machine_facts(), **module.run(args)}
        print(json.dumps(result, indent=2, default=str))
        if args.json:
            write_json_atomic(args.json, result)
        return 0

    return run
