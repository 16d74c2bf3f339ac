r"""Template features of patches and of every cell of a map, vectorised and in bounded memory.

The feature of patch ``c`` for template ``t`` is

.. math:: x = \exp\bigl(-h \textstyle\sum_i (t_i - c_i)^2\bigr)
          = \exp\bigl(-h (\lVert c\rVert^2 - 2\, c \cdot t + \lVert t\rVert^2)\bigr),

``h`` [m⁻²] the kernel bandwidth (the report used 1 and 50). For a whole map, the patches of a
band of rows are laid out as a matrix ``Q`` with one column per cell (im2col: the ``size²``
patch heights minus a band reference height, then 1, ``‖c‖²`` and the centre height) and
multiplied once by the augmented template matrix ``W = [2h·T, −h‖t‖², −h, −2h Σt]``
(:func:`_augmented_templates`): ``Qᵀ W`` *is* ``−h Σ (t − c)²``, so one GEMM (BLAS) and one
in-place ``exp`` give the features. ``‖c‖²`` of every cell comes first, from box sums in
float64 (:func:`_patch_norms`). Subtracting a band reference before the float32 cast keeps
precision on maps far from z = 0. Bands hold about ``tile²`` cells and run on a thread pool
(BLAS limited to one thread per worker meanwhile), so im2col, GEMM and ``exp`` use every core.
Memory: the map, its padded copy and ``‖c‖²`` (3 × 8 B a cell), plus per worker two bands of
``tile² · (size² + 3)`` numbers; the output is any array of the right shape (``out=``, e.g.
a ``numpy.memmap``: 4000² cells × 115 float32 are 7.4 GB), or is consumed band by band with
:func:`feature_bands`, which is how a cost map of any size stays in a few hundred MB.

Cells within ``size // 2`` cells of the map edge have no whole patch; their features are NaN.
Values are clipped to ``[0, 1]`` (float rounding can push ``Σ (t − c)²`` a hair below 0).
"""

from __future__ import annotations

import os
import queue
from collections import deque
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from hexopt.errors import ConfigError
from hexopt.features.patches import PatchSpec, check_map_fits
from hexopt.features.templates import TemplateBank
from hexopt.terrain.heightmap import HeightMap

#: Maps with at least this many cells show a progress bar by default.
PROGRESS_CELLS = 4_000_000

#: Default thread count is the number of CPUs, at most this.
MAX_WORKERS = 8


def check_bandwidth(h: float) -> float:
    """``h`` as a float, or a :class:`ConfigError` unless finite and > 0 [m⁻²]."""
    value = float(h)
    if not np.isfinite(value) or value <= 0.0:
        raise ConfigError("h", h, "kernel bandwidth must be a finite number > 0 [1/m²]")
    return value


def _check_sizes(bank: TemplateBank, spec: PatchSpec) -> None:
    if bank.size != spec.size:
        raise ConfigError(
            "spec.size",
            spec.size,
            f"does not match the template bank's size {bank.size}",
            hint="use PatchSpec(size=bank.size) or a bank of the patch size",
        )


def patch_features(patches: ArrayLike, bank: TemplateBank, h: float) -> NDArray[np.float64]:
    """Features ``[N, n_templates]`` of patches ``[N, size, size]`` (or ``[N, size²]``) [m].

    Raises:
        ConfigError: ``h`` is not positive or the patches are not of the bank's size.

    """
    h = check_bandwidth(h)
    array = np.asarray(patches, dtype=np.float64)
    n_cells = bank.size * bank.size
    if array.ndim < 2 or array[0].size != n_cells:
        raise ConfigError(
            "patches", array.shape, f"must be [N, {bank.size}, {bank.size}] or [N, {n_cells}]"
        )
    rows = array.reshape(len(array), n_cells)
    templates = bank.flat
    squared = (
        np.einsum("ij,ij->i", rows, rows)[:, None]
        - 2.0 * rows @ templates.T
        + np.einsum("ij,ij->i", templates, templates)[None, :]
    )
    return np.exp(-h * np.maximum(squared, 0.0))


def _augmented_templates(bank: TemplateBank, h: float, dtype: np.dtype) -> NDArray:
    """Build ``W [size² + 3, n]`` so that ``[p, 1, ‖c‖², c₀] · W = −h Σ (t − c)²``.

    ``p`` are the patch heights minus a reference ``r``, ``c₀`` the centre height minus
    ``r`` (or ``−r`` for absolute patches), so that ``c = p − c₀`` and
    ``c · t = p · t − c₀ Σ t``.
    """
    templates = bank.flat
    weights = np.empty((templates.shape[1] + 3, len(bank)), dtype=dtype)
    weights[:-3] = (2.0 * h * templates).T
    weights[-3] = -h * np.einsum("ij,ij->i", templates, templates)
    weights[-2] = -h
    weights[-1] = -2.0 * h * templates.sum(axis=1)
    return weights


def _im2col(band: NDArray, size: int, rows: int, nx: int, out: NDArray) -> None:
    """Write patch cell ``(dr, dc)`` of every cell as row ``dr·size + dc`` of ``out``."""
    item = band.strides[1]
    for dr in range(size):
        shifted = np.lib.stride_tricks.as_strided(
            band[dr:], shape=(size, rows, nx), strides=(item, band.strides[0], item)
        )
        np.copyto(out[dr * size : (dr + 1) * size].reshape(size, rows, nx), shifted)


def _window_sums(a: NDArray[np.float64], size: int) -> NDArray[np.float64]:
    """Sum ``a`` over every ``size × size`` window, ``[R − size + 1, C − size + 1]``."""
    s = np.zeros((a.shape[0] + 1, a.shape[1] + 1))
    np.cumsum(np.cumsum(a, axis=0), axis=1, out=s[1:, 1:])
    return s[size:, size:] - s[:-size, size:] - s[size:, :-size] + s[:-size, :-size]


def _centre(
    heights: NDArray[np.float64], r0: int, r1: int, reference: float, spec: PatchSpec
) -> NDArray[np.float64]:
    """``c₀`` of rows ``r0:r1``: centre heights minus ``reference`` (absolute patches: ``−r``)."""
    if spec.relative_to_centre:
        return heights[r0:r1] - reference
    return np.full((r1 - r0, heights.shape[1]), -reference)


def _patch_norms(
    heights: NDArray[np.float64], padded: NDArray[np.float64], spec: PatchSpec, chunk: int = 256
) -> NDArray[np.float64]:
    """``‖c‖²`` [m²] of the patch of every cell (rows without a whole patch: 0), float64.

    Box sums of ``H − r`` and ``(H − r)²`` per chunk of rows, ``r`` a height of the chunk, so
    ``Σ (H − c)² = S₂ − 2 (c − r) S₁ + size² (c − r)²`` loses nothing to large offsets.
    """
    ny, nx = heights.shape
    k, size = spec.half, spec.size
    norms = np.zeros((ny, nx))
    for r0 in range(k, ny - k, chunk):
        r1 = min(r0 + chunk, ny - k)
        reference = float(heights[r0, nx // 2])
        band = padded[r0 - k : r1 + k] - reference
        centre = _centre(heights, r0, r1, reference, spec)
        s1, s2 = _window_sums(band, size), _window_sums(band * band, size)
        norms[r0:r1] = np.maximum(s2 - 2.0 * centre * s1 + size * size * centre * centre, 0.0)
    return norms


def feature_bands(
    heightmap: HeightMap,
    bank: TemplateBank,
    h: float,
    spec: PatchSpec | None = None,
    tile: int = 64,
    dtype: DTypeLike = np.float32,
    progress: bool | None = None,
    workers: int | None = None,
) -> Iterator[tuple[slice, NDArray]]:
    """Yield ``(rows, block)``: the features ``block [len(rows), nx, n]`` of map rows ``rows``.

    Only rows with whole patches are yielded (``size // 2`` … ``ny − 1 − size // 2``); in each
    block the first and last ``size // 2`` columns are NaN. Blocks are fresh arrays. Use this
    to reduce features on the fly (e.g. a linear model) without holding the whole map.

    Args:
        heightmap: The terrain.
        bank: Templates, of side ``spec.size``.
        h: Kernel bandwidth [m⁻²].
        spec: Patch convention (default 11 × 11 relative to the centre).
        tile: Bands hold about ``tile × tile`` cells.
        dtype: ``float32`` (default; GEMM in single precision) or ``float64``.
        progress: Show a tqdm bar; default: for maps of at least 4 million cells.
        workers: Threads computing bands (default: CPUs, at most 8); while they run, BLAS is
            limited to one thread per worker, process-wide.

    Raises:
        ConfigError: bad ``h``, ``tile``, ``dtype``, ``workers``, or the bank and patch sizes
            differ.
        TerrainError: the map is smaller than a patch.

    """
    spec = spec or PatchSpec()
    h = _validate(heightmap, bank, h, spec, tile, np.dtype(dtype))
    n_workers = _workers(workers)
    return _bands(heightmap, bank, h, spec, int(tile), np.dtype(dtype), progress, None, n_workers)


def _workers(workers: int | None) -> int:
    if workers is None:
        return min(os.cpu_count() or 1, MAX_WORKERS)
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ConfigError("workers", workers, "must be a positive integer (threads)")
    return int(workers)


def _validate(
    heightmap: HeightMap, bank: TemplateBank, h: float, spec: PatchSpec, tile: int, dtype: np.dtype
) -> float:
    h = check_bandwidth(h)
    _check_sizes(bank, spec)
    check_map_fits(heightmap, spec)
    if dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ConfigError("dtype", dtype, "must be float32 or float64")
    if isinstance(tile, bool) or int(tile) != tile or tile < 1:
        raise ConfigError("tile", tile, "must be a positive integer [cells]")
    return h


@dataclass(frozen=True)
class _BandContext:
    """Everything a worker needs to compute the features of one band of rows."""

    heights: NDArray[np.float64]
    padded: NDArray[np.float64]
    norms: NDArray[np.float64]
    weights: NDArray
    spec: PatchSpec
    dtype: np.dtype
    rows_per_band: int


def _compute_band(
    ctx: _BandContext, r0: int, r1: int, columns: NDArray, target: NDArray | None
) -> NDArray:
    """Features of rows ``r0:r1`` into ``target[r0:r1]`` (or a new array); ``columns`` is work."""
    heights, spec = ctx.heights, ctx.spec
    nx = heights.shape[1]
    k, size, n_patch = spec.half, spec.size, spec.size * spec.size
    rows = r1 - r0
    # Q holds one column per cell: size² patch heights (minus a band reference), 1, ‖c‖², c.
    q = columns[:, : rows * nx]
    q[n_patch] = 1.0
    reference = float(heights[r0, nx // 2])
    band = ctx.padded[r0 - k : r1 + k] - reference
    _im2col(band.astype(ctx.dtype), size, rows, nx, q[:n_patch])
    centre = _centre(heights, r0, r1, reference, spec)
    q[n_patch + 1] = ctx.norms[r0:r1].reshape(-1)
    q[n_patch + 2] = centre.reshape(-1)
    if target is None:
        block = np.matmul(q.T, ctx.weights).reshape(rows, nx, -1)
    else:
        block = target[r0:r1]
        np.matmul(q.T, ctx.weights, out=block.reshape(rows * nx, -1))
    np.minimum(block, 0.0, out=block)
    np.exp(block, out=block)
    block[:, :k] = np.nan
    block[:, nx - k :] = np.nan
    return block


def _bands(
    heightmap: HeightMap,
    bank: TemplateBank,
    h: float,
    spec: PatchSpec,
    tile: int,
    dtype: np.dtype,
    progress: bool | None,
    target: NDArray | None,
    workers: int,
) -> Iterator[tuple[slice, NDArray]]:
    """Compute the bands in order (inputs validated); GEMM writes into a C-contiguous target.

    With ``workers`` > 1 the bands run on a thread pool (numpy and BLAS release the GIL) with
    BLAS limited to one thread per worker, so im2col, ``exp`` and GEMM all use every core.
    """
    from tqdm.auto import tqdm

    heights = heightmap.heights
    ny, nx = heights.shape
    k = spec.half
    padded = np.pad(heights, ((0, 0), (k, k)), mode="edge")
    ctx = _BandContext(
        heights=heights,
        padded=padded,
        norms=_patch_norms(heights, padded, spec),
        weights=_augmented_templates(bank, h, dtype),
        spec=spec,
        dtype=dtype,
        rows_per_band=max(1, (tile * tile) // nx),
    )
    starts = list(range(k, ny - k, ctx.rows_per_band))
    spans = [(r0, min(r0 + ctx.rows_per_band, ny - k)) for r0 in starts]
    show = ny * nx >= PROGRESS_CELLS if progress is None else progress
    bar = tqdm(total=len(spans), desc="feature map", unit="band", disable=not show, leave=False)
    shape = (spec.size * spec.size + 3, ctx.rows_per_band * nx)
    workers = max(1, min(workers, len(spans)))
    with bar:
        if workers == 1:
            columns = np.empty(shape, dtype=dtype)
            for r0, r1 in spans:
                block = _compute_band(ctx, r0, r1, columns, target)
                bar.update()
                yield slice(r0, r1), block
            return
        buffers: queue.SimpleQueue[NDArray] = queue.SimpleQueue()
        for _ in range(2 * workers):
            buffers.put(np.empty(shape, dtype=dtype))

        def job(r0: int, r1: int) -> NDArray:
            columns = buffers.get()
            try:
                return _compute_band(ctx, r0, r1, columns, target)
            finally:
                buffers.put(columns)

        with _single_threaded_blas(), ThreadPoolExecutor(workers) as pool:
            pending: deque[tuple[slice, Future[NDArray]]] = deque()
            for r0, r1 in spans:
                pending.append((slice(r0, r1), pool.submit(job, r0, r1)))
                if len(pending) >= 2 * workers:
                    rows, future = pending.popleft()
                    bar.update()
                    yield rows, future.result()
            while pending:
                rows, future = pending.popleft()
                bar.update()
                yield rows, future.result()


@contextmanager
def _single_threaded_blas() -> Iterator[None]:
    """Limit BLAS to one thread (process-wide) while the band workers run.

    Needs threadpoolctl (a scikit-learn dependency); without it this does nothing.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl ships with scikit-learn
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def feature_map(
    heightmap: HeightMap,
    bank: TemplateBank,
    h: float,
    spec: PatchSpec | None = None,
    tile: int = 64,
    dtype: DTypeLike = np.float32,
    out: NDArray | None = None,
    progress: bool | None = None,
    workers: int | None = None,
) -> NDArray:
    """Features ``[ny, nx, n_templates]`` of every cell; NaN within ``size // 2`` of the edge.

    Args:
        heightmap: The terrain.
        bank: Templates, of side ``spec.size``.
        h: Kernel bandwidth [m⁻²].
        spec: Patch convention (default 11 × 11 relative to the centre).
        tile: Work in bands of about ``tile × tile`` cells (bounds the work memory).
        dtype: Output and compute precision, ``float32`` (default) or ``float64``.
        out: Optional ``[ny, nx, n]`` array of ``dtype`` to fill (e.g. a ``numpy.memmap`` for
            maps whose features do not fit in memory: 4000² cells × 115 × 4 B = 7.4 GB).
        progress: Show a tqdm bar; default: for maps of at least 4 million cells.
        workers: Threads computing bands (default: CPUs, at most 8); see :func:`feature_bands`.

    Returns:
        ``out`` (or a new array) holding the features.

    Raises:
        ConfigError: bad ``h``, ``tile``, ``dtype`` or ``out``; bank and patch sizes differ.
        TerrainError: the map is smaller than a patch.

    """
    spec = spec or PatchSpec()
    ny, nx = heightmap.shape
    shape = (ny, nx, len(bank))
    dtype = np.dtype(dtype)
    h = _validate(heightmap, bank, h, spec, tile, dtype)
    if out is None:
        out = np.empty(shape, dtype=dtype)
    elif out.shape != shape or out.dtype != dtype:
        raise ConfigError("out", (out.shape, out.dtype), f"must be {shape} of {dtype}")
    k = spec.half
    out[:k] = np.nan
    out[ny - k :] = np.nan
    direct = out if out.flags.c_contiguous else None
    n_workers = _workers(workers)
    bands = _bands(heightmap, bank, h, spec, int(tile), dtype, progress, direct, n_workers)
    for rows, block in bands:
        if direct is None:
            out[rows] = block
    return out
