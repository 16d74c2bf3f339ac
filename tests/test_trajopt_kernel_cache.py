import multiprocessing

import casadi as ca
import numpy as np
import pytest

from hexopt.trajopt import kernel_cache
from hexopt.trajopt.kernel_cache import KernelBuildError, compiled_functions, entry_for


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("HEXOPT_CACHE_DIR", str(tmp_path))
    return tmp_path / "kernels"


def _function(name="hexopt_test_kernel", power=3):
    x = ca.SX.sym("x", 3)
    return ca.Function(name, [x], [ca.sin(x) ** power, ca.sumsqr(x)])


def _same(a, b):
    x = np.array([0.3, -0.2, 0.7])
    for u, v in zip(a.call([x]), b.call([x]), strict=True):
        np.testing.assert_allclose(np.asarray(u), np.asarray(v), rtol=1e-14)


def test_first_call_builds_then_the_cache_serves():
    """A kernel is compiled once; the next request loads it without compiling."""
    fn = _function()
    (first,), built = compiled_functions([fn])
    assert list(built) == [fn.name()]
    (second,), built_again = compiled_functions([fn])
    assert built_again == {}
    _same(first, fn)
    _same(second, fn)


def test_key_changes_with_the_expression():
    """Two different expressions under one name get different entries."""
    assert entry_for(_function(power=3)).key != entry_for(_function(power=2)).key


@pytest.mark.parametrize("damage", ["truncate", "no_digest", "garbage"])
def test_damaged_entry_is_rebuilt(damage):
    """A truncated library, a missing digest (killed build) or garbage is rebuilt, not loaded."""
    fn = _function(name=f"hexopt_damaged_{damage}")
    compiled_functions([fn])
    entry = entry_for(fn)
    if damage == "truncate":
        entry.library.write_bytes(entry.library.read_bytes()[:1000])
    elif damage == "no_digest":
        entry.digest.unlink()
    else:
        entry.library.write_bytes(b"not a library")
    (kernel,), built = compiled_functions([fn])
    assert list(built) == [fn.name()]
    assert entry.valid()
    _same(kernel, fn)


def _build_in_child(queue):
    (_, built) = compiled_functions([_function(name="hexopt_concurrent")])
    queue.put(sorted(built))


def test_concurrent_runs_build_once_and_both_load():
    """Two processes asking for the same missing kernel: one builds, both get a valid kernel."""
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    children = [context.Process(target=_build_in_child, args=(queue,)) for _ in range(2)]
    for child in children:
        child.start()
    results = [queue.get(timeout=300) for _ in children]
    for child in children:
        child.join()
    assert sorted(results) == [[], ["hexopt_concurrent"]]
    assert entry_for(_function(name="hexopt_concurrent")).valid()


def test_missing_compiler_is_one_clear_error(monkeypatch):
    """No C compiler: a KernelBuildError that names the fallback (kernels = "sx")."""
    monkeypatch.setenv("CC", "/nonexistent/cc")
    with pytest.raises(KernelBuildError, match="no C compiler") as info:
        compiled_functions([_function(name="hexopt_no_cc")])
    assert "sx" in (info.value.hint or "")


def test_cache_folder_follows_the_environment(monkeypatch, tmp_path):
    """$HEXOPT_CACHE_DIR wins; otherwise $XDG_CACHE_HOME/hexopt/kernels."""
    assert kernel_cache.cache_dir() == tmp_path / "kernels"
    monkeypatch.delenv("HEXOPT_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert kernel_cache.cache_dir() == tmp_path / "xdg" / "hexopt" / "kernels"


def _logging_compiler(tmp_path):
    """A compiler command that logs when it starts and ends each kernel, then runs gcc; the
    kernel named ``*slow*`` takes 1.5 s longer, one named ``*broken*`` fails."""
    log = tmp_path / "compiler.log"
    script = tmp_path / "cc"
    script.write_text(
        "#!/bin/sh\n"
        'case "$*" in *--version*) exec gcc "$@";; esac\n'
        'for arg; do case "$arg" in *.c) name=$(basename "$arg" .c);; esac; done\n'
        f'echo "start $name $(date +%s.%N)" >> {log}\n'
        'case "$name" in *slow*) sleep 1.5;; *broken*) echo "error: broken" >&2; exit 1;; esac\n'
        'gcc "$@"; status=$?\n'
        f'echo "end $name $(date +%s.%N)" >> {log}\n'
        "exit $status\n"
    )
    script.chmod(0o755)
    return str(script), log


def _big_function(name):
    x = ca.SX.sym("x", 3)
    y = x
    for _ in range(40):
        y = ca.sin(y) * ca.cos(y[::-1]) + y
    return ca.Function(name, [x], [y])


def test_a_compiler_starts_as_soon_as_one_finishes_largest_first(monkeypatch, tmp_path):
    """Two compilers at a time, the largest kernel first, and a third kernel starts when a
    slot frees up, not when the whole first pair is done (the slow kernel still runs)."""
    cc, log = _logging_compiler(tmp_path)
    monkeypatch.setenv("CC", cc)
    fast = [_function(name="hexopt_fast_a"), _function(name="hexopt_fast_b", power=2)]
    kernels, built = compiled_functions([*fast, _big_function("hexopt_slow")], parallel=2)
    assert sorted(built) == ["hexopt_fast_a", "hexopt_fast_b", "hexopt_slow"]
    events = [line.split() for line in log.read_text().splitlines()]
    starts = [name for kind, name, _ in events if kind == "start"]
    assert "hexopt_slow" in starts[:2]  # given last, started first (both first two at once)
    when = {(kind, name): float(t) for kind, name, t in events}
    assert when[("end", starts[2])] < when[("end", "hexopt_slow")]
    for kernel, fn in zip(kernels[:2], fast, strict=True):
        _same(kernel, fn)


def test_a_failed_compile_stops_the_others_and_leaves_no_files(monkeypatch, tmp_path, cache):
    """One kernel's compiler error is one KernelBuildError naming it; the compiler still
    running is stopped and no temporary build folder or library is left in the cache."""
    cc, _ = _logging_compiler(tmp_path)
    monkeypatch.setenv("CC", cc)
    with pytest.raises(KernelBuildError, match="hexopt_broken.*error: broken"):
        compiled_functions([_big_function("hexopt_slow_too"), _function(name="hexopt_broken")])
    assert not [p for p in cache.iterdir() if p.name.startswith(".")]
    assert not list(cache.glob("*.so"))
