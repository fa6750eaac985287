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

from ..disks import check_bc, check_range
from ..errors import ConfigError
from .metrics import _check_disks
from .tangent import apollonius, wall_line

log = logging.getLogger(__name__)


#: the walls of bc = "zero" in the order of their codes -1, -2, -3, -4 in ExactPores.disks
WALLS = ("x = 0", "x = 1", "y = 0", "y = 1")


@njit(cache=True, inline="always")
def _min_image(dx, dy, periodic):
    """The offset (dx, dy) between two points, by minimum image in a periodic unit box."""
    if periodic:
        dx -= round(dx)
        dy -= round(dy)
    return dx, dy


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
                dx, dy = _min_image(x - positions[k, 0], y - positions[k, 1], periodic)
                gap = math.sqrt(dx * dx + dy * dy) - radii[k]
                if gap < rho - tol:
                    return False
    return True


@njit(cache=True, parallel=True)
def _tangent_circles(tgen, tcen, positions, radii, offsets, items, G, periodic):
    # For each candidate triple of distinct generators (ids tgen[t], disk
    # centres tcen[t] in one unwrapped frame), the empty circles tangent to
    # the three: rows (x, y, rho, g0, g1, g2, is_max), NaN where there is none.
    M = tgen.shape[0]
    res = np.full((M, 2, 7), np.nan)
    for t in prange(M):
        sol = apollonius(tgen[t], tcen[t], radii)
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


def _seed_triples(positions, radii, bc, spacing):
    """Candidate generator triples and their disk centres from one power triangulation.

    The power (weighted Delaunay) triangulation of the disks, the lower hull
    of the centres lifted to x^2 + y^2 - r^2, is close to the dual of the
    additively weighted diagram for dense packings. Periodic: with the
    images within a margin of the square, keeping triangles with a vertex in
    it; zero BC: with points ``spacing`` apart on the four walls (radius 0),
    labelled by wall (generator N + w), so that a triangle with two centres
    and a wall point is a disk-disk-wall candidate. A triangle whose vertices
    belong to three distinct generators is a candidate. The vertices these
    triples miss are found by following the diagram's edges.
    """
    from scipy.spatial import ConvexHull

    N = len(radii)
    if bc == "periodic":
        margin = min(0.5, float(radii.max()) + 4.0 / np.sqrt(N))
        idx, shift = _periodic_images(positions, margin)
        pts = positions[idx] + shift
        rr = radii[idx]
        gen = idx
    else:
        m = int(np.ceil(1.0 / spacing))
        s = (np.arange(m) + 0.5) / m
        zero, one = np.zeros(m), np.ones(m)
        wall_pts = np.concatenate([np.column_stack(xy) for xy in
                                   ((zero, s), (one, s), (s, zero), (s, one))])
        pts = np.concatenate([positions, wall_pts])
        rr = np.concatenate([radii, np.zeros(len(wall_pts))])
        gen = np.concatenate([np.arange(N), N + np.repeat(np.arange(4), m)])
    hull = ConvexHull(np.column_stack([pts, np.einsum("ij,ij->i", pts, pts) - rr**2]))
    tri = hull.simplices[hull.equations[:, 2] < 0.0]            # the lower hull
    d = gen[tri]
    if bc == "periodic":
        keep = (shift[tri] == 0).all(axis=2).any(axis=1)
        cen = pts[tri]
    else:
        keep = (d < N).any(axis=1)                   # three walls: see exact_pores
        cen = np.concatenate([positions, np.zeros((4, 2))])[d]    # walls have no centre
    keep &= (d[:, 0] != d[:, 1]) & (d[:, 1] != d[:, 2]) & (d[:, 0] != d[:, 2])
    return (np.ascontiguousarray(d[keep], dtype=np.int64), np.ascontiguousarray(cen[keep]))


@njit(cache=True, inline="always")
def _same_place(rho):
    # Centres of one circle, solved in two frames or generator orders, agree
    # to rounding magnified where a large disk meets small ones (1e-13 seen);
    # two vertices of a packing lie much farther apart.
    return 1e-9 + 1e-6 * rho


@njit(cache=True)
def _first_of_each_circle(rows, order, starts, periodic):
    # rows sorted into groups of equal triples by ``order`` (group g is
    # order[starts[g]:starts[g+1]]); keep a row unless an earlier row (in the
    # original order) of its group is the same circle: the two tangent
    # circles of a triple lie far apart, the same circle found twice agrees
    # to rounding.
    keep = np.ones(rows.shape[0], dtype=np.bool_)
    for g in range(starts.shape[0] - 1):
        for a in range(starts[g], starts[g + 1]):
            ra = order[a]
            for b in range(starts[g], starts[g + 1]):
                rb = order[b]
                if rb >= ra or not keep[rb]:
                    continue
                dx, dy = _min_image(rows[ra, 0] - rows[rb, 0], rows[ra, 1] - rows[rb, 1], periodic)
                tol = _same_place(max(rows[ra, 2], rows[rb, 2]))
                if abs(dx) <= tol and abs(dy) <= tol:
                    keep[ra] = False
                    break
    return keep


def _merge(found, res, periodic):
    """Append the valid rows of a ``_tangent_circles`` result, one per circle.

    Returns the rows ordered by their sorted triple (then by the order found):
    the result does not depend on which triples were tried first.
    """
    res = res.reshape(-1, 7)
    res = np.concatenate([found, res[np.isfinite(res[:, 2])]])
    if len(res) == 0:
        return res
    trip = np.sort(res[:, 3:6].astype(np.int64), axis=1)
    order = np.lexsort(trip.T[::-1])                  # stable: first found first
    t = trip[order]
    starts = np.flatnonzero(np.concatenate([[True], (t[1:] != t[:-1]).any(axis=1), [True]]))
    keep = _first_of_each_circle(res, order, starts, periodic)
    return res[order[keep[order]]]


def _odd_pairs(found, N):
    """Pairs of generators seen in an odd number of vertices: each vertex of them, and its third.

    Every Voronoi edge (a pair of generators) joins two vertices, so in a
    complete diagram a pair is seen twice per edge it has (two disks, or a
    disk and a wall, can share several edges: a small disk in the gap between
    them splits their border). An odd count marks an edge whose other end is
    missing; it is followed from each of the pair's vertices. Pairs of two
    walls are skipped: two adjacent walls meet in a ray to infinity and share
    one vertex in a complete diagram.

    Returns
    -------
    i, j, k, row : ndarray, shape (M,), int64
        The pair (i < j), the vertex's third generator and its row in ``found``.
    """
    g = found[:, 3:6].astype(np.int64)
    V = len(g)
    if V == 0:
        return (np.empty(0, dtype=np.int64),) * 4
    pairs = np.concatenate([g[:, [0, 1]], g[:, [1, 2]], g[:, [0, 2]]])
    third = np.concatenate([g[:, 2], g[:, 0], g[:, 1]])
    row = np.tile(np.arange(V), 3)
    pairs.sort(axis=1)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    p = pairs[order]
    starts = np.flatnonzero(np.concatenate([[True], (p[1:] != p[:-1]).any(axis=1), [True]]))
    counts = np.diff(starts)
    sel = order[np.repeat(counts % 2 == 1, counts)]
    sel = sel[pairs[sel, 0] < N]
    return (np.ascontiguousarray(pairs[sel, 0]), np.ascontiguousarray(pairs[sel, 1]),
            np.ascontiguousarray(third[sel]), np.ascontiguousarray(row[sel]))


@njit(cache=True)
def _intrudes(x, y, rho, gen, positions, radii, tol, periodic):
    # Whether generator ``gen`` comes closer than rho - tol to (x, y).
    N = radii.shape[0]
    if gen >= N:
        nx, ny, d = wall_line(gen - N)
        return nx * x + ny * y - d < rho - tol
    dx, dy = _min_image(x - positions[gen, 0], y - positions[gen, 1], periodic)
    return math.sqrt(dx * dx + dy * dy) - radii[gen] < rho - tol


@njit(cache=True)
def _try_third(l, k, g, c, x0, y0, rho0, ex, ey, side, best, positions, radii, offsets, items,
               G, periodic, out):
    # Circles tangent to g[0], g[1] (centres c[0], c[1] unwrapped about the
    # point (x0, y0)) and generator l. One becomes the best so far (stored in
    # ``out``; its distance along (ex, ey) returned) when it lies on the
    # ``side`` (+1, -1; 0: either) of (x0, y0) along (ex, ey), nearer than
    # ``best``, and is empty; otherwise ``best`` is returned.
    N = radii.shape[0]
    if l == g[0] or l == g[1]:
        return best
    g[2] = l
    if l < N:
        dx, dy = _min_image(positions[l, 0] - x0, positions[l, 1] - y0, periodic)
        c[2, 0], c[2, 1] = x0 + dx, y0 + dy
    sol = apollonius(g, c, radii)
    same = _same_place(rho0)
    for s in range(2):
        rho = sol[s, 2]
        if not rho > 0.0:
            continue
        x, y = sol[s, 0], sol[s, 1]
        if abs(x - x0) <= same and abs(y - y0) <= same:
            continue                             # the vertex we came from
        t = (x - x0) * ex + (y - y0) * ey
        if (side != 0 and t * side <= 0.0) or abs(t) >= best:
            continue
        if periodic:
            x -= math.floor(x)
            y -= math.floor(y)
        tol = 1e-9 * rho + 1e-14
        if k >= 0 and l != k and _intrudes(x, y, rho, k, positions, radii, tol, periodic):
            continue                             # k comes nearer: a cheap test first
        if _clearance_ok(x, y, rho, positions, radii, offsets, items, G, tol, periodic):
            out[0], out[1], out[2] = x, y, rho
            out[3], out[4], out[5] = g[0], g[1], l
            out[6] = sol[s, 3]
            best = abs(t)
    return best


@njit(cache=True, inline="always")
def _gradient(gen, c, x, y, radii):
    # Gradient of the distance to generator gen (disk centre c) at (x, y).
    N = radii.shape[0]
    if gen >= N:
        nx, ny, _ = wall_line(gen - N)
        return nx, ny
    dx, dy = x - c[0], y - c[1]
    h = math.sqrt(dx * dx + dy * dy)
    return dx / h, dy / h


@njit(cache=True)
def _edge_end(i, j, k, x0, y0, rho0, positions, radii, offsets, items, G, periodic, wide, out):
    # The other end of the Voronoi edge of disk i and generator j that leaves
    # the vertex (x0, y0, rho0) tangent to i, j, k (k = -1: from a point of
    # the edge that is no vertex; either end). Every empty circle tangent to
    # i, j and a third generator l is a vertex on an edge of i and j; their
    # bisector is a graph over the axis (ex, ey) across the line of centres
    # (for a wall j: along the wall), so the end is the nearest such circle
    # along that axis on the side the edge leaves to (where k is farther
    # than i and j). The l are sought among the walls and the disks listed in
    # the grid cells of a box about the point, doubled until one is found
    # (``wide``: then once more, in case the nearest end's third generator
    # lies beyond the box; every circle found is a vertex either way).
    N = radii.shape[0]
    g = np.empty(3, dtype=np.int64)
    c = np.zeros((3, 2))
    g[0], g[1] = i, j
    for v in range(2):
        if g[v] < N:
            dx, dy = _min_image(positions[g[v], 0] - x0, positions[g[v], 1] - y0, periodic)
            c[v, 0], c[v, 1] = x0 + dx, y0 + dy
    if j >= N:
        nx, ny, _ = wall_line(j - N)
        ex, ey = -ny, nx
    else:
        ex, ey = -(c[1, 1] - c[0, 1]), c[1, 0] - c[0, 0]
        h = math.sqrt(ex * ex + ey * ey)
        ex, ey = ex / h, ey / h
    side = 0
    if k >= 0:
        ck = np.zeros(2)
        if k < N:
            dx, dy = _min_image(positions[k, 0] - x0, positions[k, 1] - y0, periodic)
            ck[0], ck[1] = x0 + dx, y0 + dy
        gix, giy = _gradient(i, c[0], x0, y0, radii)
        gjx, gjy = _gradient(j, c[1], x0, y0, radii)
        gkx, gky = _gradient(k, ck, x0, y0, radii)
        tx, ty = -(giy - gjy), gix - gjx          # tangent of the bisector
        if (gkx - gix) * tx + (gky - giy) * ty < 0.0:
            tx, ty = -tx, -ty                     # the way k gets farther than i
        side = 1 if tx * ex + ty * ey > 0.0 else -1
    best = np.inf
    if not periodic:
        for w in range(len(WALLS)):
            best = _try_third(N + w, k, g, c, x0, y0, rho0, ex, ey, side, best, positions, radii,
                              offsets, items, G, periodic, out)
    half = 2.0 * rho0 + 1e-9
    top = 0.5 if periodic else 1.0
    last = False
    while True:
        bx0, bx1 = _cell_range(x0 - half, x0 + half, G, periodic)
        by0, by1 = _cell_range(y0 - half, y0 + half, G, periodic)
        for cy in range(by0, by1 + 1):
            for cx in range(bx0, bx1 + 1):
                cell = (cy % G) * G + (cx % G)
                for t in range(offsets[cell], offsets[cell + 1]):
                    best = _try_third(items[t], k, g, c, x0, y0, rho0, ex, ey, side, best,
                                      positions, radii, offsets, items, G, periodic, out)
        if last or half >= top or (best < np.inf and not wide):
            return
        last = best < np.inf
        half = min(2.0 * half, top)


@njit(cache=True)
def _gap(d, l, positions, radii, periodic):
    # Gap between disk d and generator l (disk or wall), and the unit vector
    # from d's centre towards it.
    N = radii.shape[0]
    if l >= N:
        nx, ny, w = wall_line(l - N)
        return nx * positions[d, 0] + ny * positions[d, 1] - w - radii[d], -nx, -ny
    dx, dy = _min_image(positions[l, 0] - positions[d, 0], positions[l, 1] - positions[d, 1],
                        periodic)
    h = math.sqrt(dx * dx + dy * dy)
    return h - radii[d] - radii[l], dx / h, dy / h


@njit(cache=True, parallel=True)
def _first_vertices(ds, positions, radii, offsets, items, G, periodic):
    # A vertex of each disk in ``ds`` (disks no vertex found so far touches: a
    # small disk in the gap between two large ones, or a disk and a wall, has
    # a region bounded by those two alone, so no odd pair leads to it). The
    # midpoint of the gap to the nearest generator lies on their common edge
    # (a third generator nearer to it would be nearer to the disk); the edge's
    # end is found as in _edge_end. Rows as in _tangent_circles.
    N = radii.shape[0]
    M = ds.shape[0]
    res = np.full((M, 7), np.nan)
    for t in prange(M):
        d = ds[t]
        best, a, ux, uy = np.inf, -1, 0.0, 0.0
        if not periodic:
            for w in range(len(WALLS)):
                gap, vx, vy = _gap(d, N + w, positions, radii, periodic)
                if gap < best:
                    best, a, ux, uy = gap, N + w, vx, vy
        half = radii[d] + 1.0 / G
        top = 0.5 if periodic else 1.0
        while True:
            bx0, bx1 = _cell_range(positions[d, 0] - half, positions[d, 0] + half, G, periodic)
            by0, by1 = _cell_range(positions[d, 1] - half, positions[d, 1] + half, G, periodic)
            for cy in range(by0, by1 + 1):
                for cx in range(bx0, bx1 + 1):
                    cell = (cy % G) * G + (cx % G)
                    for q in range(offsets[cell], offsets[cell + 1]):
                        l = items[q]
                        if l == d:
                            continue
                        gap, vx, vy = _gap(d, l, positions, radii, periodic)
                        if gap < best:
                            best, a, ux, uy = gap, l, vx, vy
            # a generator nearer than ``best`` reaches within radii[d] + best of the centre
            if half >= top or half >= radii[d] + best:
                break
            half = min(2.0 * half, top)
        if a < 0:
            continue
        h = radii[d] + 0.5 * max(best, 0.0)
        x0, y0 = positions[d, 0] + h * ux, positions[d, 1] + h * uy
        if periodic:
            x0 -= math.floor(x0)
            y0 -= math.floor(y0)
        _edge_end(d, a, -1, x0, y0, 0.5 * max(best, 0.0), positions, radii, offsets, items, G,
                  periodic, True, res[t])
    return res


@njit(cache=True, parallel=True)
def _trace_edges(pi, pj, pk, vx, vy, vrho, positions, radii, offsets, items, G, periodic, wide):
    # For each pair (pi, pj) of the vertex (vx, vy, vrho) whose third
    # generator is pk: the vertex at the other end of their edge, a row as in
    # _tangent_circles (NaN where none is found).
    M = pi.shape[0]
    res = np.full((M, 7), np.nan)
    for t in prange(M):
        _edge_end(pi[t], pj[t], pk[t], vx[t], vy[t], vrho[t], positions, radii, offsets, items,
                  G, periodic, wide, res[t])
    return res


def exact_pores(positions, radii, bc: str = "periodic", spacing: float | None = None
                ) -> ExactPores:
    """Pixel-free pores: the local maxima of the clearance.

    The clearance of a point is its Euclidean distance to the nearest disk
    and, for ``bc = "zero"`` (hard walls: the packing fills the unit square,
    outside is mass), to the nearest of the four wall lines; periodic: to the
    nearest disk image on the unit torus. Its local maxima are centres of
    circles tangent to three generators (disks or walls), vertices of the
    additively weighted Voronoi diagram. Seed triples come from a Delaunay
    triangulation of the centres (periodic: with images; walls: with points
    on the walls, see ``_seed_triples``); each triple's circles externally
    tangent to its three generators are computed in closed form (the
    Apollonius problem, with a wall x = 0 as the condition x = rho) and kept
    if no disk or wall intrudes (checked against all disks with a grid). A
    kept circle is exact. The vertices the seeds miss are found by following
    the diagram's edges: a pair of generators seen in an odd number of
    vertices has an edge whose other end is missing, and that end is the
    empty circle tangent to the pair and to a generator near it
    (``_odd_pairs``, ``_edge_end``); a disk in no
    vertex gets one on the edge to its nearest generator
    (``_first_vertices``); repeated until nothing new is found. Completeness is checked by counting
    (``ExactPores.complete``).

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
    radii : ndarray, shape (N,)
        Disjoint disks, box units; zero BC: centres in the closed unit
        square (disks may cross a wall, as after trimming, but then no
        completeness count applies).
    bc : {"periodic", "zero"}
    spacing : float, optional
        Zero BC: spacing of the seed points on the walls, box units;
        default half the mean centre spacing, min(0.25, 0.5 / sqrt(N)).

    Returns
    -------
    ExactPores
        Rows ordered by their sorted generator triple; ``disks`` codes walls
        as negative numbers (see :class:`ExactPores`).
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
        spacing = min(0.25, 0.5 / np.sqrt(N))
    spacing = check_range("spacing", spacing, 0, 0.5)
    inside = bool(np.all((positions - radii[:, None] >= 0.0)
                         & (positions + radii[:, None] <= 1.0)))
    G = int(np.clip(np.sqrt(N), 1, 2048))
    offsets, items = _build_grid(positions, radii, G, periodic)
    log.info("exact pores: %d disks, bc %s", N, bc)
    tgen, tcen = _seed_triples(positions, radii, bc, spacing)
    found = _merge(np.empty((0, 7)), _tangent_circles(tgen, tcen, positions, radii, offsets,
                                                      items, G, periodic), periodic)
    log.info("exact pores: %d seed triples, %d circles", len(tgen), len(found))
    wide = False
    while True:
        before = len(found)
        pi, pj, pk, row = _odd_pairs(found, N)
        if len(pi):
            found = _merge(found, _trace_edges(pi, pj, pk, found[row, 0], found[row, 1],
                                               found[row, 2], positions, radii, offsets, items,
                                               G, periodic, wide), periodic)
        bare = np.setdiff1d(np.arange(N), found[:, 3:6].astype(np.int64))
        if len(bare):
            found = _merge(found, _first_vertices(bare, positions, radii, offsets, items, G,
                                                  periodic), periodic)
        log.info("exact pores: %d edges followed, %d disks without a vertex, %d circles now",
                 len(pi), len(bare), len(found))
        if len(found) == before:
            if wide or len(pi) == 0:
                break
            wide = True         # the quick search left edges open: search wider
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
