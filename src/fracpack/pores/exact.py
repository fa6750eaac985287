"""Exact continuum pores: the local maxima of the Euclidean clearance of a packing.

Circles tangent to three generators (disks and, for zero BC, the four walls): the
vertices of the additively weighted Voronoi diagram; see :func:`exact_pores`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..disks import ConfigError, check_bc, check_range
from .metrics import _check_disks

log = logging.getLogger(__name__)


#: the walls of bc = "zero" in the order of their codes -1, -2, -3, -4 in ExactPores.disks
WALLS = ("x = 0", "x = 1", "y = 0", "y = 1")


@njit(cache=True, inline="always")
def _wall_line(w):
    # Wall w (index into WALLS) as the tangency condition n.p - rho = d, with n
    # its inward unit normal: rho is the distance of p from the wall line.
    if w == 0:
        return 1.0, 0.0, 0.0
    if w == 1:
        return -1.0, 0.0, -1.0
    if w == 2:
        return 0.0, 1.0, 0.0
    return 0.0, -1.0, -1.0


@njit(cache=True)
def _cell_range(lo, hi, G, periodic):
    # Grid cells [c0, c1] covering [lo, hi]; periodic: indices are taken mod G
    # by the caller; walls: clamped to the square's cells.
    c0 = int(math.floor(lo * G))
    c1 = int(math.floor(hi * G))
    if periodic:
        return c0, min(c1, c0 + G - 1)
    return max(c0, 0), min(c1, G - 1)


@njit(cache=True)
def _build_grid(positions, radii, G, periodic):
    # Uniform G x G grid over the square; every disk is listed in each cell its
    # bounding box touches, so a circle overlapping a disk shares a cell with it.
    N = radii.shape[0]
    counts = np.zeros(G * G + 1, dtype=np.int64)
    for pas in range(2):
        if pas == 1:
            offsets = np.cumsum(counts)
            items = np.empty(offsets[-1], dtype=np.int64)
            fillp = offsets[:-1].copy()
        for k in range(N):
            x0, x1 = _cell_range(positions[k, 0] - radii[k], positions[k, 0] + radii[k], G,
                                 periodic)
            y0, y1 = _cell_range(positions[k, 1] - radii[k], positions[k, 1] + radii[k], G,
                                 periodic)
            for cy in range(y0, y1 + 1):
                for cx in range(x0, x1 + 1):
                    c = (cy % G) * G + (cx % G)
                    if pas == 0:
                        counts[c + 1] += 1
                    else:
                        items[fillp[c]] = k
                        fillp[c] += 1
    return offsets, items


@njit(cache=True)
def _clearance_ok(x, y, rho, positions, radii, offsets, items, G, tol, periodic):
    # True when no disk, and (walls) no wall, comes closer than rho - tol to (x, y).
    if not periodic and min(min(x, 1.0 - x), min(y, 1.0 - y)) < rho - tol:
        return False
    x0, x1 = _cell_range(x - rho, x + rho, G, periodic)
    y0, y1 = _cell_range(y - rho, y + rho, G, periodic)
    for cy in range(y0, y1 + 1):
        for cx in range(x0, x1 + 1):
            c = (cy % G) * G + (cx % G)
            for t in range(offsets[c], offsets[c + 1]):
                k = items[t]
                dx = x - positions[k, 0]
                dy = y - positions[k, 1]
                if periodic:
                    dx -= round(dx)
                    dy -= round(dy)
                gap = math.sqrt(dx * dx + dy * dy) - radii[k]
                if gap < rho - tol:
                    return False
    return True


@njit(cache=True)
def _apollonius(g, c, radii):
    # Circles externally tangent to three generators: g[v] < N is disk g[v]
    # with centre c[v] (all in one unwrapped frame), g[v] >= N wall g[v] - N.
    # Unknowns q = (x, y, rho), x and y relative to a reference disk (centre o,
    # radius r0). Each other disk minus the reference gives a linear equation
    # 2 c'.p' + 2 (r - r0) rho = |c'|^2 - r^2 + r0^2, each wall one
    # n.p' - rho = d - n.o; the two planes meet in the line q0 + t w, and the
    # reference's |p'|^2 = (rho + r0)^2 is a quadratic in t. Unlike solving for
    # p(rho), this has no singular case for collinear centres or for two disks
    # in line with a wall normal. Rows (x, y, rho, is_max), NaN where none;
    # is_max: the directions from the centre to the three tangency points
    # surround it (0 inside their triangle), so the clearance falls every way.
    N = radii.shape[0]
    out = np.full((2, 4), np.nan)
    ref = -1
    for v in range(3):
        if g[v] < N:
            ref = v
            break
    if ref < 0:
        return out                  # three walls: the inscribed circle, see exact_pores
    ox, oy = c[ref, 0], c[ref, 1]
    r0 = radii[g[ref]]
    a = np.empty((2, 3))
    b = np.empty(2)
    m = 0
    for v in range(3):
        if v == ref:
            continue
        if g[v] < N:
            px, py, rv = c[v, 0] - ox, c[v, 1] - oy, radii[g[v]]
            a[m, 0], a[m, 1], a[m, 2] = 2.0 * px, 2.0 * py, 2.0 * (rv - r0)
            b[m] = px * px + py * py - rv * rv + r0 * r0
        else:
            nx, ny, d = _wall_line(g[v] - N)
            a[m, 0], a[m, 1], a[m, 2] = nx, ny, -1.0
            b[m] = d - nx * ox - ny * oy
        m += 1
    wx = a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]
    wy = a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]
    wz = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    ww = wx * wx + wy * wy + wz * wz
    n0 = a[0, 0] ** 2 + a[0, 1] ** 2 + a[0, 2] ** 2
    n1 = a[1, 0] ** 2 + a[1, 1] ** 2 + a[1, 2] ** 2
    if ww <= 1e-28 * n0 * n1:                 # parallel planes: no line of solutions
        return out
    # q0 = (b0 (a1 x w) + b1 (w x a0)) / |w|^2 solves both planes
    q0x = (b[0] * (a[1, 1] * wz - a[1, 2] * wy) + b[1] * (wy * a[0, 2] - wz * a[0, 1])) / ww
    q0y = (b[0] * (a[1, 2] * wx - a[1, 0] * wz) + b[1] * (wz * a[0, 0] - wx * a[0, 2])) / ww
    q0z = (b[0] * (a[1, 0] * wy - a[1, 1] * wx) + b[1] * (wx * a[0, 1] - wy * a[0, 0])) / ww
    n = math.sqrt(ww)
    wx, wy, wz = wx / n, wy / n, wz / n
    sz = q0z + r0
    A = wx * wx + wy * wy - wz * wz
    B = 2.0 * (q0x * wx + q0y * wy - sz * wz)
    C = q0x * q0x + q0y * q0y - sz * sz
    roots = np.full(2, np.nan)
    if abs(A) < 1e-12:
        if B != 0.0:
            roots[0] = -C / B
    else:
        disc = B * B - 4.0 * A * C
        if disc >= 0.0:
            sq = math.sqrt(disc)
            q = -0.5 * (B + sq) if B >= 0.0 else -0.5 * (B - sq)
            roots[0] = q / A
            if q != 0.0:
                roots[1] = C / q
    ux = np.empty(3)
    uy = np.empty(3)
    for i in range(2):
        t = roots[i]
        rho = q0z + t * wz
        if not rho > 0.0:
            continue
        x, y = q0x + t * wx, q0y + t * wy
        for v in range(3):
            if g[v] < N:
                ux[v], uy[v] = c[v, 0] - ox - x, c[v, 1] - oy - y
            else:
                nx, ny, d = _wall_line(g[v] - N)
                ux[v], uy[v] = -nx, -ny
        s0 = ux[0] * uy[1] - uy[0] * ux[1]
        s1 = ux[1] * uy[2] - uy[1] * ux[2]
        s2 = ux[2] * uy[0] - uy[2] * ux[0]
        out[i, 0] = ox + x
        out[i, 1] = oy + y
        out[i, 2] = rho
        out[i, 3] = 1.0 if (s0 > 0 and s1 > 0 and s2 > 0) or (s0 < 0 and s1 < 0 and s2 < 0) \
            else 0.0
    return out


@njit(cache=True, parallel=True)
def _tangent_circles(tgen, tcen, positions, radii, offsets, items, G, periodic):
    # For each candidate triple of distinct generators (ids tgen[t], disk
    # centres tcen[t] in one unwrapped frame), the empty circles tangent to
    # the three: rows (x, y, rho, g0, g1, g2, is_max), NaN where there is none.
    M = tgen.shape[0]
    res = np.full((M, 2, 7), np.nan)
    for t in prange(M):
        sol = _apollonius(tgen[t], tcen[t], radii)
        for s in range(2):
            rho = sol[s, 2]
            if not rho > 0.0:
                continue
            x, y = sol[s, 0], sol[s, 1]
            if periodic:
                x -= math.floor(x)
                y -= math.floor(y)
            tol = 1e-9 * rho + 1e-14
            if _clearance_ok(x, y, rho, positions, radii, offsets, items, G, tol, periodic):
                res[t, s, 0] = x
                res[t, s, 1] = y
                res[t, s, 2] = rho
                for v in range(3):
                    res[t, s, 3 + v] = tgen[t, v]
                res[t, s, 6] = sol[s, 3]
    return res


@dataclass
class ExactPores:
    """Empty circles tangent to three generators of a packing.

    The generators are the disks and, for ``bc = "zero"``, the four wall
    lines of the unit square; the circles are the vertices of their additively
    weighted Voronoi diagram (the clearance, the distance to the nearest disk
    or wall, is the same to all three there).

    Attributes
    ----------
    centers : ndarray, shape (V, 2)
        Circle centres in the unit square.
    radii : ndarray, shape (V,)
        Circle radii (the clearance there), box units.
    disks : ndarray, shape (V, 3), int64
        The three tangent generators, sorted: a disk by its index 0..N-1, a
        wall by a negative code, -1 - (index in :data:`WALLS`): -1 is x = 0,
        -2 x = 1, -3 y = 0, -4 y = 1. The square's inscribed circle, tangent
        to all four walls (found only when no disk meets it), is one row
        with codes (-3, -2, -1).
    is_max : ndarray, shape (V,), bool
        Whether the centre lies inside the triangle of the three tangency
        points, i.e. is a local maximum of the clearance (a pore).
    n_disks : int
        N.
    bc : {"periodic", "zero"}
    inside : bool
        Zero BC: whether every disk lies wholly in the square (the
        precondition of the count in ``expected``).
    """

    centers: np.ndarray
    radii: np.ndarray
    disks: np.ndarray
    is_max: np.ndarray
    n_disks: int
    bc: str = "periodic"
    inside: bool = True

    @property
    def expected(self) -> int | None:
        """Vertices of the complete diagram of N disjoint disks, by Euler's formula.

        Periodic: 2N (torus). Zero BC: 2N + 2 (the plane, with the four wall
        regions meeting at one point at infinity); the inscribed circle of
        the square, where four generators meet, counts twice. None when a
        disk crosses a wall (its region then splits a wall's, and some
        vertices have zero or negative clearance): no count applies.
        """
        if self.bc == "periodic":
            return 2 * self.n_disks
        return 2 * self.n_disks + 2 if self.inside else None

    @property
    def complete(self) -> bool:
        """Whether the vertex count equals ``expected`` (False when that is None)."""
        if self.expected is None:
            return False
        four = int(np.sum(np.all(self.disks < 0, axis=1)))   # inscribed circle, degree 4
        return len(self.radii) + four == self.expected

    def pores(self) -> tuple[np.ndarray, np.ndarray]:
        """(centers, radii) of the local maxima: the continuum pore disks."""
        return self.centers[self.is_max], self.radii[self.is_max]


def _periodic_images(pts, margin):
    """Indices and shifts of the copies of ``pts`` (in [0,1)^2) within ``margin`` outside."""
    idx, shifts = [np.arange(len(pts))], [np.zeros((len(pts), 2))]
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            q = pts + (sx, sy)
            sel = np.nonzero((q[:, 0] > -margin) & (q[:, 0] < 1 + margin)
                             & (q[:, 1] > -margin) & (q[:, 1] < 1 + margin))[0]
            idx.append(sel)
            shifts.append(np.tile((sx, sy), (len(sel), 1)).astype(np.float64))
    return np.concatenate(idx), np.concatenate(shifts)


def _boundary_samples(radii, spacing, min_samples):
    """Disk index and offset from its centre of points ``spacing`` apart on every disk boundary."""
    N = len(radii)
    n = np.maximum(min_samples, np.ceil(2 * np.pi * radii / spacing)).astype(np.int64)
    disk = np.repeat(np.arange(N), n)
    start = np.cumsum(n) - n
    k = np.arange(disk.size) - np.repeat(start, n)
    ang = 2 * np.pi * k / n[disk]
    return disk, radii[disk, None] * np.column_stack([np.cos(ang), np.sin(ang)])


def _candidates(positions, radii, bc, spacing, min_samples):
    """Candidate generator triples and their disk centres, per triangulation.

    Two Delaunay triangulations: of the centres, and of points ``spacing``
    apart on every disk boundary. Periodic: with the images within a margin
    of the square, keeping triangles with a vertex in it. Zero BC: with
    points ``spacing`` apart on the four walls, labelled by wall (generator
    N + w), so that a triangle with points of two disks and one wall is a
    disk-disk-wall candidate, and so on. A triangle whose vertices belong to
    three distinct generators is a candidate.
    """
    from scipy.spatial import Delaunay

    N = len(radii)
    periodic = bc == "periodic"
    if not periodic:
        m = int(np.ceil(1.0 / spacing))
        s = (np.arange(m) + 0.5) / m
        zero, one = np.zeros(m), np.ones(m)
        wall_pts = np.concatenate([np.column_stack(xy) for xy in
                                   ((zero, s), (one, s), (s, zero), (s, one))])
        wall_gen = N + np.repeat(np.arange(4), m)
        ext = np.concatenate([positions, np.zeros((4, 2))])    # walls have no centre
    margin = min(0.5, 2.0 * float(radii.max()) + 4.0 * spacing)
    out = []
    for sampled in (False, True):
        if sampled:
            disk, offs = _boundary_samples(radii, spacing, min_samples)
        else:
            disk, offs = np.arange(N), np.zeros((N, 2))
        raw = positions[disk] + offs
        if periodic:
            wrapped = raw - np.floor(raw)
            centre = wrapped - offs                  # the disk centre seen from the point
            idx, shift = _periodic_images(wrapped, margin)
            tri = Delaunay(wrapped[idx] + shift).simplices
            d = disk[idx][tri]
            keep = (shift[tri] == 0).all(axis=2).any(axis=1)
            cen = (centre[idx] + shift)[tri]
        else:
            gen = np.concatenate([disk, wall_gen])
            tri = Delaunay(np.concatenate([raw, wall_pts])).simplices
            d = gen[tri]
            keep = (d < N).any(axis=1)               # three walls: see exact_pores
            cen = ext[d]
        keep &= (d[:, 0] != d[:, 1]) & (d[:, 1] != d[:, 2]) & (d[:, 0] != d[:, 2])
        out.append((np.ascontiguousarray(d[keep], dtype=np.int64),
                    np.ascontiguousarray(cen[keep])))
    return out


def _merge(found, res):
    """Append the valid rows of a ``_tangent_circles`` result, one per circle."""
    res = res.reshape(-1, 7)
    res = np.concatenate([found, res[np.isfinite(res[:, 2])]])
    trip = np.sort(res[:, 3:6].astype(np.int64), axis=1)
    # one circle per (triple, place): the two tangent circles of a triple differ in place
    key = np.column_stack([trip, np.round(res[:, 0:2] * 1e9).astype(np.int64) % 1_000_000_000])
    _, first = np.unique(key, axis=0, return_index=True)
    return res[np.sort(first)]


def _repair_triples(trip, N, n_gen):
    """Triples (i, j, l) for every pair (i, j) seen in only one vertex, l a neighbour.

    Generators are 0 .. n_gen - 1, disks below N. Pairs of two walls are
    skipped: two adjacent walls meet in a ray to infinity and share one
    vertex in a complete diagram.
    """
    pairs = np.sort(np.concatenate([trip[:, [0, 1]], trip[:, [1, 2]], trip[:, [0, 2]]]), axis=1)
    uniq, counts = np.unique(pairs, axis=0, return_counts=True)
    lone = uniq[(counts == 1) & (uniq[:, 0] < N)]
    if len(lone) == 0:
        return np.empty((0, 3), dtype=np.int64)
    # neighbour lists from the pairs seen so far (CSR)
    both = np.concatenate([uniq, uniq[:, ::-1]])
    both = both[np.argsort(both[:, 0], kind="stable")]
    start = np.searchsorted(both[:, 0], np.arange(n_gen + 1))
    out = []
    for i, j in lone:
        nb = np.union1d(both[start[i]:start[i + 1], 1], both[start[j]:start[j + 1], 1])
        nb = nb[(nb != i) & (nb != j)]
        out.append(np.column_stack([np.full(len(nb), i), np.full(len(nb), j), nb]))
    return np.ascontiguousarray(np.concatenate(out), dtype=np.int64)


def exact_pores(positions, radii, bc: str = "periodic", spacing: float | None = None,
                min_samples: int = 4) -> ExactPores:
    """Pixel-free pores: the local maxima of the clearance.

    The clearance of a point is its Euclidean distance to the nearest disk
    and, for ``bc = "zero"`` (hard walls: the packing fills the unit square,
    outside is mass), to the nearest of the four wall lines; periodic: to the
    nearest disk image on the unit torus. Its local maxima are centres of
    circles tangent to three generators (disks or walls). Candidate triples
    come from two Delaunay triangulations (of the centres, and of points
    ``spacing`` apart on every disk boundary; periodic: with images; walls:
    with points on the walls, see ``_candidates``); each triple's circles
    externally tangent to its three generators are computed in closed form
    (the Apollonius problem, with a wall x = 0 as the condition x = rho) and
    kept if no disk or wall intrudes (checked against all disks with a
    grid). A kept circle is exact; completeness is checked by counting
    (``ExactPores.complete``), after a repair pass on pairs of generators
    that share only one vertex.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
    radii : ndarray, shape (N,)
        Disjoint disks, box units; zero BC: centres in the closed unit
        square (disks may cross a wall, as after trimming, but then no
        completeness count applies).
    bc : {"periodic", "zero"}
    spacing : float, optional
        Boundary (and wall) sample spacing, box units; default twice the
        smallest radius.
    min_samples : int
        Samples on the smallest disks.

    Returns
    -------
    ExactPores
        ``disks`` codes walls as negative numbers (see :class:`ExactPores`).
    """
    periodic = check_bc(bc) == "periodic"
    positions, radii = _check_disks(positions, radii)
    N = len(radii)
    if periodic:
        positions = positions - np.floor(positions)
        if N < 3:
            raise ConfigError(f"N = {N} disks is outside the allowed range [3, inf) for "
                              "exact_pores with bc = 'periodic'")
    else:
        if N < 1:
            raise ConfigError("N = 0 disks is outside the allowed range [1, inf) for exact_pores")
        if positions.min() < 0.0 or positions.max() > 1.0:
            raise ConfigError("positions must lie in the unit square [0, 1]^2 for bc = 'zero'")
    if spacing is None:
        spacing = 2.0 * float(radii.min())
    spacing = check_range("spacing", spacing, 0, 0.5)
    inside = bool(np.all((positions - radii[:, None] >= 0.0)
                         & (positions + radii[:, None] <= 1.0)))
    n_gen = N if periodic else N + len(WALLS)
    G = int(np.clip(np.sqrt(N), 1, 2048))
    offsets, items = _build_grid(positions, radii, G, periodic)
    found = np.empty((0, 7))
    log.info("exact pores: %d disks, bc %s, boundary samples every %.3g box units", N, bc,
             spacing)
    for tgen, tcen in _candidates(positions, radii, bc, spacing, int(min_samples)):
        found = _merge(found, _tangent_circles(tgen, tcen, positions, radii, offsets, items, G,
                                               periodic))
    # Repair: every Voronoi edge (a pair of generators) joins two vertices, so
    # a pair seen once marks a missed vertex, tangent to that pair and to a
    # generator near them; try the neighbours of the pair as the third.
    ext = np.concatenate([positions, np.zeros((n_gen - N, 2))])
    for _ in range(20):
        tgen = _repair_triples(found[:, 3:6].astype(np.int64), N, n_gen)
        if len(tgen) == 0:
            break
        cen = ext[tgen]
        if periodic:
            rel = cen - cen[:, :1]
            cen = cen[:, :1] + rel - np.round(rel)
        before = len(found)
        found = _merge(found, _tangent_circles(tgen, np.ascontiguousarray(cen), positions, radii,
                                               offsets, items, G, periodic))
        log.info("exact pores: repair pass: %d triples tried, %d circles now",
                 len(tgen), len(found))
        if len(found) == before:
            break
    if not periodic and _clearance_ok(0.5, 0.5, 0.5, positions, radii, offsets, items, G,
                                      1e-9 * 0.5, False):
        # the inscribed circle touches all four walls; one row for the degree-4 vertex
        found = np.concatenate([found, [[0.5, 0.5, 0.5, N, N + 1, N + 2, 1.0]]])
    gen = found[:, 3:6].astype(np.int64)
    gen = np.where(gen >= N, N - 1 - gen, gen)               # walls -> -1 .. -4
    ex = ExactPores(centers=found[:, 0:2], radii=found[:, 2], disks=np.sort(gen, axis=1),
                    is_max=found[:, 6] > 0.5, n_disks=N, bc=bc, inside=periodic or inside)
    if ex.expected is None:
        log.warning("exact pores: a disk crosses a wall; the vertex count is not checked")
    log.info("exact pores: %d tangent circles (complete: %s, expected %s), %d local maxima",
             len(ex.radii), ex.complete, ex.expected, int(ex.is_max.sum()))
    return ex


