"""``hexopt bench features``: the tiled GEMM feature map against its baselines, and its memory.

On an ``N × N`` fractal map (default 1000 × 1000, 0.01 m/cell) with the 115-template bank and
h = 50, all timed in the same process, medians of ``--repeats`` runs:

- ``feature_map`` (float32, the default; float64 and one worker thread too);
- (b) the bare matrix product of the same shapes, ``[cells, 121] @ [121, 115]`` in float32 —
  the floor for any method that compares every patch with every template;
- (a) a per-patch Python loop (``extract_patch`` then ``exp(-h Σ (T − c)²)`` over the
  templates with numpy) on ``--sample`` random cells, scaled to all cells.

Goals (issue 3): feature_map ≤ 1.5 × (b) and ≥ 100 × faster than (a). feature_map and (b)
are run in interleaved pairs and the median of the per-pair ratios is reported, in wall time
and in CPU time (``process_time``, all threads), since the machine may be shared. Then, in a fresh
subprocess so nothing else counts, the features of a ``--big × --big`` map (default 4000²)
are reduced band by band (a linear score ``w·x``, as a cost map does) and the peak memory is
measured with ``tracemalloc`` (numpy buffers) and the process's peak RSS (``VmHWM``, which,
unlike ``ru_maxrss``, does not inherit the parent's peak across ``exec``); the goal is
< 2 GB. The full ``[4000, 4000, 115]`` float32 output alone is 7.4 GB, so it can only be
written to a memory map (``--memmap`` also measures that path; it writes the file to a
temporary folder).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

from hexopt.benchmarking import median_time
from hexopt.features import extract_patch, feature_map, template_bank
from hexopt.terrain import make_terrain

DESCRIPTION = "feature_map vs per-patch loop and bare GEMM; memory on a 4000 × 4000 map"

_MEMORY_PROBE = r"""
import json, resource, sys, tempfile, time, tracemalloc
import numpy as np

def peak_rss():
    # VmHWM (this process image's peak RSS, reset by exec); ru_maxrss survives exec on Linux.
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

from hexopt.features import feature_bands, feature_map, template_bank
from hexopt.terrain import make_terrain
side, memmap = int(sys.argv[1]), sys.argv[2] == "1"
span = (side - 1) * 0.01
hm = make_terrain("fractal", length=span, width=span, resolution=0.01, flat_start=0.0)
bank = template_bank("115")
w = np.random.default_rng(0).normal(size=len(bank)).astype(np.float32)
rss_before = peak_rss()
tracemalloc.start()
start = time.perf_counter()
score = np.full(hm.shape, np.nan, dtype=np.float32)
for rows, block in feature_bands(hm, bank, 50.0, progress=False):
    score[rows] = block @ w
seconds = time.perf_counter() - start
result = {"cells": hm.ny * hm.nx, "stream_seconds": seconds,
          "stream_tracemalloc_peak_bytes": tracemalloc.get_traced_memory()[1],
          "rss_before_bytes": rss_before,
          "stream_peak_rss_bytes": peak_rss()}
if memmap:
    tracemalloc.reset_peak()
    with tempfile.TemporaryDirectory() as folder:
        out = np.lib.format.open_memmap(folder + "/f.npy", "w+", np.float32,
                                        (hm.ny, hm.nx, len(bank)))
        start = time.perf_counter()
        feature_map(hm, bank, 50.0, out=out, progress=False)
        out.flush()
        result["memmap_seconds"] = time.perf_counter() - start
        result["memmap_tracemalloc_peak_bytes"] = tracemalloc.get_traced_memory()[1]
        result["memmap_peak_rss_bytes"] = peak_rss()
        del out
print(json.dumps(result))
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``hexopt bench features``."""
    parser.add_argument("--size", type=int, default=1000, help="map side [cells] (1000)")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs, median (3)")
    parser.add_argument("--sample", type=int, default=2000, help="cells of the loop baseline")
    parser.add_argument("--big", type=int, default=4000, help="side of the memory test map")
    parser.add_argument("--memmap", action="store_true", help="also fill a 7.4 GB memmap")
    parser.add_argument("--no-memory", action="store_true", help="skip the memory test")


def timed(fn: Callable[[], object]) -> tuple[float, float]:
    """Wall time and CPU time (all threads of this process) of one call ``fn()`` [s]."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def per_patch_loop(heightmap, bank, h: float, cells: np.ndarray) -> np.ndarray:  # noqa: ANN001
    """Baseline (a): one Python iteration per cell, numpy over the templates."""
    templates = bank.templates
    out = np.empty((len(cells), len(bank)))
    for j, (iy, ix) in enumerate(cells):
        patch = extract_patch(heightmap, int(iy), int(ix))
        out[j] = np.exp(-h * ((templates - patch) ** 2).sum(axis=(1, 2)))
    return out


def run(args: argparse.Namespace) -> dict:
    """Time the three methods and probe memory; returns the figures."""
    span = (args.size - 1) * 0.01
    hm = make_terrain("fractal", length=span, width=span, resolution=0.01, flat_start=0.0)
    bank = template_bank("115")
    h = 50.0
    cells = hm.ny * hm.nx
    rng = np.random.default_rng(0)
    lhs = rng.standard_normal((cells, bank.size**2)).astype(np.float32)
    rhs = rng.standard_normal((bank.size**2, len(bank))).astype(np.float32)
    product = np.empty((cells, len(bank)), dtype=np.float32)
    features = np.empty((hm.ny, hm.nx, len(bank)), dtype=np.float32)

    def gemm() -> None:
        np.matmul(lhs, rhs, out=product)

    def fmap() -> None:
        feature_map(hm, bank, h, out=features)

    # Interleaved, paired runs: the ratio of each pair is robust to the load of a shared machine.
    fmap(), gemm()  # warm-up
    pairs = [(timed(fmap), timed(gemm)) for _ in range(args.repeats)]
    t_map = statistics.median(p[0][0] for p in pairs)
    t_gemm = statistics.median(p[1][0] for p in pairs)
    ratio = statistics.median(p[0][0] / p[1][0] for p in pairs)
    cpu_ratio = statistics.median(p[0][1] / p[1][1] for p in pairs)
    t_map_serial = median_time(lambda: feature_map(hm, bank, h, out=features, workers=1), 1)
    t_map64 = median_time(lambda: feature_map(hm, bank, h, dtype=np.float64), 1)

    k = 5
    sample = np.column_stack(
        [rng.integers(k, hm.ny - k, args.sample), rng.integers(k, hm.nx - k, args.sample)]
    )
    looped = per_patch_loop(hm, bank, h, sample)  # warm-up, and the values to compare
    t_sample, cpu_sample = timed(lambda: per_patch_loop(hm, bank, h, sample))
    scale = (hm.ny - 2 * k) * (hm.nx - 2 * k) / args.sample
    t_loop, cpu_loop = t_sample * scale, cpu_sample * scale
    cpu_map = statistics.median(p[0][1] for p in pairs)
    agreement = float(np.abs(looped - features[sample[:, 0], sample[:, 1]]).max())

    result = {
        "map": f"{hm.ny} x {hm.nx} cells, {len(bank)} templates, h={h}, float32",
        "feature_map_s": t_map,
        "feature_map_one_thread_s": t_map_serial,
        "feature_map_float64_s": t_map64,
        "bare_gemm_s": t_gemm,
        "per_patch_loop_scaled_s": t_loop,
        "per_patch_loop_sample": args.sample,
        "ratio_to_gemm": ratio,
        "cpu_ratio_to_gemm": cpu_ratio,
        "speedup_vs_loop": t_loop / t_map,
        "cpu_speedup_vs_loop": cpu_loop / cpu_map,
        "goal_ratio_to_gemm_le_1.5": ratio <= 1.5,
        "goal_speedup_ge_100": t_loop / t_map >= 100.0,
        "max_abs_diff_vs_loop": agreement,
    }
    if not args.no_memory:
        probe = subprocess.run(
            [sys.executable, "-c", _MEMORY_PROBE, str(args.big), "1" if args.memmap else "0"],
            capture_output=True,
            text=True,
            check=True,
        )
        memory = json.loads(probe.stdout.strip().splitlines()[-1])
        memory["stream_peak_rss_GB"] = memory["stream_peak_rss_bytes"] / 1e9
        memory["goal_peak_rss_lt_2GB"] = memory["stream_peak_rss_bytes"] < 2e9
        result["memory"] = {f"{args.big}x{args.big}": memory}
    return result
