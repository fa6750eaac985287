"""The mass-radius relation M(r): exact pair counts by a cell list.

M(r) = 1 + (1/N) #{ordered pairs i != j with r_ij <= r}: exact integer pair counts
with a cell list of cells max(r)/8 wide, visiting only the cell pairs that can hold
a pair closer than the largest requested r (about 1.3 candidate pairs per pair
counted). Periodic BC uses the minimum image and needs max(r) < 1/2
(docs/methods.md section 5). Positions and r in box units.
"""

from __future__ import annotations

import logging
import math
import time

import numba
import numpy as np
from numba import njit, prange

from ..disks import check_bc
from ..errors import ConfigError
from .grids import check_grid, check_positions

log = logging.getLogger(__name__)

#: cells of the pair counter are max(r)/CELL_SPLIT wide
CELL_SPLIT = 8
#: interleaved copies of each bin of the pair counter's histogram (a power of two)
HIST_COPIES = 4

#: pair counts expected above this many pairs are done in PROGRESS_CHUNKS logged chunks
PROGRESS_PAIRS = 1e9
PROGRESS_CHUNKS = 20


@njit(cache=True, inline="always")
def _bin_of(d2, r2, lut_lo, lut_hi, inv_step):
    """First k with d2 <= r2[k] (len(r2) if none)."""
    t = int(d2 * inv_step)
    lo = lut_lo[t]
    hi = lut_hi[t]
    while lo < hi:
        mid = (lo + hi) >> 1
        if r2[mid] < d2:
            lo = mid + 1
        else:
            hi = mid
    return lo


def _lookup(r2, size=1 << 16):
    """Table over [0, r2max] in uniform steps: per step the bin when the whole step
    lies in one (else -1), and the bracket of the bin search for the others."""
    step = r2[-1] / size
    edges = np.arange(size + 2) * step
    # widened by a few ulps so that rounding in int(d2 / step) cannot miss the bin
    lo = np.searchsorted(r2, edges[:-1] * (1 - 1e-12), side="left").astype(np.int64)
    hi = np.searchsorted(r2, edges[1:] * (1 + 1e-12), side="left").astype(np.int64)
    # a compact table of the unambiguous steps keeps the pair loop in cache
    single = np.where(lo == hi, lo, -1).astype(np.int32)
    hi = np.minimum(hi + 1, r2.size)
    return single, lo, hi, 1.0 / step


@njit(cache=True, parallel=True)
def _cell_count(xs, ys, start, ncx, ncy, offx, offy, periodic, r2, lut_bin, lut_lo, lut_hi,
                inv_step, c_lo, c_hi, nblocks):
    nr = r2.shape[0]
    r2max = r2[nr - 1]
    # HIST_COPIES interleaved copies of each bin: neighbouring pairs often fall in the
    # same bin, and increments of one counter in a row stall on each other
    hist = np.zeros((nblocks, (nr + 1) * HIST_COPIES), dtype=np.int64)
    ncell = ncx * ncy
    single = periodic and ncell == 1
    widest = 0
    for c in range(ncell):
        widest = max(widest, start[c + 1] - start[c])
    for b in prange(nblocks):
        h = hist[b]
        d2 = np.empty(widest)
        for c in range(c_lo + b, c_hi, nblocks):
            cx = c % ncx
            cy = c // ncx
            for o in range(offx.shape[0]):
                nx = cx + offx[o]
                ny = cy + offy[o]
                # periodic images of a wrapped neighbour cell are shifted by one box
                sx = 0.0
                sy = 0.0
                if periodic:
                    if nx < 0:
                        nx += ncx
                        sx = -1.0
                    elif nx >= ncx:
                        nx -= ncx
                        sx = 1.0
                    if ny >= ncy:
                        ny -= ncy
                        sy = 1.0
                elif nx < 0 or nx >= ncx or ny >= ncy:
                    continue
                cn = nx + ncx * ny
                t1 = start[cn + 1]
                for i in range(start[c], start[c + 1]):
                    xi = xs[i] - sx
                    yi = ys[i] - sy
                    j0 = i + 1 if cn == c else start[cn]
                    m = t1 - j0
                    # distances first, in a loop the compiler vectorises; then the bins
                    if single:
                        for j in range(m):
                            dx = xs[j0 + j] - xi
                            dy = ys[j0 + j] - yi
                            dx -= math.floor(dx + 0.5)
                            dy -= math.floor(dy + 0.5)
                            d2[j] = dx * dx + dy * dy
                    else:
                        for j in range(m):
                            dx = xs[j0 + j] - xi
                            dy = ys[j0 + j] - yi
                            d2[j] = dx * dx + dy * dy
                    for j in range(m):
                        if d2[j] <= r2max:
                            k = lut_bin[int(d2[j] * inv_step)]
                            if k < 0:
                                k = _bin_of(d2[j], r2, lut_lo, lut_hi, inv_step)
                            h[k * HIST_COPIES + (j & (HIST_COPIES - 1))] += 1
    out = np.zeros(nr + 1, dtype=np.int64)
    for b in range(nblocks):
        for k in range(nr + 1):
            for m in range(HIST_COPIES):
                out[k] += hist[b, k * HIST_COPIES + m]
    return out


def _neighbour_offsets(hx, hy, rmax):
    """Cell offsets (forward half and the cell itself) whose cells can hold a point
    within rmax of a point of the centre cell, for cells hx x hy wide."""
    kx, ky = int(math.ceil(rmax / hx)), int(math.ceil(rmax / hy))
    oy, ox = np.mgrid[0:ky + 1, -kx:kx + 1]
    gap_x = np.maximum(np.abs(ox) - 1, 0) * hx
    gap_y = np.maximum(np.abs(oy) - 1, 0) * hy
    keep = ((oy > 0) | (ox >= 0)) & (gap_x**2 + gap_y**2 <= rmax**2)
    return ox[keep].astype(np.int64), oy[keep].astype(np.int64)


def check_r(r, bc):
    r = check_grid("r", r, 0.0)
    if bc == "periodic" and r[-1] >= 0.5:
        raise ConfigError(f"r must be < 0.5 box for bc = 'periodic' (minimum image); "
                          f"got max {r[-1]!r}")
    return r


def pair_counts(positions, r, bc) -> np.ndarray:
    """Unordered pairs with r_ij <= r_k for each k, exact, by a cell list.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Points, box units ([0, 1)^2 for periodic).
    r : ndarray, shape (nr,)
        Distances > 0, box units, strictly increasing (< 0.5 if periodic).
    bc : {"zero", "periodic"}

    Returns
    -------
    ndarray of int64, shape (nr,)
    """
    check_bc(bc)
    pos = check_positions(positions, bc)
    r = check_r(r, bc)
    periodic = bc == "periodic"
    rmax = r[-1]
    if periodic:
        lo = np.zeros(2)
        span = np.ones(2)
    else:
        lo = pos.min(axis=0)
        span = np.maximum(pos.max(axis=0) - lo, rmax)
    # cells rmax/CELL_SPLIT wide; only neighbour cells that can hold a pair within rmax
    # are visited, so the candidates are ~1.3 times the pairs counted (for 2: 2 times)
    nmax = max(1, int(math.sqrt(4 * pos.shape[0])))
    ncx = max(1, min(int(CELL_SPLIT * span[0] / rmax), nmax))
    ncy = max(1, min(int(CELL_SPLIT * span[1] / rmax), nmax))
    offx, offy = _neighbour_offsets(span[0] / ncx, span[1] / ncy, rmax)
    if periodic and (2 * offx.max() + 1 > ncx or 2 * offy.max() + 1 > ncy):
        ncx = ncy = 1  # too few cells: wrapped neighbours would repeat; minimum image instead
        offx, offy = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    cx = np.minimum(((pos[:, 0] - lo[0]) / span[0] * ncx).astype(np.int64), ncx - 1)
    cy = np.minimum(((pos[:, 1] - lo[1]) / span[1] * ncy).astype(np.int64), ncy - 1)
    cell = cx + ncx * cy
    order = np.argsort(cell, kind="stable")
    start = np.searchsorted(cell[order], np.arange(ncx * ncy + 1)).astype(np.int64)
    xs = np.ascontiguousarray(pos[order, 0])
    ys = np.ascontiguousarray(pos[order, 1])
    r2 = r * r
    lut_bin, lut_lo, lut_hi, inv = _lookup(r2)
    nb = 8 * numba.get_num_threads()
    pairs = expected_pairs(pos.shape[0], rmax, bc)
    ncell = ncx * ncy
    # a long count goes in chunks of cells, each logged; the counts are integers, so the
    # sum over chunks is the same as one pass
    chunks = PROGRESS_CHUNKS if pairs > PROGRESS_PAIRS else 1
    log.info("M(r): about %.3g pairs within r = %.4g box to count (%d cells, %d threads)",
             pairs, rmax, ncell, numba.get_num_threads())
    hist = np.zeros(r.size + 1, dtype=np.int64)
    t0 = time.perf_counter()
    bounds = np.linspace(0, ncell, chunks + 1).astype(np.int64)
    for k in range(chunks):
        hist += _cell_count(xs, ys, start, ncx, ncy, offx, offy, periodic, r2, lut_bin, lut_lo,
                            lut_hi, inv, bounds[k], bounds[k + 1], nb)
        if chunks > 1:
            done = (k + 1) / chunks
            spent = time.perf_counter() - t0
            log.info("M(r): %3.0f%% of the cells, %d pairs so far, %.0f s (about %.0f s left)",
                     100 * done, int(hist[:-1].sum()), spent, spent * (1 - done) / done)
    return np.cumsum(hist[:-1])


def expected_pairs(n: int, rmax: float, bc: str) -> float:
    """Pairs closer than ``rmax`` (box units) among n uniform points in the unit box.

    The fraction of pairs of uniform points within r is pi r^2 on the torus and
    pi r^2 - 8/3 r^3 + r^4/2 in the unit square (r <= 1); a packing's is close to it
    beyond a few radii. Used to announce (and chunk) long pair counts.
    """
    r = min(float(rmax), 1.0)
    frac = math.pi * r * r if bc == "periodic" else math.pi * r * r - 8 / 3 * r**3 + r**4 / 2
    return 0.5 * n * (n - 1) * frac


def mass_radius(positions, r, bc) -> np.ndarray:
    """M(r) = 1 + (1/N) #{ordered pairs i != j with r_ij <= r}, exact.

    Parameters and units as in :func:`pair_counts`. Returns shape (nr,).
    """
    pos = np.asarray(positions)
    return 1.0 + 2.0 * pair_counts(pos, r, bc) / pos.shape[0]
