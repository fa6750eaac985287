"""Incremental power (regular, weighted Delaunay) triangulation of disks in the plane (issue 28).

:class:`PowerTriangulation` holds the triangulation of weighted points (x, y, w), w = r^2
for a disk of radius r (0 for a plain Delaunay triangulation), as flat arrays: the
vertices, each triangle's three vertices (counter-clockwise) and its three neighbours
(``nbr[t, i]`` lies across the edge opposite vertex ``tri[t, i]``, -1 on the outer
boundary), and a stack of free triangle slots. It starts from the square of the four far
corner points :data:`FAR` (weight 0), so every later point lies inside it.

A point is inserted by Bowyer-Watson on the lifted points: the triangle that holds it is
found by a walk from a hint (the last triangle made; insert points in a spatial order,
:func:`spatial_order`, and the walks are short), the conflict region (the triangles whose
power circle the point violates: below their plane when lifted to z = x^2 + y^2 - w) is
grown from it through the neighbours, and replaced by the fan of the point to the
region's boundary. A disk that overlaps no other is never redundant (its centre lies in
its own power cell: its power there, -r^2, is below |c - c_i|^2 - r_i^2 >= r^2 + 2 r r_i),
so the region is never empty and no vertex is ever removed. The region is checked to be
star-shaped from the point (every boundary edge strictly counter-clockwise seen from it);
where rounding makes it not so, the offending triangle is left out and the region grown
again, so the result is always a valid triangulation of the square (at worst not locally
regular by a rounding error there, which only makes a gap bound looser, never wrong).
Cost: O(1) a point for a short walk and a bounded region; O(N) memory.

:class:`DiskTriangulation` keeps it for the disks of a DT packing and their images beyond
the walls; :func:`_triangulate` is the triangulation from scratch (qhull) that the box
sampler rebuilds.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.spatial import ConvexHull, Delaunay

#: the far corner points that every triangulation of the box includes (weight 0): far enough
#: outside the unit square that their distance to any point of it exceeds every clearance
FAR = np.array([[-3.0, -3.0], [4.0, -3.0], [-3.0, 4.0], [4.0, 4.0]])

# the entries of the state array
_NV, _NT, _NFREE, _LAST, _STAMP = 0, 1, 2, 3, 4
#: steps of a walk after which the point is located by a scan of every triangle instead
_WALK_LIMIT = 1 << 20
# insertion status
_OK, _SCRATCH_FULL, _NOT_FOUND, _UNREPAIRED = 0, 1, 2, 3


@njit(cache=True)
def _orient(pts, a, b, px, py):
    """Twice the signed area of (a, b, p): > 0 where p lies left of a -> b."""
    ax, ay = pts[a, 0], pts[a, 1]
    return (pts[b, 0] - ax) * (py - ay) - (pts[b, 1] - ay) * (px - ax)


@njit(cache=True)
def _power_test(pts, tri, t, px, py, pw):
    """> 0 where the weighted point (p, pw) violates triangle t's power circle (its lifted
    point lies below the plane of t's lifted vertices; t counter-clockwise)."""
    a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
    adx, ady = pts[a, 0] - px, pts[a, 1] - py
    bdx, bdy = pts[b, 0] - px, pts[b, 1] - py
    cdx, cdy = pts[c, 0] - px, pts[c, 1] - py
    alift = adx * adx + ady * ady - pts[a, 2] + pw
    blift = bdx * bdx + bdy * bdy - pts[b, 2] + pw
    clift = cdx * cdx + cdy * cdy - pts[c, 2] + pw
    return (adx * (bdy * clift - cdy * blift) - ady * (bdx * clift - cdx * blift)
            + alift * (bdx * cdy - cdx * bdy))


@njit(cache=True)
def _locate(pts, tri, nbr, alive, nt, start, px, py):
    """A triangle that holds p (on its boundary at worst), by a walk from ``start``: cross an
    edge that has p strictly on its right, the edges tried from an offset that changes at
    every step (a fixed order can cycle in a regular triangulation). -1: p is outside."""
    t = start
    for step in range(_WALK_LIMIT):
        first = (t + step) % 3
        moved = False
        for k in range(3):
            i = (first + k) % 3
            if _orient(pts, tri[t, (i + 1) % 3], tri[t, (i + 2) % 3], px, py) < 0.0:
                t = nbr[t, i]
                moved = True
                break
        if not moved:
            return t
        if t < 0:
            return -1
    for t in range(nt):  # the walk did not end: a scan
        if alive[t] and min(_orient(pts, tri[t, 1], tri[t, 2], px, py),
                            min(_orient(pts, tri[t, 2], tri[t, 0], px, py),
                                _orient(pts, tri[t, 0], tri[t, 1], px, py))) >= 0.0:
            return t
    return -1


@njit(cache=True)
def _grow_region(pts, tri, nbr, mark, t0, px, py, pw, sin, sout, banned, nbanned, region):
    """The conflict region from t0: its triangles into ``region`` (marked ``sin``), the
    neighbours tested and left out marked ``sout``; returns its size, or -1 if ``region``
    is too small. Triangles in ``banned[:nbanned]`` are left out; so is nothing that t0
    needs: t0 is in, and so is a neighbour across an edge of t0 that p lies on."""
    region[0] = t0
    mark[t0] = sin
    n = 1
    i = 0
    while i < n:
        t = region[i]
        i += 1
        for j in range(3):
            s = nbr[t, j]
            if s < 0 or mark[s] == sin or mark[s] == sout:
                continue
            excluded = False
            for b in range(nbanned):
                excluded = excluded or banned[b] == s
            on_edge = t == t0 and _orient(pts, tri[t, (j + 1) % 3], tri[t, (j + 2) % 3],
                                          px, py) <= 0.0
            if not excluded and (on_edge or _power_test(pts, tri, s, px, py, pw) > 0.0):
                if n >= region.shape[0]:
                    return -1
                mark[s] = sin
                region[n] = s
                n += 1
            else:
                mark[s] = sout
    return n


@njit(cache=True)
def _insert(pts, tri, nbr, alive, born, free, mark, fan, state, q, region, edges, banned):
    """Insert vertex q (its row of ``pts`` written); see the module docstring. Returns a
    status: _OK, _SCRATCH_FULL (``region`` or ``edges`` too small), _NOT_FOUND (q outside
    the triangulation) or _UNREPAIRED (no star-shaped region within ``banned``'s length of
    left-out triangles); nothing changed but on _OK."""
    px, py, pw = pts[q, 0], pts[q, 1], pts[q, 2]
    t0 = _locate(pts, tri, nbr, alive, state[_NT], state[_LAST], px, py)
    if t0 < 0:
        return _NOT_FOUND
    nbanned = 0
    while True:
        state[_STAMP] += 2
        sin, sout = state[_STAMP], state[_STAMP] + 1
        nreg = _grow_region(pts, tri, nbr, mark, t0, px, py, pw, sin, sout, banned, nbanned,
                            region)
        if nreg < 0:
            return _SCRATCH_FULL
        # the boundary edges (u, v, outside triangle, region triangle), each seen from p
        ne = 0
        bad = -1
        for r in range(nreg):
            t = region[r]
            for j in range(3):
                s = nbr[t, j]
                if s >= 0 and mark[s] == sin:
                    continue
                u, v = tri[t, (j + 1) % 3], tri[t, (j + 2) % 3]
                if _orient(pts, u, v, px, py) <= 0.0 and t != t0:
                    bad = t
                if ne >= edges.shape[0]:
                    return _SCRATCH_FULL
                edges[ne, 0], edges[ne, 1], edges[ne, 2], edges[ne, 3] = u, v, s, t
                ne += 1
        if bad < 0 and ne == nreg + 2:
            break
        # rounding made the region not star-shaped from p: leave the offender out
        if bad < 0 or nbanned >= banned.shape[0]:
            return _UNREPAIRED
        banned[nbanned] = bad
        nbanned += 1
    for r in range(nreg):
        alive[region[r]] = False
        free[state[_NFREE]] = region[r]
        state[_NFREE] += 1
    for e in range(ne):
        if state[_NFREE] > 0:
            state[_NFREE] -= 1
            t = free[state[_NFREE]]
        else:
            t = state[_NT]
            state[_NT] += 1
        u, v, s = edges[e, 0], edges[e, 1], edges[e, 2]
        tri[t, 0], tri[t, 1], tri[t, 2] = u, v, q
        nbr[t, 2] = s
        alive[t] = True
        born[t] = q
        mark[t] = 0
        if s >= 0:  # the outside triangle's entry for edge (v, u): opposite its third vertex
            for j in range(3):
                if tri[s, j] != u and tri[s, j] != v:
                    nbr[s, j] = t
        fan[u, 0] = t  # the fan triangle whose boundary edge starts at u
        fan[v, 1] = t  # ... and the one whose edge ends at v
        edges[e, 3] = t
    for e in range(ne):
        t = edges[e, 3]
        nbr[t, 0] = fan[tri[t, 1], 0]  # across (v, q): the fan triangle starting at v
        nbr[t, 1] = fan[tri[t, 0], 1]  # across (q, u): the one ending at u
    state[_LAST] = edges[0, 3]
    return _OK


@njit(cache=True)
def _insert_all(pts, tri, nbr, alive, born, free, mark, fan, state, first, region, edges,
                banned):
    """Insert vertices first..state[_NV]-1 in order: (status, the first one not inserted)."""
    for q in range(first, state[_NV]):
        status = _insert(pts, tri, nbr, alive, born, free, mark, fan, state, q, region, edges,
                         banned)
        if status != _OK:
            return status, q
    return _OK, state[_NV]


def spatial_order(xy, cells=None):
    """An order of the points ``xy`` (k, 2) that keeps consecutive ones close: rows of a grid
    of about sqrt(k) x sqrt(k) cells over their bounding box, each row read in the other
    direction than the last (so a walk from one to the next is short)."""
    k = len(xy)
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    n = cells or max(1, int(np.sqrt(k)))
    lo = xy.min(axis=0)
    span = np.maximum(xy.max(axis=0) - lo, 1e-300)
    ix = np.minimum((n * (xy[:, 0] - lo[0]) / span[0]).astype(np.int64), n - 1)
    iy = np.minimum((n * (xy[:, 1] - lo[1]) / span[1]).astype(np.int64), n - 1)
    ix = np.where(iy % 2 == 1, n - 1 - ix, ix)
    return np.lexsort((xy[:, 0], ix, iy))


class PowerTriangulation:
    """The power triangulation of the far square and the weighted points inserted so far.

    Attributes (only the first ``nv`` vertices and ``nt`` triangle slots are in use)
    ----------
    pts : ndarray, shape (capacity, 3)
        Vertex x, y (box units) and weight w (box units squared); vertices 0-3 are :data:`FAR`.
    tri, nbr : ndarray of int64, shape (capacity, 3)
        Each triangle's vertices (counter-clockwise) and the neighbour across the edge
        opposite each (-1 on the outer boundary).
    alive : ndarray of bool
        Whether a triangle slot holds a triangle (dead ones are on the free stack).
    born : ndarray of int64
        The vertex whose insertion made each slot's triangle (< 4: one of the first two).
    """

    def __init__(self, capacity=64):
        nv = max(int(capacity), 8)
        self.pts = np.zeros((nv, 3))
        self.pts[:4, :2] = FAR
        self.fan = np.zeros((nv, 2), dtype=np.int64)
        nt = 2 * nv
        self.tri = np.zeros((nt, 3), dtype=np.int64)
        self.nbr = np.full((nt, 3), -1, dtype=np.int64)
        self.tri[0], self.tri[1] = (0, 1, 3), (0, 3, 2)  # counter-clockwise
        self.nbr[0, 1], self.nbr[1, 2] = 1, 0
        self.alive = np.zeros(nt, dtype=np.bool_)
        self.alive[:2] = True
        self.born = np.zeros(nt, dtype=np.int64)
        self.free = np.zeros(nt, dtype=np.int64)
        self.mark = np.zeros(nt, dtype=np.int64)
        self.state = np.array([4, 2, 0, 0, 0], dtype=np.int64)
        self._scratch(64)

    def _scratch(self, size):
        self.region = np.zeros(size, dtype=np.int64)
        self.edges = np.zeros((size + 2, 4), dtype=np.int64)
        self.banned = np.zeros(16, dtype=np.int64)

    @property
    def nv(self) -> int:
        return int(self.state[_NV])

    @property
    def nt(self) -> int:
        return int(self.state[_NT])

    def _reserve(self, more):
        """Room for ``more`` vertices and the two triangles each adds."""
        nv, nt = self.nv + more, self.nt + 2 * more
        if nv > len(self.pts):
            cap = max(nv, 2 * len(self.pts))
            self.pts = np.concatenate([self.pts, np.zeros((cap - len(self.pts), 3))])
            self.fan = np.concatenate([self.fan, np.zeros((cap - len(self.fan), 2), np.int64)])
        if nt > len(self.tri):
            cap, old = max(nt, 2 * len(self.tri)), len(self.tri)
            self.tri = np.concatenate([self.tri, np.zeros((cap - old, 3), np.int64)])
            self.nbr = np.concatenate([self.nbr, np.full((cap - old, 3), -1, np.int64)])
            self.alive = np.concatenate([self.alive, np.zeros(cap - old, np.bool_)])
            self.born = np.concatenate([self.born, np.zeros(cap - old, np.int64)])
            self.free = np.concatenate([self.free, np.zeros(cap - old, np.int64)])
            self.mark = np.concatenate([self.mark, np.zeros(cap - old, np.int64)])

    def insert(self, xy, w):
        """Insert the points ``xy`` (k, 2), weights ``w`` (k,), in the order given (use
        :func:`spatial_order`); returns their vertex indices (k,). Each must lie inside the
        far square and, weighted, be no closer to any vertex than non-overlapping disks are
        (|c - c_i|^2 > (sqrt(w) + sqrt(w_i))^2): then none is redundant."""
        k = len(xy)
        self._reserve(k)
        first = self.nv
        self.pts[first:first + k, :2] = xy
        self.pts[first:first + k, 2] = w
        self.state[_NV] = first + k
        q = first
        while True:
            status, q = _insert_all(self.pts, self.tri, self.nbr, self.alive, self.born,
                                    self.free, self.mark, self.fan, self.state, q,
                                    self.region, self.edges, self.banned)
            if status == _OK:
                return np.arange(first, first + k)
            if status != _SCRATCH_FULL:
                self.state[_NV] = q
                raise ValueError(
                    f"point {q} at {tuple(self.pts[q, :2])} cannot be inserted: "
                    + ("it lies outside the far square" if status == _NOT_FOUND else
                       "its conflict region is not star-shaped (is it redundant: a disk "
                       "overlapping another?)"))
            self._scratch(2 * len(self.region))

    def triangles(self):
        """The vertex indices (m, 3) of the triangles, counter-clockwise, in slot order."""
        return self.tri[:self.nt][self.alive[:self.nt]]


# ---------------------------------------------------------------- the disks of a packing


def _image_disks(pos, rad, bc, margin):
    """Image disks beyond the walls that reach within ``margin`` of the square."""
    out_p, out_r = [], []
    near_lo = pos - rad[:, None] < margin
    near_hi = pos + rad[:, None] > 1.0 - margin
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            sel = np.ones(len(rad), dtype=bool)
            for axis, s in ((0, sx), (1, sy)):
                if s == -1:
                    sel &= near_lo[:, axis]
                elif s == 1:
                    sel &= near_hi[:, axis]
            if not sel.any():
                continue
            p = pos[sel].copy()
            for axis, s in ((0, sx), (1, sy)):
                if s == 0:
                    continue
                if bc == "periodic":
                    p[:, axis] += 1.0 if s == -1 else -1.0
                else:  # mirror in the wall x = 0 (s = -1) or x = 1 (s = +1)
                    p[:, axis] = -p[:, axis] if s == -1 else 2.0 - p[:, axis]
            out_p.append(p)
            out_r.append(rad[sel])
    if not out_p:
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(out_p), np.concatenate(out_r)


def _image_margin(rad):
    """How far beyond the walls the images of n placed disks (radii ``rad``) reach: a few
    mean spacings and twice the smallest radius, so the boundary triangles stay local."""
    n = len(rad)
    return min(0.5, 4.0 / np.sqrt(n + 1.0) + 2.0 * (rad[-1] if n else 0.0))


def _triangulate(pos, rad, bc, method):
    """Triangles (vertex coordinates, vertex radii) covering the unit square."""
    ip, ir = _image_disks(pos, rad, bc, _image_margin(rad))
    pts = np.concatenate([pos, ip, FAR])
    rr = np.concatenate([rad, ir, np.zeros(len(FAR))])
    if method == "power" and len(rad) >= 1:
        lifted = np.column_stack([pts, np.einsum("ij,ij->i", pts, pts) - rr**2])
        hull = ConvexHull(lifted)
        simplices = hull.simplices[hull.equations[:, 2] < 0.0]
    else:
        simplices = Delaunay(pts).simplices
    txy = pts[simplices].reshape(-1, 6)
    tr = rr[simplices]
    return np.ascontiguousarray(txy), np.ascontiguousarray(tr)


@njit(cache=True)
def _extract(pts, radius, tri, alive, born, nt, since):
    """The live slots (m,), their triangles' vertex coordinates (m, 6) and radii (m, 3), and
    whether each was made by a vertex >= ``since`` (m,)."""
    m = 0
    for t in range(nt):
        m += alive[t]
    slots = np.empty(m, dtype=np.int64)
    txy = np.empty((m, 6))
    tr = np.empty((m, 3))
    new = np.empty(m, dtype=np.bool_)
    k = 0
    for t in range(nt):
        if not alive[t]:
            continue
        slots[k] = t
        for i in range(3):
            v = tri[t, i]
            txy[k, 2 * i], txy[k, 2 * i + 1] = pts[v, 0], pts[v, 1]
            tr[k, i] = radius[v]
        new[k] = born[t] >= since
        k += 1
    return slots, txy, tr, new


class DiskTriangulation:
    """The triangulation of a packing's placed disks and their images, kept up to date.

    What :func:`_triangulate` builds from scratch, grown instead: :meth:`update` inserts the
    disks placed since the last call and their images within :func:`_image_margin` of the
    walls (each set in :func:`spatial_order`). Images once inserted stay (the margin only
    shrinks as disks come in), so the triangles beyond the walls are a superset of a fresh
    triangulation's; inside the square the triangles are the same up to ties.

    Parameters
    ----------
    bc : {"zero", "periodic"}
        Mirror images in the walls, or translated copies.
    method : {"power", "delaunay"}
        Weights r^2 or 0.
    capacity : int
        Vertices to make room for at once (the disks and their images, roughly).
    """

    def __init__(self, bc, method, capacity=64):
        self.bc, self.power = bc, method == "power"
        self.mesh = PowerTriangulation(capacity + 8)
        self.radius = np.zeros(len(self.mesh.pts))  # of each vertex (0: a far point)
        self.placed = 0
        self.seen = 0  # vertices when last updated (0: every triangle is new to the caller)

    def update(self, pos, rad):
        """Insert disks self.placed..len(rad)-1 (centres ``pos``, radii ``rad``, all placed
        so far) and their images. Returns the triangles in slot order: their slots (m,),
        vertex coordinates (m, 6), vertex radii (m, 3), and whether each is new since the
        last update (m,; the others are unchanged)."""
        new = slice(self.placed, len(rad))
        images = _image_disks(pos[new], rad[new], self.bc, _image_margin(rad))
        for p, r in ((pos[new], rad[new]), images):
            order = spatial_order(p)
            first = self.mesh.nv
            self.mesh.insert(p[order], r[order] ** 2 if self.power else np.zeros(len(r)))
            if len(self.radius) < self.mesh.nv:
                self.radius = np.concatenate([self.radius, np.zeros(len(self.mesh.pts)
                                                                    - len(self.radius))])
            self.radius[first:self.mesh.nv] = r[order]
        self.placed = len(rad)
        m, since, self.seen = self.mesh, self.seen, self.mesh.nv
        return _extract(m.pts, self.radius, m.tri, m.alive, m.born, m.nt, since)
