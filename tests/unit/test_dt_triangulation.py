"""The incremental power triangulation (fracpack.dt.triangulation) against scipy's lifted hull."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from fracpack.disks import power_law_disks
from fracpack.dt import place
from fracpack.dt.triangulation import (FAR, DiskTriangulation, PowerTriangulation, _image_disks,
                                      _image_margin, spatial_order)


def _hull_triangles(xy, w):
    """The power triangulation of (FAR, xy) with weights (0, w) as sorted vertex triples:
    the lower facets of the lifted points' convex hull (qhull), as dt._triangulate does."""
    pts = np.concatenate([FAR, xy])
    lifted = np.column_stack([pts, np.einsum("ij,ij->i", pts, pts)
                              - np.concatenate([np.zeros(4), w])])
    hull = ConvexHull(lifted)
    return {tuple(s) for s in np.sort(hull.simplices[hull.equations[:, 2] < 0.0], axis=1)}


def _triples(T):
    return {tuple(s) for s in np.sort(T.triangles(), axis=1)}


def _check_valid_and_regular(T):
    """A triangulation of the far square (counter-clockwise triangles whose areas add up to
    the square's, neighbours that share their edge both ways, 2 nv - 6 triangles) that is
    locally regular at every edge (no neighbour's far vertex violates a power circle),
    which makes it the power triangulation."""
    pts, tri, nbr = T.pts[:T.nv], T.tri[:T.nt], T.nbr[:T.nt]
    live = np.flatnonzero(T.alive[:T.nt])
    a, b, c = (pts[tri[live, i], :2] for i in range(3))
    area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                  - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    assert np.all(area > 0)
    assert np.isclose(area.sum(), 49.0, rtol=1e-12)
    assert len(live) == 2 * T.nv - 6
    t = np.repeat(live, 3)
    i = np.tile(np.arange(3), len(live))
    s = nbr[t, i]
    u, v = tri[t, (i + 1) % 3], tri[t, (i + 2) % 3]
    # only the far square's sides are on the boundary
    assert np.all((u[s < 0] < 4) & (v[s < 0] < 4))
    t, i, s, u, v = (x[s >= 0] for x in (t, i, s, u, v))
    assert np.all(T.alive[s])
    # the neighbour's entry for the shared edge points back, and shares its two vertices
    j = np.argmax(nbr[s] == t[:, None], axis=1)
    assert np.all(nbr[s, j] == t)
    su, sv = tri[s, (j + 1) % 3], tri[s, (j + 2) % 3]
    assert np.all((su == v) & (sv == u))
    # the neighbour's far vertex p outside t's power circle (up to rounding)
    p = pts[tri[s, j]]
    corners = pts[tri[t]]                       # (m, 3 corners, x y w)
    d = corners[:, :, :2] - p[:, None, :2]
    lift = np.sum(d * d, axis=2) - corners[:, :, 2] + p[:, None, 2]
    rows = np.concatenate([d, lift[:, :, None]], axis=2)
    scale = np.abs(rows).max(axis=(1, 2)) ** 4
    assert np.all(np.linalg.det(rows) <= 1e-12 * scale)


def _packed_disks(n, bc, seed):
    """The disks of a small DT packing (power-law radii, D 1.5, R/a about 30): centres, radii."""
    disks = power_law_disks(1.5, n, 0.8, m=n // 150)
    packing, _ = place.pack(disks.radii, bc, np.random.default_rng(seed))
    return packing.positions, packing.radii


@pytest.mark.parametrize("spatial", [False, True])
def test_inserted_disks_give_the_power_triangulation(spatial):
    xy, r = _packed_disks(3000, "zero", 3)
    order = spatial_order(xy) if spatial else np.arange(len(xy))
    T = PowerTriangulation()
    T.insert(xy[order], r[order] ** 2)
    want = _hull_triangles(xy[order], r[order] ** 2)
    assert _triples(T) == want
    # and not the plain Delaunay one: the weights matter
    delaunay = _hull_triangles(xy[order], np.zeros(len(r)))
    assert delaunay != want


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_a_packing_triangulated_batch_by_batch(bc):
    # a DT packing (power-law radii, R/a about 30) grown into a DiskTriangulation as
    # dt.pack grows it: each batch's disks, then their images; after every batch the
    # triangle set is qhull's of the same points, the triangles handed back carry their
    # vertices' coordinates and radii, and the ones not flagged new are unchanged in their
    # slots. Zero BC: a disk and its mirror image make exactly cocircular quadruples with
    # another such pair, where either diagonal is right; there the triangles with a vertex
    # beyond a wall are compared by regularity only
    pos, rad = _packed_disks(1500, bc, 5)
    mesh = DiskTriangulation(bc, "power")
    last = {}
    for hi in (10, 200, 1500):
        slots, txy, tr, new = mesh.update(pos[:hi], rad[:hi])
        T = mesh.mesh
        got, want = _triples(T), _hull_triangles(T.pts[4:T.nv, :2], T.pts[4:T.nv, 2])
        if bc == "zero":
            inside = np.all((T.pts[:T.nv, :2] >= 0.0) & (T.pts[:T.nv, :2] <= 1.0), axis=1)
            got = {t for t in got if inside[list(t)].all()}
            want = {t for t in want if inside[list(t)].all()}
        assert len(got) >= hi  # not a vacuous comparison
        assert got == want
        _check_valid_and_regular(T)
        tri = T.triangles()
        assert np.array_equal(txy, T.pts[tri, :2].reshape(-1, 6))
        assert np.array_equal(tr ** 2, T.pts[tri, 2])
        assert 0 < np.sum(~new) if last else np.all(new)
        assert all(last[s] == tuple(xy) for s, xy in zip(slots[~new], txy[~new]))
        last = dict(zip(slots, map(tuple, txy)))
    # every disk and the images within the last margin are vertices
    ip, _ = _image_disks(pos, rad, bc, _image_margin(rad))
    vertices = {tuple(v) for v in T.pts[:T.nv, :2]}
    assert vertices >= {tuple(v) for v in np.concatenate([pos, ip])}


def test_cocircular_points_give_a_valid_regular_triangulation():
    # a square lattice with equal weights: every lattice square is cocircular, so the power
    # triangulation is not unique and qhull's choice is no reference; the result must be
    # a valid, locally regular triangulation (and stay one as generic points come in)
    g = (np.stack(np.meshgrid(np.arange(12), np.arange(12)), -1).reshape(-1, 2) + 0.5) / 12
    T = PowerTriangulation()
    T.insert(g, np.full(len(g), 0.01 ** 2))
    _check_valid_and_regular(T)
    rng = np.random.default_rng(7)
    extra = g[:-13] + 0.5 / 12 + rng.uniform(-0.05, 0.05, (len(g) - 13, 2)) / 12
    T.insert(extra, np.full(len(extra), 0.005 ** 2))
    _check_valid_and_regular(T)


def test_a_collinear_start():
    # the first points on one line (each splits an edge of the fan before), then generic ones
    line = np.column_stack([np.linspace(0.1, 0.9, 9), np.full(9, 0.5)])
    T = PowerTriangulation()
    T.insert(line, np.full(9, 0.02 ** 2))
    _check_valid_and_regular(T)
    xy, r = _packed_disks(450, "zero", 11)
    # the packing's disks that overlap no disk of the line
    keep = np.min(np.hypot(*(xy[:, None, :] - line[None]).transpose(2, 0, 1)), axis=1) > r + 0.02
    T.insert(xy[keep], r[keep] ** 2)
    _check_valid_and_regular(T)
    assert _triples(T) == _hull_triangles(np.concatenate([line, xy[keep]]),
                                          np.concatenate([np.full(9, 0.02 ** 2),
                                                          r[keep] ** 2]))


def test_a_point_outside_the_far_square_is_refused():
    T = PowerTriangulation()
    with pytest.raises(ValueError, match="outside the far square"):
        T.insert(np.array([[0.5, 0.5], [9.0, 0.5]]), np.zeros(2))
    assert T.nv == 5  # the first point is in, the second is not
    _check_valid_and_regular(T)
