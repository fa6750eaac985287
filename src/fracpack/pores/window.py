"""The erosion picture's window: where the pores of a packing's distance map are densest."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..disks import check_bc
from .metrics import _check_disks
from .pixels import (_INF, _check_neighbourhood, _raster_edge, _check_reading, _pores_of_map,
                     _raster_kernel, _transform_checked)


#: raster edge and window size of :func:`erosion_window` (the workflow's config may override)
EROSION_DEFAULTS = {"pixels": 4096, "size": 96}


def densest_window(iy, ix, pixels: int, size: int, bc: str = "periodic",
                   stride: int | None = None):
    """The ``size`` x ``size`` pixel window holding the most of the given points.

    Candidate windows start at every multiple of ``stride`` (periodic: around
    the seam too; zero BC: inside the raster, the last start ``P - size``
    included); each point counts in every candidate window that contains it,
    so the count of each candidate is exact.

    Parameters
    ----------
    iy, ix : ndarray of int, shape (K,)
        Pixel indices (rows, columns) of the points, in [0, P).
    pixels : int
        Raster edge P.
    size : int
        Window edge in pixels, 1 <= size <= P.
    bc : {"periodic", "zero"}
    stride : int, optional
        Spacing of the candidate starts; default ``max(1, size // 8)``.

    Returns
    -------
    origin : (int, int)
        (iy0, ix0) of the chosen window's first pixel.
    count : int
        Points in it.
    counts : ndarray of int64, shape (ny, nx)
        Points in each candidate window, candidate (j, k) starting at the
        j-th and k-th start (:func:`window_starts`).
    """
    P, size = int(pixels), int(size)
    stride = max(1, size // 8) if stride is None else int(stride)
    iy = np.asarray(iy, dtype=np.int64)
    ix = np.asarray(ix, dtype=np.int64)
    starts = window_starts(P, size, bc, stride)
    n = starts.size
    # each point lies in the windows whose start is within size - 1 below it
    counts = np.zeros(n * n, dtype=np.int64)
    offsets = range(min(size // stride + 2, n))      # distinct starts, also around the seam
    cols = []
    for v in (iy, ix):
        rows = []
        base = np.searchsorted(starts, v, side="right") - 1      # last start <= v
        for j in offsets:
            k = base - j
            if bc == "periodic":
                k = k % n
            ok = (k >= 0) & ((v - starts[np.clip(k, 0, n - 1)]) % P < size)
            rows.append((np.clip(k, 0, n - 1), ok))
        cols.append(rows)
    for ky, oky in cols[0]:
        for kx, okx in cols[1]:
            ok = oky & okx
            counts += np.bincount(ky[ok] * n + kx[ok], minlength=n * n)
    counts = counts.reshape(n, n)
    j, k = np.unravel_index(int(np.argmax(counts)), counts.shape)
    return (int(starts[j]), int(starts[k])), int(counts[j, k]), counts


def window_starts(pixels: int, size: int, bc: str, stride: int) -> np.ndarray:
    """First pixels of the candidate windows of :func:`densest_window`, shape (n,)."""
    P = int(pixels)
    if check_bc(bc) == "periodic":
        return np.arange(0, P, stride, dtype=np.int64)
    return np.unique(np.append(np.arange(0, P - size + 1, stride), P - size)).astype(np.int64)


@dataclass(frozen=True)
class ErosionWindow:
    """A window of the distance map where the pores are densest, with its pores.

    Attributes
    ----------
    map : ndarray, shape (size, size), uint16
        The distance map: the step at which each pixel is removed (0 on mass).
    origin : (int, int)
        (iy, ix) of the window's first pixel in the P x P map.
    pixels : int
        Raster edge P.
    pore_yx : ndarray, shape (K, 2), float64
        Centres of the pore disks in the window, in window pixel indices
        (row, column; pixel (i, j) is at (i, j)).
    pore_steps : ndarray, shape (K,)
        Their radii in pixels (the erosion step).
    """

    map: np.ndarray
    origin: tuple
    pixels: int
    pore_yx: np.ndarray
    pore_steps: np.ndarray


def erosion_window(positions, radii, bc: str = "periodic",
                   pixels: int = EROSION_DEFAULTS["pixels"], size: int = EROSION_DEFAULTS["size"],
                   neighbourhood: int = 8, reading: str = "pixels",
                   min_steps: int = 1) -> ErosionWindow:
    """The ``size`` x ``size`` window of the distance map that holds the most pore disks
    of at least ``min_steps`` steps (radius in pixels).

    For the erosion picture: the packing is rasterised at ``pixels``, its
    erosion pores found (:func:`.pixels.erosion_pores`, ``reading``) and the
    window chosen by :func:`densest_window` on the centre pixels of the pores
    of ``min_steps`` steps or more (of the deepest, where no pore is that
    deep), so it shows the pores rather than the inside of a large disk, and,
    with ``min_steps`` k, the erosion's steps 1 to k around them rather than
    a field of one-pixel pores. The window is then centred on the bounding
    box of those pores (zero BC: kept inside the raster), so none of them
    sits on its edge. All the window's pores are returned.
    """
    P = _raster_edge(pixels)
    size = int(size)            # 3 <= size <= P: ErosionSettings
    bc = check_bc(bc)
    eight = _check_neighbourhood(neighbourhood) == 8
    reading = _check_reading(reading)
    positions, radii = _check_disks(positions, radii)
    dt = np.full((P, P), _INF, dtype=np.uint16)
    _raster_kernel(dt, positions, radii, bc == "periodic")
    _transform_checked(dt, eight, bc)
    y, x, n = _pores_of_map(dt, eight, bc == "periodic", reading)
    cy = np.floor(y + 0.5).astype(np.int64) % P     # island centroids: the nearest pixel
    cx = np.floor(x + 0.5).astype(np.int64) % P
    n = np.asarray(n)
    deep = n >= min(int(min_steps), int(n.max())) if n.size else np.zeros(0, dtype=bool)
    (y0, x0), _, _ = densest_window(cy[deep], cx[deep], P, size, bc)
    # the densest window may hold its deepest pores at an edge, their rings cut: centre it
    # on their bounding box, which keeps every one of them inside
    held = deep & ((cy - y0) % P < size) & ((cx - x0) % P < size)
    y0, x0 = (_centred_start(c[held], s0, P, size, bc) for c, s0 in ((cy, y0), (cx, x0)))
    rows, cols = np.arange(y0, y0 + size) % P, np.arange(x0, x0 + size) % P
    dy, dx = (cy - y0) % P, (cx - x0) % P
    inside = (dy < size) & (dx < size)
    yx = np.column_stack([dy[inside] + (y - cy)[inside], dx[inside] + (x - cx)[inside]])
    return ErosionWindow(map=dt[np.ix_(rows, cols)], origin=(int(y0), int(x0)), pixels=P,
                         pore_yx=yx, pore_steps=n[inside])


def _centred_start(c, start, pixels: int, size: int, bc: str) -> int:
    """The start of a window of edge ``size`` centred on the points ``c``, all inside the
    window at ``start`` (pixel indices along one axis); they stay inside."""
    rel = (np.asarray(c) - start) % pixels
    if rel.size == 0:
        return int(start)
    shift = (int(rel.min()) + int(rel.max())) // 2 - (size - 1) // 2
    if bc == "periodic":
        return (int(start) + shift) % pixels
    return int(np.clip(int(start) + shift, 0, pixels - size))
