r"""Template features of patches and of every cell of a map, vectorised and in bounded memory.

The feature of patch ``c`` for template ``t`` is

.. math:: x = \exp\bigl(-h \textstyle\sum_i (t_i - c_i)^2\bigr)
          = \exp\bigl(-h (\lVert c\rVert^2 - 2\, c \cdot t + \lVert t\rVert^2)\bigr),

``h`` [m⁻²] the kernel bandwidth (the report used 1 and 50). For a whole map, the patches of a
band of rows are laid out as a matrix ``Q`` with one column per cell (im2col: the ``size²``
patch heights minus a band reference height, then 1, ``‖c‖²`` and the centre height) and
multiplied once by the augmented template matrix ``W = [2h·T, −h‖t‖², −h, −2h Σt]``: ``Qᵀ W``
*is* ``−h Σ (t − c)²``, so one GEMM (BLAS) and one in-place ``exp`` give the features
(:mod:`hexopt.features.bands`). ``‖c‖²`` of every cell comes first, from box sums in float64.
Subtracting a band reference before the float32 cast keeps precision on maps far from z = 0.
Bands hold about ``tile²`` cells and run on a thread pool (BLAS limited to one thread per
worker meanwhile), so im2col, GEMM and ``exp`` use every core. Memory: the map, its padded
copy and ``‖c‖²`` (3 × 8 B a cell), plus per worker two bands of ``tile² · (size² + 3)``
numbers; the output is any array of the right shape (``out=``, e.g. a ``numpy.memmap``:
4000² cells × 115 float32 are 7.4 GB), or is consumed band by band with
:func:`feature_bands`, which is how a cost map of any size stays in a few hundred MB.

Cells within ``size // 2`` cells of the map edge have no whole patch; their features are NaN.
Values are clipped to ``[0, 1]`` (float rounding can push ``Σ (t − c)²`` a hair below 0).
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from hexopt.errors import ConfigError
from hexopt.features.bands import iter_bands
from hexopt.features.patches import PatchSpec, check_map_fits
from hexopt.features.templates import TemplateBank
from hexopt.terrain.heightmap import HeightMap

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
    dtype = _dtype(dtype)
    h = _validate(heightmap, bank, h, spec, tile, dtype)
    n_workers = _workers(workers)
    return iter_bands(heightmap, bank, h, spec, int(tile), dtype, progress, None, n_workers)


def _dtype(dtype: DTypeLike) -> np.dtype:
    try:
        return np.dtype(dtype)
    except TypeError as exc:
        raise ConfigError("dtype", dtype, "must be float32 or float64") from exc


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
    dtype = _dtype(dtype)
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
    bands = iter_bands(heightmap, bank, h, spec, int(tile), dtype, progress, direct, n_workers)
    for rows, block in bands:
        if direct is None:
            out[rows] = block
    return out
