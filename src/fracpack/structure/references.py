"""Exact O(N^2) references of S(q) and M(r), numba-parallel, for tests and benchmarks at small N."""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from ..disks import check_bc
from .bessel import j0
from .grids import check_grid, check_positions
from .mass_radius import check_r


@njit(cache=True, parallel=True)
def _debye_kernel(pos, q, nblocks):
    n = pos.shape[0]
    nq = q.shape[0]
    acc = np.zeros((nblocks, nq))
    for b in prange(nblocks):
        # interleaved rows balance the triangular loop between threads
        for i in range(b, n, nblocks):
            xi = pos[i, 0]
            yi = pos[i, 1]
            for j in range(i + 1, n):
                dx = pos[j, 0] - xi
                dy = pos[j, 1] - yi
                d = math.sqrt(dx * dx + dy * dy)
                for k in range(nq):
                    acc[b, k] += j0(q[k] * d)
    return acc.sum(axis=0)


def structure_factor_debye(positions, q) -> np.ndarray:
    """Exact S(q) of a finite point set by the Debye sum (O(N^2 nq) reference).

    S(q) = 1 + (2/N) sum_{i<j} J0(q r_ij).

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Points, box units.
    q : ndarray, shape (nq,)
        Wavenumbers >= 0 in 1/box (any order).

    Returns
    -------
    ndarray, shape (nq,)
    """
    pos = check_positions(positions, "zero")
    q = check_grid("q", q, 0.0, strict_increasing=False, low_open=False)
    nb = 4 * numba.get_num_threads()
    return 1.0 + 2.0 * _debye_kernel(pos, q, nb) / pos.shape[0]


@njit(cache=True, parallel=True)
def _direct_kernel(pos, qx, qy):
    n = pos.shape[0]
    out = np.empty(qx.shape[0])
    for k in prange(qx.shape[0]):
        re = 0.0
        im = 0.0
        for j in range(n):
            ph = qx[k] * pos[j, 0] + qy[k] * pos[j, 1]
            re += math.cos(ph)
            im -= math.sin(ph)
        out[k] = (re * re + im * im) / n
    return out


def structure_factor_direct(positions, qvec) -> np.ndarray:
    """|sum_j exp(-i q.r_j)|^2 / N at given wavevectors by direct summation.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Points, box units.
    qvec : ndarray, shape (K, 2)
        Wavevectors in 1/box.

    Returns
    -------
    ndarray, shape (K,)
    """
    pos = check_positions(positions, "zero")
    qv = np.ascontiguousarray(qvec, dtype=np.float64).reshape(-1, 2)
    return _direct_kernel(pos, np.ascontiguousarray(qv[:, 0]), np.ascontiguousarray(qv[:, 1]))


@njit(cache=True, parallel=True)
def _all_pairs_count(pos, r2, periodic, nblocks):
    n = pos.shape[0]
    nr = r2.shape[0]
    hist = np.zeros((nblocks, nr + 1), dtype=np.int64)
    for b in prange(nblocks):
        for i in range(b, n, nblocks):
            for j in range(i + 1, n):
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                if periodic:
                    dx -= round(dx)
                    dy -= round(dy)
                hist[b, np.searchsorted(r2, dx * dx + dy * dy)] += 1
    return hist.sum(axis=0)


def mass_radius_exact(positions, r, bc) -> np.ndarray:
    """M(r) by visiting all N(N-1)/2 pairs (O(N^2) reference); as :func:`fracpack.structure.mass_radius.mass_radius`."""
    check_bc(bc)
    pos = check_positions(positions, bc)
    r = check_r(r, bc)
    nb = 4 * numba.get_num_threads()
    hist = _all_pairs_count(pos, r * r, bc == "periodic", nb)
    return 1.0 + 2.0 * np.cumsum(hist[:-1]) / pos.shape[0]
