"""Compiled CasADi kernels, cached on disk: C code generation, gcc, and a safe shared cache.

One entry per kernel function: ``<name>-<key>.so`` with ``<key>`` a hash of the function's
serialised expression (so of the robot, the options and the derivative it computes), the
compiler command and the CasADi version. Nothing about the terrain enters a kernel (it is data,
see :mod:`hexopt.trajopt.ground`), so one entry serves every map.

Safe under concurrent runs: an entry is built under an exclusive lock (``fcntl.flock`` on
``<entry>.lock``) into a temporary file in the cache folder, then renamed into place
(``os.replace``, atomic); its SHA-256 is written beside it (``<entry>.sha256``, also renamed
into place) last. An entry is used only if its digest matches; a missing digest (a build that
was killed), a truncated or otherwise corrupt library is rebuilt. A loaded kernel is also
checked against its SX original at one input before use.

Where: ``$HEXOPT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/hexopt`` (``~/.cache/hexopt``), in
``kernels/``. The compiler is ``$CC`` (default ``gcc``).
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import os
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from hexopt.errors import HexoptError

#: ``-O1``: measured on the knot Hessian (6.5 MB of C): -O0 34 s to compile, 3x slower kernel;
#: -O1 62 s; -O2 over 11 min (stopped). See :mod:`tests.benchmarks.bench_trajopt`.
OPTIMISATION_FLAG = "-O1"
CHECK_TOLERANCE = 1e-8


class KernelBuildError(HexoptError):
    """A kernel could not be compiled or loaded (no compiler, compiler error, bad library)."""


def cache_dir() -> Path:
    """The kernel cache folder (created on demand)."""
    root = os.environ.get("HEXOPT_CACHE_DIR")
    if root:
        base = Path(root)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "hexopt"
    return base / "kernels"


def compiler() -> str:
    """The C compiler command (``$CC`` or ``gcc``)."""
    return os.environ.get("CC", "gcc")


@functools.lru_cache(maxsize=4)
def _compiler_version(command: str) -> str:
    try:
        out = subprocess.run([command, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as error:
        raise KernelBuildError(
            f"no C compiler: {command!r} cannot be run ({error})",
            hint='install gcc (or set $CC), or use [trajopt] kernels = "sx"',
        ) from error
    return out.stdout.splitlines()[0] if out.stdout else command


def _compiler_id() -> str:
    return _compiler_version(compiler())


@dataclass(frozen=True)
class CacheEntry:
    """Where one kernel lives in the cache."""

    name: str
    key: str
    folder: Path

    @property
    def library(self) -> Path:
        """The shared library."""
        return self.folder / f"{self.name}-{self.key}.so"

    @property
    def digest(self) -> Path:
        """The library's SHA-256, written after the library."""
        return self.folder / f"{self.name}-{self.key}.sha256"

    @property
    def lock(self) -> Path:
        """The build lock."""
        return self.folder / f"{self.name}-{self.key}.lock"

    def valid(self) -> bool:
        """Whether the library exists and its digest matches."""
        try:
            return self.digest.read_text().strip() == _sha256(self.library)
        except OSError:
            return False


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def entry_for(function: ca.Function, folder: Path | None = None) -> CacheEntry:
    """The cache entry of ``function`` (its key hashes everything the library depends on)."""
    material = "\n".join(
        [
            function.serialize(),
            compiler(),
            _compiler_id(),
            OPTIMISATION_FLAG,
            ca.CasadiMeta.version(),
        ]
    )
    key = hashlib.sha256(material.encode()).hexdigest()[:24]
    return CacheEntry(function.name(), key, folder or cache_dir())


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _start_build(function: ca.Function, entry: CacheEntry) -> _Build:
    """Generate the C code and start gcc on it (into a temporary name in the cache folder)."""
    work = Path(tempfile.mkdtemp(prefix=f".{entry.name}-", dir=entry.folder))
    try:
        source = f"{entry.name}.c"
        generator = ca.CodeGenerator(source, {"with_header": False})
        generator.add(function)
        generator.generate(str(work) + os.sep)
        target = work / f"{entry.name}.so"
        command = [compiler(), OPTIMISATION_FLAG, "-shared", "-fPIC", str(work / source), "-o",
                   str(target)]  # fmt: skip
        with open(work / "compiler.log", "w") as log:  # a file: a full pipe would stall gcc
            # its own process group, so that stopping it stops the compiler proper (cc1) too
            process = subprocess.Popen(
                command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
            )
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return _Build(process, work, target, entry, time.perf_counter())


@dataclass
class _Build:
    """One running compiler process and where its library goes."""

    process: subprocess.Popen
    work: Path
    target: Path
    entry: CacheEntry
    started: float

    def finish(self) -> float:
        """Move the library into the cache (after the compiler exited); its build time [s]."""
        try:
            if self.process.returncode != 0:
                err = (self.work / "compiler.log").read_text(errors="replace")
                raise KernelBuildError(
                    f"compiling kernel {self.entry.name} failed: {err.strip()[:400]}",
                    hint='use [trajopt] kernels = "sx" (the CasADi virtual machine)',
                )
            os.replace(self.target, self.entry.library)
            digest = self.work / "digest"
            digest.write_text(_sha256(self.entry.library))
            os.replace(digest, self.entry.digest)
            return time.perf_counter() - self.started
        finally:
            shutil.rmtree(self.work, ignore_errors=True)

    def abandon(self) -> None:
        """Stop the compiler (an error elsewhere, or Ctrl-C) and remove its files."""
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        shutil.rmtree(self.work, ignore_errors=True)


def _build_all(todo: list[tuple[ca.Function, CacheEntry]], parallel: int) -> dict[str, float]:
    """Compile ``todo``, ``parallel`` compilers at a time, the largest kernels first.

    A new compiler starts as soon as one finishes (the largest kernel, the exact interval
    Hessian, takes most of the time: started first, it runs while the others share the other
    slots). Returns each kernel's build time [s].
    """
    queue = sorted(todo, key=lambda pair: -pair[0].n_instructions())
    running: list[_Build] = []
    built: dict[str, float] = {}
    try:
        while queue or running:
            while queue and len(running) < max(1, parallel):
                running.append(_start_build(*queue.pop(0)))
            done = [build for build in running if build.process.poll() is not None]
            if not done:
                time.sleep(0.05)
                continue
            for build in done:
                running.remove(build)
                built[build.entry.name] = build.finish()
    finally:
        for build in running:
            build.abandon()
    return built


def _check(function: ca.Function, compiled: ca.Function) -> None:
    """Evaluate both at one pseudo-random input; raise if they differ."""
    rng = np.random.default_rng(12345)
    args = [rng.uniform(0.1, 0.9, function.sparsity_in(i).shape) for i in range(function.n_in())]
    for i, (ref, got) in enumerate(zip(function.call(args), compiled.call(args), strict=True)):
        ref_v, got_v = np.asarray(ca.densify(ref)), np.asarray(ca.densify(got))
        if ref_v.shape != got_v.shape or not np.allclose(
            got_v, ref_v, rtol=CHECK_TOLERANCE, atol=CHECK_TOLERANCE
        ):
            raise KernelBuildError(
                f"compiled kernel {function.name()} output {i} differs from its expression",
                hint=f'delete {cache_dir()} and run again, or use [trajopt] kernels = "sx"',
            )


def compiled_functions(
    functions: Sequence[ca.Function], *, parallel: int = 2
) -> tuple[list[ca.Function], dict[str, float]]:
    """Return compiled equivalents of ``functions`` (built into the cache when missing).

    Args:
        functions: SX functions with distinct names (the names become C symbols).
        parallel: Compiler processes run at once.

    Returns:
        The loaded kernels in the same order, and the wall time spent compiling each one that
        had to be built [s] (empty when all came from the cache).

    Raises:
        KernelBuildError: no compiler, a compiler error, or a library that disagrees with its
            expression.

    """
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    entries = [entry_for(f, folder) for f in functions]
    missing = [(f, e) for f, e in zip(functions, entries) if not e.valid()]
    with contextlib.ExitStack() as stack:
        for _, entry in sorted(missing, key=lambda pair: pair[1].lock.name):
            stack.enter_context(_locked(entry.lock))
        todo = [(f, e) for f, e in missing if not e.valid()]  # another run may have built them
        built = _build_all(todo, parallel)
    out = []
    for function, entry in zip(functions, entries):
        try:
            kernel = ca.external(function.name(), str(entry.library))
        except RuntimeError as error:
            raise KernelBuildError(
                f"cannot load kernel {entry.library}: {str(error).splitlines()[0]}",
                hint=f"delete {entry.library} and run again",
            ) from error
        _check(function, kernel)
        out.append(kernel)
    return out, built
