"""S(q) of a finite point set (zero BC): the exact angular mean by NUFFT on a polar grid.

S(q) = (1/N) <|sum_j exp(-i q.r_j)|^2>, the mean over directions, equals the Debye sum
S = 1 + (1/N) sum_{i != j} J0(q r_ij). It is computed by a type-3 NUFFT (finufft) on a
polar grid with, per |q|, M angles on [0, pi); M is chosen so that
2M >= x + 11 x**(1/3) + 8 with x = q * d_max (d_max the diagonal of the points'
bounding box). The trapezoid rule on the circle is exact up to the harmonic of order
2M, whose size is J_2M(x) < 1e-16, so the only error is the NUFFT tolerance ``eps``
(docs/methods.md section 5). Positions in box units, q in 1/box.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .grids import check_grid, check_positions
from .nufft import upsampling

#: margin of the angle rule 2M >= x + ANGLE_C * x**(1/3) + ANGLE_B (see module docstring)
ANGLE_C = 11.0
ANGLE_B = 8.0

#: default budget of fine-grid points per NUFFT call (sets how wavevectors are chunked)
GRID_BUDGET = 2**24

#: cost model of one finufft type-3 call in units of one fine-grid point (measured with
#: finufft 2.5, upsampfac 1.25, eps 1e-6, one core: ~7e-3 s per call, ~9e-8 s per source
#: point and per grid point): a fixed part plus a part per source point
CALL_COST = 8.0e4
SOURCE_COST = 1.0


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
    sigma, w = upsampling(eps)
    opts = {"eps": eps, "isign": -1, "nthreads": 1, "upsampfac": sigma}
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
    calls = []   # (arc centre angle, [(ring, indices of its vectors in the arc)]) per call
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
            for grp in groups:
                sel = [(kk, members[kk][bounds[kk][j]:bounds[kk][j + 1]]) for kk in grp]
                if sum(i.size for _, i in sel):
                    calls.append((theta_c, sel))

    def call(task):
        """|rho|^2 / N at one call's wavevectors, in the order of its selection."""
        theta_c, sel = task
        ct, st = math.cos(theta_c), math.sin(theta_c)
        # sources rotated by -theta_c: q.r is unchanged when both rotate
        x = ct * p0[:, 0] + st * p0[:, 1]
        y = -st * p0[:, 0] + ct * p0[:, 1]
        sx = np.concatenate([ct * rings[kk][0][i] + st * rings[kk][1][i] for kk, i in sel])
        sy = np.concatenate([-st * rings[kk][0][i] + ct * rings[kk][1][i] for kk, i in sel])
        f = finufft.nufft2d3(x, y, c, sx, sy, **opts)
        return (f.real**2 + f.imag**2) / n

    # each call runs finufft on one thread and depends on nothing but its task, so the
    # values are the same bits for any thread count (finufft's own threads add their
    # sub-grids in a varying order); the calls are independent and release the GIL
    if nthreads > 1:
        with ThreadPoolExecutor(max_workers=int(nthreads)) as pool:
            values = list(pool.map(call, calls))
    else:
        values = [call(task) for task in calls]
    for (_, sel), val in zip(calls, values):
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
        NUFFT calls run at once, each on one thread (finufft's own threads add
        their sub-grids in a varying order and spin at barriers, badly hurt by a
        loaded machine); S is the same bits for any value.

    Returns
    -------
    S : ndarray, shape (nq,)
        Angular mean of |rho_q|^2 / N, equal to the Debye sum.
    nvec : ndarray of int, shape (nq,)
        Angles used on [0, pi) per q.
    """
    pos = check_positions(positions, "zero")
    q = check_grid("q", q, 0.0, low_open=False)
    d_max = float(np.hypot(*(pos.max(axis=0) - pos.min(axis=0))))
    M = polar_angles(q, d_max)
    rings = []
    for qk, mk in zip(q, M):
        th = (np.arange(mk) + 0.5) * (np.pi / mk)
        rings.append((qk * np.cos(th), qk * np.sin(th)))
    vals = _rho_sq_rings(pos, rings, eps, grid_budget, nthreads)
    return np.array([v.mean() for v in vals]), M
