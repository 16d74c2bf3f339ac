"""The band engine behind :func:`~hexopt.features.feature_map`: im2col + one GEMM + exp.

See :mod:`hexopt.features.feature_map` for the method. This module holds the pieces: the
augmented template matrix, im2col of a band of rows, the patch norms of a whole map, one band's
computation, and the (threaded) iteration over bands. Inputs are validated by the callers.
"""

from __future__ import annotations

import queue
from collections import deque
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexopt.features.patches import PatchSpec
from hexopt.features.templates import TemplateBank
from hexopt.terrain.heightmap import HeightMap

#: Maps with at least this many cells show a progress bar by default.
PROGRESS_CELLS = 4_000_000


def augmented_templates(bank: TemplateBank, h: float, dtype: np.dtype) -> NDArray:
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


def patch_norms(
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


def iter_bands(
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
    from hexopt.progress import progress_bar

    heights = heightmap.heights
    ny, nx = heights.shape
    k = spec.half
    padded = np.pad(heights, ((0, 0), (k, k)), mode="edge")
    ctx = _BandContext(
        heights=heights,
        padded=padded,
        norms=patch_norms(heights, padded, spec),
        weights=augmented_templates(bank, h, dtype),
        spec=spec,
        dtype=dtype,
        rows_per_band=max(1, (tile * tile) // nx),
    )
    starts = list(range(k, ny - k, ctx.rows_per_band))
    spans = [(r0, min(r0 + ctx.rows_per_band, ny - k)) for r0 in starts]
    show = ny * nx >= PROGRESS_CELLS if progress is None else progress
    bar = progress_bar(
        total=len(spans), desc="feature map", unit="band", disable=not show, leave=False
    )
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
