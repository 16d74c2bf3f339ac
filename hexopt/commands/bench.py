"""``hexopt bench NAME``: run a benchmark script from ``tests/benchmarks/``.

A benchmark is ``tests/benchmarks/bench_<name>.py`` defining ``DESCRIPTION``,
``add_arguments(parser)`` and ``run(args) -> dict``; the result is printed and written to JSON
together with the machine facts (``nproc``, CPU), see :mod:`hexopt.benchmarking`.
"""

from __future__ import annotations

import argparse
import ast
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


def description(path: Path) -> str:
    """A benchmark's ``DESCRIPTION``, read from its source without running it."""
    for node in ast.parse(path.read_text()).body:
        if (
            isinstance(node, ast.Assign)
            and any(isinstance(t, ast.Name) and t.id == "DESCRIPTION" for t in node.targets)
            and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str)
        ):
            return node.value.value
    return path.stem.removeprefix("bench_")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt bench NAME [OPTIONS]``.

    Building the command line imports no benchmark (they import Pinocchio, CasADi, MuJoCo):
    the list comes from the file names and each ``DESCRIPTION`` is read from the source; the
    chosen benchmark is loaded, and its options parsed, only when it runs.
    """
    files = _benchmark_files()
    listing = "\n".join(f"  {name:<10} {description(path)}" for name, path in files.items())
    parser = subparsers.add_parser(
        "bench",
        help="run a benchmark (tests/benchmarks/bench_*.py)",
        description=f"Run a benchmark; NAME is one of:\n{listing}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("benchmark", nargs="?", choices=sorted(files), metavar="NAME")
    parser.add_argument("options", nargs=argparse.REMAINDER, help="the benchmark's options")
    parser.set_defaults(func=lambda args: _run(parser, files, args))


def _run(parser: argparse.ArgumentParser, files: dict[str, Path], args: argparse.Namespace) -> int:
    """Load the chosen benchmark, parse its options, run it."""
    if args.benchmark is None:
        parser.print_help()
        return 2
    module = _load(args.benchmark, files[args.benchmark])
    sub = argparse.ArgumentParser(
        prog=f"hexopt bench {args.benchmark}", description=getattr(module, "DESCRIPTION", None)
    )
    module.add_arguments(sub)
    sub.add_argument("--json", type=Path, help="also write the result to this JSON file")
    return _runner(module)(sub.parse_args(args.options))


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
