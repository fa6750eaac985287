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
def _overlaps(x, y, rho, pos, rad, ncell, offset, head, nxt, periodic):
    """True if a disk of radius rho at (x, y) overlaps any disk in the grid."""
    for level in range(ncell.shape[0]):
        n = ncell[level]
        cx = _cell_of(x, n)
        cy = _cell_of(y, n)
        lo, hi = -1, 2
        if n <= 3:
            lo, hi = 0, n
        for dy in range(lo, hi):
            iy = dy if n <= 3 else cy + dy
            if periodic:
                iy %= n
            elif iy < 0 or iy >= n:
                continue
            for dx in range(lo, hi):
                ix = dx if n <= 3 else cx + dx
                if periodic:
                    ix %= n
                elif ix < 0 or ix >= n:
                    continue
                j = head[offset[level] + iy * n + ix]
                while j >= 0:
                    ddx = x - pos[j, 0]
                    ddy = y - pos[j, 1]
                    if periodic:
                        ddx -= np.floor(ddx + 0.5)
                        ddy -= np.floor(ddy + 0.5)
                    s = rho + rad[j]
                    if ddx * ddx + ddy * ddy < s * s:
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
