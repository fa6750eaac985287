"""The multi-level cell grid of placed disks that DT's overlap test searches.

Level L holds the disks with radii in (R/2^(L+1), R/2^L] in square cells of edge at least
twice its largest radius, so a disk of that level that overlaps a point's disk lies in the
3 x 3 cells around it; a linked list (``head``, ``nxt``) chains the disks of a cell.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: levels of the cell grid beyond the first, at most (radii below R / 2^MAX_LEVEL share one)
MAX_LEVEL = 60
#: cells per side of one level of the cell grid, at most
MAX_CELLS = 1 << 14


@njit(cache=True)
def _cell_of(x, n):
    c = int(x * n)
    if c < 0:
        c = 0
    elif c >= n:
        c = n - 1
    return c


@njit(cache=True)
def _grid_insert(k, x, y, level, ncell, offset, head, nxt):
    n = ncell[level]
    cell = offset[level] + _cell_of(y, n) * n + _cell_of(x, n)
    nxt[k] = head[cell]
    head[cell] = k


@njit(cache=True)
def _grid_insert_all(pos, level_of, count, ncell, offset, head, nxt):
    for k in range(count):
        _grid_insert(k, pos[k, 0], pos[k, 1], level_of[k], ncell, offset, head, nxt)


@njit(cache=True)
def _span(lo, hi, n, periodic):
    """The cells lo..hi-1 along one axis of a level of n cells a side, as a range whose
    indices are taken mod n: all n where that is all of them, else clipped to the level
    (zero BC) or as they are (periodic: they wrap)."""
    if hi - lo >= n:
        return 0, n
    if periodic:
        return lo, hi
    return max(lo, 0), min(hi, n)


@njit(cache=True)
def _wrap(i, n):
    """Cell index i of a level of n cells a side, taken mod n for -n <= i < 2n (what
    :func:`_span` gives): without an integer division, the cost of a grid scan."""
    if i < 0:
        return i + n
    if i >= n:
        return i - n
    return i


@njit(cache=True)
def _separation(x, y, j, pos, periodic):
    """(dx, dy) from disk j's centre to (x, y); periodic: to its nearest image."""
    dx = x - pos[j, 0]
    dy = y - pos[j, 1]
    if periodic:
        dx -= np.floor(dx + 0.5)
        dy -= np.floor(dy + 0.5)
    return dx, dy


@njit(cache=True)
def _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt, periodic):
    """True if a disk of radius rho at (x, y) overlaps any disk in the grid."""
    for level in range(ncell.shape[0]):
        n = ncell[level]
        cx = _cell_of(x, n)
        cy = _cell_of(y, n)
        lo_x, hi_x = _span(cx - 1, cx + 2, n, periodic)
        lo_y, hi_y = _span(cy - 1, cy + 2, n, periodic)
        for iy in range(lo_y, hi_y):
            row = offset[level] + _wrap(iy, n) * n
            for ix in range(lo_x, hi_x):
                j = head[row + _wrap(ix, n)]
                while j >= 0:
                    dx, dy = _separation(x, y, j, pos, periodic)
                    s = rho + rad[j]
                    if dx * dx + dy * dy < s * s:
                        return True
                    j = nxt[j]
    return False


def _grid_cells(R, nlev):
    """Cells per side of each of the ``nlev`` levels of the cell grid below radius R."""
    rmax = R / 2.0 ** np.arange(nlev)
    ncell = np.maximum(1, np.floor(1.0 / (2.0 * rmax))).astype(np.int64)
    return np.minimum(ncell, MAX_CELLS)


def _grid(rad):
    """Multi-level cell grid: level L holds radii in (R/2^(L+1), R/2^L]."""
    R = rad[0]
    level_of = np.minimum(np.floor(np.log2(R / rad)).astype(np.int64), MAX_LEVEL)
    ncell = _grid_cells(R, int(level_of.max()) + 1)
    offset = np.concatenate([[0], np.cumsum(ncell**2)[:-1]]).astype(np.int64)
    head = np.full(int(np.sum(ncell**2)), -1, dtype=np.int64)
    nxt = np.full(len(rad), -1, dtype=np.int64)
    return level_of, ncell, offset, head, nxt
