"""Geometric checks on disk packings in the unit square.

Distances are in box units; ``bc`` is "zero" (hard walls) or "periodic"
(the unit torus, minimum image).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def contact_pairs(positions: np.ndarray, radii: np.ndarray, bc: str, slack: float = 0.0):
    """Pairs of disks closer than ``r_i + r_j + slack``.

    Every such pair has a larger disk j with d < 2 r_j + slack, so one ball
    query of radius 2 r_j + slack per disk finds them all; the expected work
    is about 4 phi N, linear in N.

    Returns
    -------
    i, j : ndarray of int, shape (P,)
        Index pairs with i < j.
    gap : ndarray, shape (P,)
        Surface gap d_ij - r_i - r_j (negative: overlap), box units.
    """
    positions = np.asarray(positions, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    periodic = bc == "periodic"
    pts = np.mod(positions, 1.0) if periodic else positions
    tree = cKDTree(pts, boxsize=1.0 if periodic else None)
    balls = tree.query_ball_point(pts, 2.0 * radii + slack, workers=-1)
    counts = np.fromiter((len(b) for b in balls), dtype=np.int64, count=len(balls))
    j = np.concatenate([np.asarray(b, dtype=np.int64) for b in balls]) if counts.sum() else \
        np.zeros(0, dtype=np.int64)
    i = np.repeat(np.arange(len(pts)), counts)
    # a pair may be found from one disk or from both: order it, then keep it once
    i, j = np.minimum(i, j), np.maximum(i, j)
    keep = i < j
    i, j = np.unique(np.stack([i[keep], j[keep]], axis=1), axis=0).T.reshape(2, -1)
    delta = pts[i] - pts[j]
    if periodic:
        delta -= np.round(delta)
    gap = np.hypot(delta[:, 0], delta[:, 1]) - radii[i] - radii[j]
    close = gap < slack
    return i[close], j[close], gap[close]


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
