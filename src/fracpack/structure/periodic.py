"""S(q) of a periodic packing: |rho_q|^2 / N on the reciprocal lattice, averaged over log shells.

S(q) is |rho_q|^2/N on the reciprocal lattice q = 2 pi (nx, ny) (one of each pair
+-q), averaged over the lattice vectors in a log shell around each grid value: shell
k holds 2 pi |n| in [q_k / sqrt(rho_-), q_k * sqrt(rho_+)), the geometric midpoints
to the neighbouring grid values (the outer edges mirror the inner ones). The
reported q is the grid value q_k. Shells with no lattice vector (q below 2 pi) give
NaN. A shell with more than about ``max_vectors`` lattice vectors is averaged over
the sub-lattice 2 pi m Z^2 (m the smallest power of two that brings it within the
budget), a uniform subset; the count used is returned. One type-1 NUFFT of the
folded positions m x mod 1 gives every vector of one stride exactly
(docs/methods.md section 5). Positions in [0, 1)^2, q in 1/box.

finufft runs on one thread here: with more it adds its sub-grids in a varying
order, and S changed in the last bits between runs (the curves are the same bits
for any thread count; tests/unit/structure/test_curves.py).
"""

from __future__ import annotations

import math

import numpy as np

from .grids import check_grid, check_positions
from .nufft import upsampling

#: why a periodic S(q) has no value at a grid q (the curves' ``S_undefined`` attribute)
UNDEFINED_PERIODIC = ("periodic BC: the q shell holds no reciprocal-lattice vector 2 pi n "
                      "(q below or between the first lattice shells, |q| >= 2 pi / box)")


def shell_edges(q) -> np.ndarray:
    """Edges of the log shells around a strictly increasing q grid, shape (nq+1,).

    Inner edges are geometric midpoints; the outer two mirror their neighbours
    (a single q gets the shell [q/sqrt(2), q*sqrt(2))).
    """
    q = np.asarray(q, dtype=np.float64)
    if q.size == 1:
        return np.array([q[0] / math.sqrt(2), q[0] * math.sqrt(2)])
    mid = np.sqrt(q[1:] * q[:-1])
    return np.concatenate([[q[0] ** 2 / mid[0]], mid, [q[-1] ** 2 / mid[-1]]])


def shell_defined(q) -> np.ndarray:
    """Which shells of the periodic S(q) on the grid ``q`` (1/box) hold a lattice vector.

    Counted row by row (ny = 0, 1, ...: the nx with 2 pi |n| in the shell form one or two
    intervals), so a thin shell at large q costs O(|n|), not O(|n|^2); the sub-lattice of
    a stride > 1 is used only for shells of many vectors (:func:`shell_strides`), which a
    stride leaves non-empty. Returns a bool array of shape (nq,).
    """
    edges = np.asarray(shell_edges(check_grid("q", q, 0.0)), dtype=np.float64) / (2 * np.pi)
    out = np.zeros(edges.size - 1, dtype=bool)
    for k in range(out.size):
        lo, hi = edges[k], edges[k + 1]
        ny = np.arange(int(math.floor(hi)) + 1, dtype=np.float64)
        # |nx| in [sqrt(lo^2 - ny^2), sqrt(hi^2 - ny^2)): the first integer not below the
        # inner bound lies below the outer one (nx = 0 counts for ny > 0 only)
        inner = np.sqrt(np.maximum(lo * lo - ny * ny, 0.0))
        first = np.ceil(inner)
        first = np.where((ny == 0) & (first == 0), 1.0, first)
        out[k] = bool(np.any(first * first + ny * ny < hi * hi))
    return out


def shell_strides(edges, max_vectors) -> np.ndarray:
    """Sub-lattice stride per shell: the smallest power of two m such that the
    shell holds about ``max_vectors`` or fewer vectors of 2 pi m Z^2.

    Parameters
    ----------
    edges : ndarray, shape (nq+1,)
        Shell edges, 1/box (:func:`shell_edges`).
    max_vectors : int
        Vector budget per shell (one of each +-q pair).

    Returns
    -------
    ndarray of int, shape (nq,)
    """
    n = np.asarray(edges, dtype=np.float64) / (2 * np.pi)
    expected = 0.5 * np.pi * (n[1:] ** 2 - n[:-1] ** 2)
    ratio = np.maximum(expected / max_vectors, 1.0)
    return (2 ** np.ceil(0.5 * np.log2(ratio) - 1e-12)).astype(np.int64)


def _half_plane_modes(nmax):
    """Integer vectors (nx, ny) with |n| <= nmax in the upper half plane, one of each +-n."""
    ny, nx = np.mgrid[0:nmax + 1, -nmax:nmax + 1]
    keep = ((ny > 0) | (nx > 0)) & (nx * nx + ny * ny <= nmax * nmax)
    return nx[keep], ny[keep]


def shell_vectors(q_lo, q_hi, stride=1):
    """Wavevectors 2 pi m n (n integer, m = ``stride``) with q_lo <= |q| < q_hi.

    One of each +-q pair (upper half plane: ny > 0, or ny = 0 and nx > 0);
    these are the vectors :func:`structure_factor_periodic` averages.

    Returns
    -------
    qx, qy : ndarray, shape (K,)
        Wavevectors in 1/box.
    """
    nx, ny = _half_plane_modes(int(math.floor(q_hi / (2 * np.pi * stride))) + 1)
    mag = 2 * np.pi * stride * np.hypot(nx, ny)
    keep = (mag >= q_lo) & (mag < q_hi)
    return 2 * np.pi * stride * nx[keep].astype(float), 2 * np.pi * stride * ny[keep].astype(float)


def structure_factor_periodic(positions, q, *, eps=1e-6, max_vectors=20000):
    """S(q) of a periodic packing: lattice wavevectors averaged over log shells.

    Shell k averages |rho_q|^2 / N over the vectors q = 2 pi m_k n of the
    sub-lattice with stride m_k (:func:`shell_strides`; m_k = 1, all lattice
    vectors, while a shell holds at most ``max_vectors``). Because
    exp(-i 2 pi m n.x) = exp(-i 2 pi n.(m x mod 1)), all shells of one stride
    come exactly from one type-1 NUFFT of the folded positions m x mod 1 onto
    the modes |n| < q_hi / (2 pi m): a handful of small FFTs instead of one
    evaluation per wavevector.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Points in [0, 1)^2.
    q : ndarray, shape (nq,)
        Grid wavenumbers > 0, 1/box, strictly increasing; shell rule in the
        module docstring.
    eps : float
        finufft tolerance, 1e-15 < eps < 1e-1.
    max_vectors : int
        Vector budget per shell, >= 1.

    Returns
    -------
    S : ndarray, shape (nq,)
        Shell means of |rho_q|^2 / N (NaN for empty shells).
    nvec : ndarray of int, shape (nq,)
        Vectors averaged per shell (one of each +-q pair).
    """
    import finufft

    pos = check_positions(positions, "periodic")
    q = check_grid("q", q, 0.0)
    n = pos.shape[0]
    edges = shell_edges(q)
    stride = shell_strides(edges, int(max_vectors))
    total = np.zeros(q.size)
    nvec = np.zeros(q.size, dtype=np.int64)
    c = np.ones(n, dtype=np.complex128)
    for m in np.unique(stride):
        shells = np.flatnonzero(stride == m)
        nmax = int(math.floor(edges[shells[-1] + 1] / (2 * np.pi * m))) + 1
        modes = 2 * nmax + 2
        # folded positions; the float remainder keeps the phases accurate at large m
        x = 2 * np.pi * np.mod(m * pos, 1.0)
        f = finufft.nufft2d1(np.ascontiguousarray(x[:, 0]), np.ascontiguousarray(x[:, 1]), c,
                             # one thread: finufft's threads add their sub-grids in a
                             # varying order (S differed by 9e-16 between runs with two)
                             (modes, modes), eps=eps, isign=-1, nthreads=1,
                             upsampfac=upsampling(eps)[0])
        nx, ny = _half_plane_modes(nmax)
        power = np.abs(f[nx + modes // 2, ny + modes // 2]) ** 2 / n
        shell = np.searchsorted(edges, 2 * np.pi * m * np.hypot(nx, ny), side="right") - 1
        mine = np.isin(shell, shells)
        total += np.bincount(shell[mine], weights=power[mine], minlength=q.size + 1)[:q.size]
        nvec += np.bincount(shell[mine], minlength=q.size + 1)[:q.size]
    with np.errstate(invalid="ignore", divide="ignore"):
        S = np.where(nvec > 0, total / np.maximum(nvec, 1), np.nan)
    return S, nvec
