"""Structure factor S(q), mass-radius relation M(r), log-normal smoothing, trial means.

Conventions (docs/methods.md section 5)
----------------------------------
Positions are disk centres in the unit square, shape (N, 2), box units.
Wavenumbers ``q`` are in 1/box (so q*R with R in box units is dimensionless),
distances ``r`` in box units. Every centre has unit weight.

S(q) = (1/N) <|sum_j exp(-i q.r_j)|^2>, the average running over directions:

* ``bc="zero"`` (finite set): the exact angular mean, equal to the Debye sum
  S = 1 + (1/N) sum_{i != j} J0(q r_ij). Computed by a type-3 NUFFT
  (finufft) on a polar grid with, per |q|, M angles on [0, pi); M is chosen
  so that 2M >= x + 11 x**(1/3) + 8 with x = q * d_max (d_max the diagonal
  of the points' bounding box). The trapezoid rule on the circle is exact
  up to the harmonic of order 2M, whose size is J_2M(x) < 1e-16, so the only
  error is the NUFFT tolerance ``eps``.
* ``bc="periodic"``: |rho_q|^2/N on the reciprocal lattice q = 2 pi (nx, ny)
  (one of each pair +-q), averaged over the lattice vectors in a log shell
  around each grid value: shell k holds 2 pi |n| in [q_k / sqrt(rho_-),
  q_k * sqrt(rho_+)), the geometric midpoints to the neighbouring grid values
  (the outer edges mirror the inner ones). The reported q is the grid value
  q_k. Shells with no lattice vector (q below 2 pi) give NaN. A shell with
  more than about ``max_vectors`` lattice vectors is averaged over the
  sub-lattice 2 pi m Z^2 (m the smallest power of two that brings it within
  the budget), a uniform subset; the count used is returned. One type-1 NUFFT
  of the folded positions m x mod 1 gives every vector of one stride exactly.

M(r) = 1 + (1/N) #{ordered pairs i != j with r_ij <= r}: exact integer pair
counts with a cell list of cells max(r)/8 wide, visiting only the cell pairs
that can hold a pair closer than the largest requested r (about 1.3 candidate
pairs per pair counted). Periodic BC uses the minimum image and needs
max(r) < 1/2.

S_smooth is S averaged with the log-normal weight of mean 1 and relative
width sigma_r (Gauss-Hermite in ln x, :func:`lognormal_smooth`); the study's
widths are 0.2 for random packings and 0.25 for the Apollonian one
(:func:`default_sigma_r`). Case curves
are trial means with standard errors of the mean (:func:`average_trials`).

The exact O(N^2) references (:func:`structure_factor_debye`,
:func:`structure_factor_direct`, :func:`mass_radius_exact`) are numba-parallel
and meant for tests and benchmarks at small N.
"""

from __future__ import annotations

import logging
import math
import time

import numba
import numpy as np
from numba import njit, prange

from .disks import check_bc, check_range
from .errors import ConfigError
from .resources import check_memory

log = logging.getLogger(__name__)

#: margin of the angle rule 2M >= x + ANGLE_C * x**(1/3) + ANGLE_B (see module docstring)
ANGLE_C = 11.0
ANGLE_B = 8.0

#: cells of the pair counter are max(r)/CELL_SPLIT wide
CELL_SPLIT = 8
#: interleaved copies of each bin of the pair counter's histogram (a power of two)
HIST_COPIES = 4

#: default budget of fine-grid points per NUFFT call (sets how wavevectors are chunked)
GRID_BUDGET = 2**24

#: why a periodic S(q) has no value at a grid q (the curves' ``S_undefined`` attribute)
UNDEFINED_PERIODIC = ("periodic BC: the q shell holds no reciprocal-lattice vector 2 pi n "
                      "(q below or between the first lattice shells, |q| >= 2 pi / box)")

#: pair counts expected above this many pairs are done in PROGRESS_CHUNKS logged chunks
PROGRESS_PAIRS = 1e9
PROGRESS_CHUNKS = 20

#: peak bytes of :func:`analyse` per point and per zero-BC wavevector (measured, with a
#: margin: see :func:`memory_estimate`)
BYTES_PER_POINT = 200
BYTES_PER_VECTOR = 100

#: finufft upsampling factor for eps >= FINE_EPS: 1.25 keeps the fine grids 2.6 times
#: smaller than the default 2, measured 4-10 times faster on large grids at equal error;
#: below FINE_EPS its kernel would need more than finufft's 16 points, so 2 is used
UPSAMPFAC = 1.25
FINE_EPS = 1e-8

#: cost model of one finufft type-3 call in units of one fine-grid point (measured with
#: finufft 2.5, upsampfac 1.25, eps 1e-6, one core: ~7e-3 s per call, ~9e-8 s per source
#: point and per grid point): a fixed part plus a part per source point
CALL_COST = 8.0e4
SOURCE_COST = 1.0


# ---------------------------------------------------------------------------
# Bessel J0 for numba (Cephes j0.c coefficients; absolute error ~1e-16)
# ---------------------------------------------------------------------------
_RP = np.array([-4.79443220978201773821E9, 1.95617491946556577543E12,
                -2.49248344360967716204E14, 9.70862251047306323952E15])
_RQ = np.array([1.0, 4.99563147152651017219E2, 1.73785401676374683123E5,
                4.84409658339962045305E7, 1.11855537045356834862E10,
                2.11277520115489217587E12, 3.10518229857422583814E14,
                3.18121955943204943306E16, 1.71086294081043136091E18])
_PP = np.array([7.96936729297347051624E-4, 8.28352392107440799803E-2,
                1.23953371646414299388E0, 5.44725003058768775090E0,
                8.74716500199817011941E0, 5.30324038235394892183E0,
                9.99999999999999997821E-1])
_PQ = np.array([9.24408810558863637013E-4, 8.56288474354474431428E-2,
                1.25352743901058953537E0, 5.47097740330417105182E0,
                8.76190883237069594232E0, 5.30605288235394617618E0,
                1.00000000000000000218E0])
_QP = np.array([-1.13663838898469149931E-2, -1.28252718670509318512E0,
                -1.95539544257735972385E1, -9.32060152123768231369E1,
                -1.77681167980488050595E2, -1.47077505154951170175E2,
                -5.14105326766599330220E1, -6.05014350600728481186E0])
_QQ = np.array([1.0, 6.43178256118178023184E1, 8.56430025976980587198E2,
                3.88240183605401609683E3, 7.24046774195652478189E3,
                5.93072701187316984827E3, 2.06209331660327847417E3,
                2.42005740240291393179E2])
_DR1 = 5.78318596294678452118E0
_DR2 = 3.04712623436620863991E1


@njit(cache=True, inline="always")
def _polevl(x, c):
    s = c[0]
    for i in range(1, c.shape[0]):
        s = s * x + c[i]
    return s


@njit(cache=True)
def j0(x):
    """Bessel function J0(x) (Cephes algorithm), callable from numba code."""
    x = abs(x)
    if x <= 5.0:
        z = x * x
        if x < 1.0e-5:
            return 1.0 - z / 4.0
        return (z - _DR1) * (z - _DR2) * _polevl(z, _RP) / _polevl(z, _RQ)
    w = 5.0 / x
    z = 25.0 / (x * x)
    p = _polevl(z, _PP) / _polevl(z, _PQ)
    qq = _polevl(z, _QP) / _polevl(z, _QQ)
    xn = x - 0.78539816339744830962
    p = p * math.cos(xn) - w * qq * math.sin(xn)
    return p * 0.79788456080286535588 / math.sqrt(x)


# ---------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------
def _check_positions(positions, bc):
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
        raise ConfigError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ConfigError("positions must be finite")
    if bc == "periodic" and (pos.min() < 0.0 or pos.max() >= 1.0):
        raise ConfigError("positions must lie in [0, 1)^2 for bc = 'periodic'")
    return pos


def _check_grid(name, values, low, *, strict_increasing=True, low_open=True):
    v = np.ascontiguousarray(values, dtype=np.float64).ravel()
    if v.size == 0:
        raise ConfigError(f"{name} must hold at least one value")
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"{name} must be finite")
    bad = v <= low if low_open else v < low
    if np.any(bad):
        rel = ">" if low_open else ">="
        raise ConfigError(f"{name} values must be {rel} {low}; got min {v.min()!r}")
    if strict_increasing and np.any(np.diff(v) <= 0):
        raise ConfigError(f"{name} must be strictly increasing")
    return v


SIGMA_R = {"gap": 0.25}
SIGMA_R_RANDOM = 0.2


def default_sigma_r(protocol: str) -> float:
    """The study's smoothing width for a packing of ``protocol`` (its ``protocol`` attribute)."""
    return SIGMA_R.get(protocol, SIGMA_R_RANDOM)


def log_grid(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` log-spaced values from ``lo`` to ``hi`` inclusive, shape (n,)."""
    lo = check_range("grid minimum", lo, 0.0, np.inf)
    hi = check_range("grid maximum", hi, lo, np.inf)
    if int(n) != n or n < 2:
        raise ConfigError(f"number of grid points = {n!r} must be an integer >= 2")
    return np.geomspace(lo, hi, int(n))


# ---------------------------------------------------------------------------
# exact references
# ---------------------------------------------------------------------------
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
    pos = _check_positions(positions, "zero")
    q = _check_grid("q", q, 0.0, strict_increasing=False, low_open=False)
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
    pos = _check_positions(positions, "zero")
    qv = np.ascontiguousarray(qvec, dtype=np.float64).reshape(-1, 2)
    return _direct_kernel(pos, np.ascontiguousarray(qv[:, 0]), np.ascontiguousarray(qv[:, 1]))


# ---------------------------------------------------------------------------
# fast |rho_q|^2 on rings of wavevectors (chunked type-3 NUFFT)
# ---------------------------------------------------------------------------
def _upsampling(eps):
    """finufft upsampling factor and its kernel width (points per dimension) for ``eps``."""
    if eps >= FINE_EPS:
        sigma = UPSAMPFAC
        w = math.ceil(-math.log(eps) / (math.pi * math.sqrt(1.0 - 1.0 / sigma)))
    else:
        sigma = 2.0
        w = math.ceil(-math.log10(eps)) + 1
    return sigma, max(2, min(16, w))


def _nf(X, S, sigma, w):
    """Fine-grid size per dimension finufft type 3 needs for half-widths X, S."""
    return 2.0 * sigma * X * S / np.pi + w + 2


def _arc_grid(lo, hi, a, X, sigma, w):
    """Fine grid of one call holding the arcs of angle pi/a of rings in [lo, hi]."""
    if a == 1:
        return _nf(X, hi, sigma, w) * _nf(X, hi / 2, sigma, w)
    half = math.pi / (2 * a)
    return _nf(X, (hi - lo * math.cos(half)) / 2, sigma, w) * _nf(X, hi * math.sin(half), sigma, w)


def _arc_partition(angle, a):
    """Split wavevectors at angles in [0, pi] into a arcs of width pi/a.

    Returns ``order, bounds``: arc j holds ``order[bounds[j]:bounds[j+1]]``.
    Every vector lies in exactly one arc; comparing angles with computed arc
    edges instead would drop (or repeat) vectors that rounding puts on the
    wrong side of an edge.
    """
    arc = np.minimum((angle * (a / math.pi)).astype(np.int64), a - 1)
    order = np.argsort(arc, kind="stable")
    return order, np.searchsorted(arc[order], np.arange(a + 1))


def _rho_sq_rings(pos, rings, eps, grid_budget, nthreads):
    """|rho|^2 / N for wavevectors grouped in rings.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    rings : list of (qx, qy) arrays
        Wavevectors of each ring (all in the upper half plane), 1/box.

    Returns
    -------
    list of ndarray
        |rho|^2 / N per wavevector of each ring.

    A ring is split into arcs of angle pi/a (a a power of two) and the
    sources are rotated so that each arc is centred on the +x axis, which
    keeps its bounding box thin. a and the grouping of consecutive rings
    into one call minimise a cost model, in units of one fine-grid point,
    sum over calls of (CALL_COST + N * SOURCE_COST + grid points), with no
    call above ``grid_budget`` grid points: each call pays for spreading all
    N sources, so high rings want few large arcs, while the grid grows with
    the arc's bounding box.
    """
    import finufft

    n = pos.shape[0]
    centre = 0.5 * (pos.min(axis=0) + pos.max(axis=0))
    p0 = pos - centre
    c = np.ones(n, dtype=np.complex128)
    sigma, w = _upsampling(eps)
    opts = {"eps": eps, "isign": -1, "nthreads": int(nthreads), "upsampfac": sigma}
    # distance from the centre bounds the half-width in every rotated frame
    X = float(np.sqrt((p0**2).sum(axis=1)).max()) + 1e-12
    src = CALL_COST + n * SOURCE_COST

    qmax = [float(np.hypot(qx, qy).max()) for qx, qy in rings]
    qmin = [float(np.hypot(qx, qy).min()) for qx, qy in rings]
    n_arc = []
    for k in range(len(rings)):
        best = None
        a = 1
        while a <= 4096:
            g = _arc_grid(qmin[k], qmax[k], a, X, sigma, w)
            if g <= grid_budget:
                cost = a * (src + g)
                if best is None or cost < best[0]:
                    best = (cost, a)
                elif best is not None:
                    break
            a *= 2
        n_arc.append(best[1] if best else 4096)

    out = [np.full(qx.shape[0], np.nan) for qx, _ in rings]
    angle = [np.arctan2(qy, qx) for qx, qy in rings]
    k = 0
    while k < len(rings):
        a = n_arc[k]
        groups = [[k]]
        k += 1
        while k < len(rings) and n_arc[k] == a:
            g0 = groups[-1]
            merged = _arc_grid(qmin[g0[0]], qmax[k], a, X, sigma, w)
            apart = (src + _arc_grid(qmin[g0[0]], qmax[g0[-1]], a, X, sigma, w)
                     + src + _arc_grid(qmin[k], qmax[k], a, X, sigma, w))
            if merged <= grid_budget and src + merged <= apart:
                g0.append(k)
            else:
                groups.append([k])
            k += 1
        members, bounds = {}, {}
        for grp in groups:
            for kk in grp:
                members[kk], bounds[kk] = _arc_partition(angle[kk], a)
        for j in range(a):
            theta_c = (j + 0.5) * math.pi / a if a > 1 else 0.0
            ct, st = math.cos(theta_c), math.sin(theta_c)
            # sources rotated by -theta_c: q.r is unchanged when both rotate
            x = ct * p0[:, 0] + st * p0[:, 1]
            y = -st * p0[:, 0] + ct * p0[:, 1]
            for grp in groups:
                sel = [(kk, members[kk][bounds[kk][j]:bounds[kk][j + 1]]) for kk in grp]
                sx = np.concatenate([ct * rings[kk][0][i] + st * rings[kk][1][i] for kk, i in sel])
                if sx.size == 0:
                    continue
                sy = np.concatenate([-st * rings[kk][0][i] + ct * rings[kk][1][i] for kk, i in sel])
                f = finufft.nufft2d3(x, y, c, sx, sy, **opts)
                val = (f.real**2 + f.imag**2) / n
                o = 0
                for kk, i in sel:
                    out[kk][i] = val[o:o + i.size]
                    o += i.size
    if any(np.isnan(v).any() for v in out):
        raise RuntimeError("internal error: a wavevector was assigned to no NUFFT call")
    return out


def polar_angles(q, d_max) -> np.ndarray:
    """Angles per |q| on [0, pi) that make the trapezoid angular mean exact.

    Parameters
    ----------
    q : ndarray, shape (nq,)
        Wavenumbers, 1/box.
    d_max : float
        Upper bound of the pair distances, box units.

    Returns
    -------
    ndarray of int, shape (nq,)
    """
    x = np.asarray(q, dtype=np.float64) * float(d_max)
    return np.maximum(2, np.ceil((x + ANGLE_C * np.cbrt(x) + ANGLE_B) / 2.0)).astype(np.int64)


def structure_factor_zero(positions, q, *, eps=1e-6, grid_budget=GRID_BUDGET,
                          nthreads=1):
    """S(q) of a finite point set (zero BC) by NUFFT on an exact polar grid.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Points, box units.
    q : ndarray, shape (nq,)
        Wavenumbers >= 0, 1/box, strictly increasing.
    eps : float
        finufft tolerance (relative error of each rho_q), 1e-15 < eps < 1e-1.
    grid_budget : int
        Largest fine grid of one NUFFT call (memory ~ 16 bytes per point).
    nthreads : int
        Threads finufft may use (default 1: its threading pays only for
        large N and is badly hurt by a loaded machine).

    Returns
    -------
    S : ndarray, shape (nq,)
        Angular mean of |rho_q|^2 / N, equal to the Debye sum.
    nvec : ndarray of int, shape (nq,)
        Angles used on [0, pi) per q.
    """
    pos = _check_positions(positions, "zero")
    q = _check_grid("q", q, 0.0, low_open=False)
    eps = check_range("eps", eps, 1e-15, 1e-1)
    d_max = float(np.hypot(*(pos.max(axis=0) - pos.min(axis=0))))
    M = polar_angles(q, d_max)
    rings = []
    for qk, mk in zip(q, M):
        th = (np.arange(mk) + 0.5) * (np.pi / mk)
        rings.append((qk * np.cos(th), qk * np.sin(th)))
    vals = _rho_sq_rings(pos, rings, eps, grid_budget, nthreads)
    return np.array([v.mean() for v in vals]), M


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
    edges = np.asarray(shell_edges(_check_grid("q", q, 0.0)), dtype=np.float64) / (2 * np.pi)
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

    pos = _check_positions(positions, "periodic")
    q = _check_grid("q", q, 0.0)
    eps = check_range("eps", eps, 1e-15, 1e-1)
    if int(max_vectors) != max_vectors or max_vectors < 1:
        raise ConfigError(f"max_vectors = {max_vectors!r} must be an integer >= 1")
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
                             upsampfac=_upsampling(eps)[0])
        nx, ny = _half_plane_modes(nmax)
        power = np.abs(f[nx + modes // 2, ny + modes // 2]) ** 2 / n
        shell = np.searchsorted(edges, 2 * np.pi * m * np.hypot(nx, ny), side="right") - 1
        mine = np.isin(shell, shells)
        total += np.bincount(shell[mine], weights=power[mine], minlength=q.size + 1)[:q.size]
        nvec += np.bincount(shell[mine], minlength=q.size + 1)[:q.size]
    with np.errstate(invalid="ignore", divide="ignore"):
        S = np.where(nvec > 0, total / np.maximum(nvec, 1), np.nan)
    return S, nvec


def structure_factor(positions, q, bc, **kwargs):
    """S(q) for either boundary condition; see :func:`structure_factor_zero`
    and :func:`structure_factor_periodic` (same arguments and returns)."""
    check_bc(bc)
    if bc == "zero":
        return structure_factor_zero(positions, q, **kwargs)
    return structure_factor_periodic(positions, q, **kwargs)


# ---------------------------------------------------------------------------
# mass-radius relation
# ---------------------------------------------------------------------------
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


def _check_r(r, bc):
    r = _check_grid("r", r, 0.0)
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
    pos = _check_positions(positions, bc)
    r = _check_r(r, bc)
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
    """M(r) by visiting all N(N-1)/2 pairs (O(N^2) reference); as :func:`mass_radius`."""
    check_bc(bc)
    pos = _check_positions(positions, bc)
    r = _check_r(r, bc)
    nb = 4 * numba.get_num_threads()
    hist = _all_pairs_count(pos, r * r, bc == "periodic", nb)
    return 1.0 + 2.0 * np.cumsum(hist[:-1]) / pos.shape[0]


# ---------------------------------------------------------------------------
# log-normal smoothing and trial statistics
# ---------------------------------------------------------------------------
def lognormal_nodes(sigma_r: float, order: int = 24):
    """Gauss-Hermite nodes x_i and weights w_i of the log-normal weight p(x).

    p(x) has mean 1 and relative standard deviation ``sigma_r``
    (s^2 = ln(1 + sigma_r^2), ln x ~ Normal(-s^2/2, s^2)), so that
    integral p(x) f(x) dx ~= sum_i w_i f(x_i).

    Returns
    -------
    x, w : ndarray, shape (order,)
    """
    sigma_r = check_range("sigma_r", sigma_r, 0.0, 10.0)
    if int(order) != order or order < 2:
        raise ConfigError(f"order = {order!r} must be an integer >= 2")
    s = math.sqrt(math.log1p(sigma_r**2))
    t, w = np.polynomial.hermite.hermgauss(int(order))
    return np.exp(math.sqrt(2.0) * s * t - 0.5 * s * s), w / math.sqrt(math.pi)


def lognormal_smooth(q, S, sigma_r: float, order: int | None = None) -> np.ndarray:
    """S_s(q) = integral p(x) S(q x) dx (docs/methods.md section 5).

    S(q x) between grid points is interpolated linearly in S against ln q. The
    smoothing is then linear in S (it commutes with the mean over trials) and
    unbiased for noisy S: a periodic shell holding a few lattice vectors has
    exponentially distributed |rho_q|^2, whose logarithm is biased low, so
    interpolating ln S would lower S where shells are thin (low q) and the
    fitted alpha with it. On a log-spaced grid the interpolation error of a
    power law is the same factor at every q (about (dlnq alpha)^2 / 8), so the
    exponent is kept exactly. S of a finite packing fluctuates from one grid q
    to the next (on the scale 2 pi / box), so the Gauss-Hermite rule must
    sample the interpolant about as densely as the grid, not just resolve the
    smooth weight: by default its order is (pi s / dlnq)^2 (node spacing in
    ln q about the grid spacing dlnq), between 24 and 250. Beyond the grid the
    end values are held, so the
    first and last points within a factor ~exp(3 s) of the grid ends feel the
    extrapolation (:func:`analyse` pads the low end of the grid; at the top of
    the default grid S ~ 1 and holding the end value is what a padding gives).

    Parameters
    ----------
    q : ndarray, shape (nq,)
        Strictly increasing, > 0.
    S : ndarray, shape (nq,) or (..., nq)
        Positive values (NaNs are skipped in the interpolation).
    sigma_r : float
        Relative width of the weight, 0 < sigma_r < 10.
    order : int, optional
        Gauss-Hermite order (default: from the grid spacing, see above).

    Returns
    -------
    ndarray, same shape as ``S``
    """
    q = _check_grid("q", q, 0.0)
    S = np.asarray(S, dtype=np.float64)
    if order is None:
        s = math.sqrt(math.log1p(check_range("sigma_r", sigma_r, 0.0, 10.0) ** 2))
        dl = math.log(q[-1] / q[0]) / max(q.size - 1, 1)
        order = int(min(250, max(24, math.ceil((math.pi * s / dl) ** 2)))) if dl > 0 else 24
    x, w = lognormal_nodes(sigma_r, order)
    lq = np.log(q)
    out = np.empty_like(S)
    for idx in np.ndindex(S.shape[:-1]):
        s = S[idx]
        ok = np.isfinite(s) & (s > 0)
        if ok.sum() < 2:
            out[idx] = np.nan
            continue
        sk = s[ok]
        lqk = lq[ok]
        acc = np.zeros(q.size)
        for xi, wi in zip(x, w):
            acc += wi * np.interp(lq + math.log(xi), lqk, sk)
        acc[~np.isfinite(s)] = np.nan
        out[idx] = acc
    return out


def trial_spread(values) -> np.ndarray:
    """Standard deviation over trials (ddof = 1): the spread of per-trial values.

    Parameters
    ----------
    values : ndarray, shape (ntrials, ...)

    Returns
    -------
    ndarray, shape ``values.shape[1:]``
        NaN for one trial (a spread is not defined), and wherever a trial is NaN.
    """
    v = _trials(values)
    if v.shape[0] < 2:
        return np.full(v.shape[1:], np.nan)
    return v.std(axis=0, ddof=1)


def trial_mean(values) -> tuple[np.ndarray, np.ndarray]:
    """Mean over trials and its standard error: fracpack's one rule for trials.

    Used for curves, pore parameters and every table and figure: the mean is
    the plain mean (a NaN in any trial makes that entry NaN, so a quantity is
    reported only when every trial has it); the standard error is
    :func:`trial_spread` / sqrt(ntrials), NaN for one trial (not defined;
    tables then show the value without an error and say so).

    Parameters
    ----------
    values : ndarray, shape (ntrials, ...)
        E.g. curves (ntrials, n) or per-trial parameters (ntrials, nparams).

    Returns
    -------
    mean, stderr : ndarray, shape ``values.shape[1:]``
    """
    v = _trials(values)
    return v.mean(axis=0), trial_spread(v) / math.sqrt(v.shape[0])


def _trials(values) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if v.ndim < 1 or v.shape[0] < 1:
        raise ConfigError(f"per-trial values must have shape (ntrials >= 1, ...), got {v.shape}")
    return v


# ---------------------------------------------------------------------------
# one packing -> its curves
# ---------------------------------------------------------------------------
def memory_estimate(n: int, q, r, bc: str, *, d_max: float, max_vectors: int = 20000) -> int:
    """Peak bytes of :func:`analyse` for n points on the grids q (padded) and r, box units.

    Per point ``BYTES_PER_POINT`` (copies of the positions, the cell list, the NUFFT's
    sources); zero BC: ``BYTES_PER_VECTOR`` per wavevector of the polar grid and the
    largest fine grid; periodic BC: the largest mode grid of one stride; the pair
    counter's histograms (``8 * threads`` blocks of ``HIST_COPIES`` bins per r).
    """
    q = np.asarray(q, dtype=np.float64)
    if bc == "zero":
        wave = BYTES_PER_VECTOR * float(np.sum(polar_angles(q, d_max))) + 16.0 * GRID_BUDGET
    else:
        edges = shell_edges(q)
        stride = shell_strides(edges, int(max_vectors))
        wave = 0.0
        for m in np.unique(stride):
            nmax = math.floor(edges[np.flatnonzero(stride == m)[-1] + 1] / (2 * np.pi * m)) + 1
            # the complex mode grid, and the integer mode arrays of the half plane
            wave = max(wave, 16.0 * (2 * nmax + 2) ** 2 + 64.0 * (nmax + 1) * (2 * nmax + 1))
    hist = 8.0 * numba.get_num_threads() * (np.size(r) + 1) * HIST_COPIES * 8
    return int(n * BYTES_PER_POINT + wave + hist + 64.0 * (q.size + np.size(r)))


def analyse(positions, radii, bc, *, qR, rR, sigma_r, eps=1e-6, max_vectors=20000,
            order=None, nthreads=1) -> dict:
    """S(q), smoothed S(q) and M(r) of one packing on grids given in units of R.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
    radii : ndarray, shape (N,)
        Box units; R = radii.max() sets the grid units.
    bc : {"zero", "periodic"}
    qR : ndarray, shape (nq,)
        q*R values (strictly increasing, > 0, log-spaced for the smoothing pad).
    rR : ndarray, shape (nr,)
        r/R values.
    sigma_r : float
        Log-normal smoothing width.
    eps, max_vectors : float, int
        NUFFT tolerance; periodic BC: vector budget per shell.
    order : int, optional
        Quadrature order of the smoothing (default: :func:`lognormal_smooth`'s).
    nthreads : int
        Threads of the zero-BC NUFFT. The periodic one runs on one thread: with more,
        finufft adds its sub-grids in a varying order and S changes between runs.

    Returns
    -------
    dict
        ``qR``, ``rR`` (the grids as given), ``q`` (1/box), ``S``, ``S_smooth``,
        ``S_count`` (wavevectors per q), ``S_defined`` (bool: S has a value at q; False
        where a periodic shell holds no lattice vector, :data:`UNDEFINED_PERIODIC`, and S
        and S_smooth are NaN there), ``r`` (box units), ``M``, and ``R``.
    """
    check_bc(bc)
    R = float(np.max(radii))
    qR = _check_grid("qR", qR, 0.0)
    rR = _check_grid("rR", rR, 0.0)
    q = qR / R
    r = rR * R
    # pad the low end of the q grid so the smoothing window (+-4 s in ln x) sees
    # computed values; the top is not padded (the cost grows like q there and S ~ 1,
    # so the held end value is what a padding would give)
    s = math.sqrt(math.log1p(check_range("sigma_r", sigma_r, 0.0, 10.0) ** 2))
    npad = 0
    if q.size >= 2:
        dl = math.log(q[-1] / q[0]) / (q.size - 1)
        npad = int(math.ceil(4 * s / dl))
    k = np.arange(1, npad + 1)
    qf = np.concatenate([q[0] * np.exp(-dl * k[::-1]) if npad else [], q])
    pos = _check_positions(positions, bc)
    d_max = float(np.hypot(*(pos.max(axis=0) - pos.min(axis=0))))
    estimate = memory_estimate(pos.shape[0], qf, r, bc, d_max=d_max, max_vectors=max_vectors)
    check_memory(f"N = {pos.shape[0]} points with nq = {q.size}, nr = {r.size}", estimate,
                 "S(q) wavevectors, M(r) histograms and the points' copies",
                 "lower structure.nq, structure.qR_max or structure.nr, or use fewer threads")
    kw = {"eps": eps}
    if bc == "periodic":
        kw["max_vectors"] = max_vectors
    else:
        kw["nthreads"] = nthreads
    t0 = time.perf_counter()
    Sf, nf = structure_factor(positions, qf, bc, **kw)
    Ssf = lognormal_smooth(qf, Sf, sigma_r, order)
    t1 = time.perf_counter()
    log.info("S(q): %d q values (%d padding), %d wavevectors, %.1f s", q.size, qf.size - q.size,
             int(nf.sum()), t1 - t0)
    M = mass_radius(positions, r, bc)
    log.info("M(r): %d r values up to %.4g box, %.1f s", r.size, r[-1], time.perf_counter() - t1)
    sel = slice(npad, npad + q.size)
    return {"qR": qR, "rR": rR, "q": q, "S": Sf[sel], "S_smooth": Ssf[sel],
            "S_count": nf[sel], "S_defined": nf[sel] > 0, "r": r, "M": M, "R": R}


def defined_q(curves: dict) -> np.ndarray:
    """Where a curves file's S has a value: its ``S_defined``, else (files written before
    the flag) where S is finite."""
    if "S_defined" in curves:
        return np.asarray(curves["S_defined"], dtype=bool)
    return np.isfinite(np.asarray(curves["S"], dtype=np.float64))


def average_trials(trials) -> dict:
    """Trial means, standard errors and stacked per-trial curves of one case.

    Parameters
    ----------
    trials : sequence of dict
        Per-trial curves as written by ``fracpack structure``: ``qR``, ``rR``
        (common grids in units of R), ``q``, ``r``, ``S``, ``S_smooth``, ``M``.

    Returns
    -------
    dict
        ``qR``, ``rR``; ``S_defined`` (where S has a value in every trial); ``q`` and
        ``r`` averaged over trials (equal for trials of equal R); ``S``, ``S_smooth``, ``M`` (means) with ``S_err``,
        ``S_smooth_err``, ``M_err`` (standard errors, see :func:`trial_mean`) and
        ``S_trials``, ``S_smooth_trials``, ``M_trials`` of shape (ntrials, n).

    Raises
    ------
    ConfigError
        If the trials' qR or rR grids differ.
    """
    trials = list(trials)
    if not trials:
        raise ConfigError("average_trials needs at least one trial")
    for key in ("qR", "rR"):
        ref = np.asarray(trials[0][key])
        for k, t in enumerate(trials[1:], start=1):
            if np.asarray(t[key]).shape != ref.shape or not np.allclose(t[key], ref, rtol=1e-12):
                raise ConfigError(f"trial {k} has a different {key} grid than trial 0")
    defined = np.logical_and.reduce([defined_q(t) for t in trials])
    out = {"qR": np.asarray(trials[0]["qR"]), "rR": np.asarray(trials[0]["rR"]),
           "S_defined": defined,
           "q": np.mean([t["q"] for t in trials], axis=0),
           "r": np.mean([t["r"] for t in trials], axis=0)}
    for key in ("S", "S_smooth", "M"):
        stack = np.array([t[key] for t in trials], dtype=np.float64)
        out[key], out[key + "_err"] = trial_mean(stack)
        out[key + "_trials"] = stack
    return out
