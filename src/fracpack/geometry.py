"""Geometric checks on disk packings in the unit square.

Distances are in box units; ``bc`` is "zero" (hard walls) or "periodic"
(the unit torus, minimum image).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


#: candidate pairs one ball query of :func:`contact_pair_chunks` may return at most: its
#: memory stays near 100 bytes a candidate times this, whatever the packing (20000 disks at
#: one centre are 4e8 candidates: 6-7.7 GB and ``bad_alloc`` in one query)
CANDIDATE_BUDGET = 1 << 20
#: disks whose candidates are counted at once (``return_length``: no lists, bounded memory)
COUNT_BLOCK = 1 << 14


def contact_pair_chunks(positions: np.ndarray, radii: np.ndarray, bc: str, slack: float = 0.0,
                        budget: int = CANDIDATE_BUDGET):
    """The pairs of :func:`contact_pairs`, chunk by chunk, in bounded memory.

    Every pair closer than ``r_i + r_j + slack`` lies within ``2 r + slack`` of its larger
    disk (ties: the lower index), its owner, and is yielded once, from the query of its
    owner. The candidates of each block of :data:`COUNT_BLOCK` disks are counted first and
    the block is queried in pieces of at most ``budget`` candidates (a single disk may
    exceed it: at most N), so a caller that stops at the first chunk that fails a check
    never holds more than that, however many disks share a centre.

    Yields
    ------
    i, j : ndarray of int, shape (P,)
        Index pairs with i < j, in no particular order across chunks.
    gap : ndarray, shape (P,)
        Surface gap d_ij - r_i - r_j (negative: overlap), box units.
    """
    positions = np.asarray(positions, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    periodic = bc == "periodic"
    pts = np.mod(positions, 1.0) if periodic else positions
    tree = cKDTree(pts, boxsize=1.0 if periodic else None)
    reach = 2.0 * radii + slack
    n = len(pts)
    for first in range(0, n, COUNT_BLOCK):
        last = min(n, first + COUNT_BLOCK)
        counts = tree.query_ball_point(pts[first:last], reach[first:last], return_length=True,
                                       workers=-1)
        # pieces of consecutive disks holding at most `budget` candidates (at least one disk)
        ends = np.cumsum(counts)
        cuts = [0]
        while cuts[-1] < len(counts):
            base = ends[cuts[-1] - 1] if cuts[-1] else 0
            cuts.append(max(cuts[-1] + 1, int(np.searchsorted(ends, base + budget, "right"))))
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            q = np.arange(first + lo, first + hi)
            balls = tree.query_ball_point(pts[q], reach[q], workers=-1)
            size = int(counts[lo:hi].sum())
            j = (np.concatenate([np.asarray(b, dtype=np.int64) for b in balls]) if size
                 else np.zeros(0, dtype=np.int64))
            i = np.repeat(q, counts[lo:hi])
            own = (radii[i] > radii[j]) | ((radii[i] == radii[j]) & (i < j))
            i, j = np.minimum(i[own], j[own]), np.maximum(i[own], j[own])
            delta = pts[i] - pts[j]
            if periodic:
                delta -= np.round(delta)
            gap = np.hypot(delta[:, 0], delta[:, 1]) - radii[i] - radii[j]
            close = gap < slack
            yield i[close], j[close], gap[close]


def contact_pairs(positions: np.ndarray, radii: np.ndarray, bc: str, slack: float = 0.0):
    """Pairs of disks closer than ``r_i + r_j + slack``.

    Every such pair has a larger disk j with d < 2 r_j + slack, so one ball
    query of radius 2 r_j + slack per disk finds them all; the expected work
    is about 4 phi N, linear in N (:func:`contact_pair_chunks`). The result holds every
    close pair: check overlaps first (:func:`fracpack.packing.check_packing` stops at the
    first chunk beyond its bound) where disks may pile up.

    Returns
    -------
    i, j : ndarray of int, shape (P,)
        Index pairs with i < j, sorted by (i, j).
    gap : ndarray, shape (P,)
        Surface gap d_ij - r_i - r_j (negative: overlap), box units.
    """
    chunks = list(contact_pair_chunks(positions, radii, bc, slack)) or \
        [(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))]
    i, j, gap = (np.concatenate([c[k] for c in chunks]) for k in range(3))
    order = np.argsort(i * len(radii) + j, kind="stable")
    return i[order], j[order], gap[order]


def max_overlap(positions: np.ndarray, radii: np.ndarray, bc: str) -> float:
    """Largest overlap max(r_i + r_j - d_ij, 0) over all pairs, box units."""
    _, _, gap = contact_pairs(positions, radii, bc)
    return float(max(0.0, -gap.min())) if len(gap) else 0.0


def max_wall_excess(positions: np.ndarray, radii: np.ndarray) -> float:
    """Largest distance by which a disk sticks out of the unit square (zero BC)."""
    p = np.asarray(positions)
    r = np.asarray(radii)
    excess = np.maximum.reduce([r - p[:, 0], p[:, 0] + r - 1.0, r - p[:, 1], p[:, 1] + r - 1.0])
    return float(max(0.0, excess.max()))


def _quadrant_area(X, Y, r):
    """Area of the disk of radius r at the origin inside [0, X] x [0, Y], X, Y >= 0.

    Below the height Y up to x_c = sqrt(r^2 - Y^2), then under the arc: with
    H(x) = (x sqrt(r^2 - x^2) + r^2 asin(x / r)) / 2 the primitive of the arc,
    the area is Y m + H(X) - H(m), m = min(X, x_c).
    """
    X, Y = np.minimum(X, r), np.minimum(Y, r)
    m = np.minimum(X, np.sqrt(np.maximum(r * r - Y * Y, 0.0)))

    def H(x):
        return 0.5 * (x * np.sqrt(np.maximum(r * r - x * x, 0.0))
                      + r * r * np.arcsin(np.clip(x / r, -1.0, 1.0)))

    return Y * m + H(X) - H(m)


def _signed_quadrant_area(X, Y, r):
    """The oriented integral of the disk's indicator over [0, X] x [0, Y] (any signs)."""
    return np.sign(X) * np.sign(Y) * _quadrant_area(np.abs(X), np.abs(Y), r)


def disk_square_overlap(positions, radii, lo: float = 0.0, hi: float = 1.0) -> np.ndarray:
    """Exact area of each disk inside the square [lo, hi]^2.

    By inclusion-exclusion over the square's corners (c the disk centre):
    A = G(hi - c_x, hi - c_y) - G(lo - c_x, hi - c_y) - G(hi - c_x, lo - c_y)
    + G(lo - c_x, lo - c_y), G the oriented quadrant area of
    :func:`_quadrant_area`, so a disk inside gives pi r^2, one centred on an
    edge pi r^2 / 2, on a corner pi r^2 / 4.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Disk centres, box units (anywhere; no periodic images).
    radii : ndarray, shape (N,)
    lo, hi : float
        The square's edges.

    Returns
    -------
    ndarray, shape (N,)
        Areas, box units squared.
    """
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    r = np.asarray(radii, dtype=np.float64)
    x0, x1 = lo - p[:, 0], hi - p[:, 0]
    y0, y1 = lo - p[:, 1], hi - p[:, 1]
    G = _signed_quadrant_area
    area = G(x1, y1, r) - G(x0, y1, r) - G(x1, y0, r) + G(x0, y0, r)
    return np.maximum(area, 0.0)        # -1e-19 from rounding for a disk outside
