"""Exact geometry of a triangle's free region (fracpack.dt.free_region), against lattices
and an analytic case."""

import numpy as np

from fracpack.dt import cell_sampler, free_region


def _in_triangle(tri, x, y):
    e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
    det = e1[0] * e2[1] - e1[1] * e2[0]
    u = ((x - tri[0, 0]) * e2[1] - (y - tri[0, 1]) * e2[0]) / det
    v = (e1[0] * (y - tri[0, 1]) - e1[1] * (x - tri[0, 0])) / det
    return (u >= 0) & (v >= 0) & (u + v <= 1)


def test_free_bbox_holds_every_admissible_point_and_proves_emptiness():
    # random triangles, disks (the first three on its corners) and rectangles, against a
    # lattice of the rectangle: every admissible lattice point lies in the box, "empty"
    # only where none is admissible, and the box is no larger than the lattice points' box
    # up to a cell
    rng = np.random.default_rng(3)
    k = cell_sampler.CIRCLES
    cs, cand = np.empty((k, 3)), np.empty((19 + 18 * k + k * (k - 1), 2))
    fine, rho = 300, 0.02
    proven_empty = boxed = 0
    tight = []
    for _ in range(400):
        tri = rng.random((3, 2))
        m = rng.integers(3, 9)
        nb = np.column_stack([rng.random((m, 2)), rng.random(m) * 0.25])
        nb[:3, :2] = tri
        x0, y0 = rng.random(2) * 0.6
        x1, y1 = x0 + rng.random() * 0.5, y0 + rng.random() * 0.5
        found, a0, b0, a1, b1 = free_region.free_bbox(x0, y0, x1, y1, 0, tri.reshape(1, 6),
                                                        nb, m, rho, 0.0, 1.0, cs, cand)
        x, y = np.meshgrid(np.linspace(x0, x1, fine), np.linspace(y0, y1, fine), indexing="ij")
        ok = _in_triangle(tri, x, y)
        for cx, cy, r in nb:
            ok &= (x - cx) ** 2 + (y - cy) ** 2 >= (r + rho) ** 2
        if not found:
            assert not ok.any()
            proven_empty += 1
            continue
        if not ok.any():
            continue
        xs, ys = x[ok], y[ok]
        assert a0 <= xs.min() and xs.max() <= a1 and b0 <= ys.min() and ys.max() <= b1
        hx, hy = (x1 - x0) / (fine - 1), (y1 - y0) / (fine - 1)
        # no larger than the lattice points' box widened by a lattice cell each way
        tight.append((np.ptp(xs) + 2 * hx) * (np.ptp(ys) + 2 * hy) >= (a1 - a0) * (b1 - b0))
        boxed += 1
    assert proven_empty > 50 and boxed > 50
    assert np.mean(tight) > 0.95




def _polygon_holds(poly, x, y):
    """Points (x, y) inside or on the convex counter-clockwise polygon."""
    inside = np.ones_like(x, dtype=bool)
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        inside &= (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= -1e-12
    return inside


def test_free_hull_holds_the_free_region():
    # random triangles with disks on their corners: every free lattice point of the
    # triangle lies in the polygon, the polygon in the triangle, and "empty" only where
    # no lattice point is free
    rng = np.random.default_rng(5)
    poly, tmp = np.empty((2 * free_region.HULL, 2)), np.empty((2 * free_region.HULL, 2))
    fine, held = 400, 0
    for _ in range(300):
        tri = rng.random((3, 2))
        tr = rng.random((1, 3)) * 0.3
        rho = 0.01 + 0.05 * rng.random()
        k, area = free_region.free_hull(tri.reshape(1, 6), tr, 0, rho, -1.0, 2.0, poly, tmp)
        lo, hi = tri.min(axis=0), tri.max(axis=0)
        x, y = np.meshgrid(np.linspace(lo[0], hi[0], fine), np.linspace(lo[1], hi[1], fine),
                           indexing="ij")
        free = _in_triangle(tri, x, y)
        for (cx, cy), r in zip(tri, tr[0]):
            free &= (x - cx) ** 2 + (y - cy) ** 2 >= (r + rho) ** 2
        if k == 0:
            assert not free.any()
            continue
        p = poly[:k]
        assert np.all(_polygon_holds(p, x[free], y[free]))
        assert np.all(_in_triangle(tri, *((p - p.mean(axis=0)) * (1 - 1e-6) + p.mean(axis=0)).T))
        assert area > 0  # counter-clockwise
        held += free.any()
    assert held > 100


def test_free_hull_of_three_touching_disks_is_the_triangle_of_their_contacts():
    # unit disks on the corners of a triangle of side 2 (and rho -> 0): the gap between
    # them is bounded by three arcs meeting at the contacts, the edges' midpoints; its
    # hull is the triangle of those, area sqrt(3) / 4
    tri = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, np.sqrt(3.0)]])
    poly, tmp = np.empty((2 * free_region.HULL, 2)), np.empty((2 * free_region.HULL, 2))
    k, area = free_region.free_hull(tri.reshape(1, 6), np.ones((1, 3)) * (1 - 1e-12), 0, 0.0,
                                    -9.0, 9.0, poly, tmp)
    assert abs(area - np.sqrt(3.0) / 4) < 1e-6
    mids = (tri + np.roll(tri, -1, axis=0)) / 2
    gaps = np.hypot(*(poly[:k, None] - mids[None]).transpose(2, 0, 1))
    assert np.max(np.min(gaps, axis=1)) < 1e-5


def test_hull_candidate_is_uniform_over_the_polygon():
    # a tilted thin triangle with small corner disks: the polygon has more than three
    # corners; its draws against its area in vertical strips (exact from the polygon)
    from scipy import stats

    tri = np.array([[0.1, 0.1], [0.9, 0.5], [0.2, 0.3]])
    tr = np.array([[0.05, 0.08, 0.03]])
    rho = 0.01
    poly, tmp = np.empty((2 * free_region.HULL, 2)), np.empty((2 * free_region.HULL, 2))
    verts, offsets, areas = free_region.free_hulls(tri.reshape(1, 6), tr, 1, rho, False)
    p = verts[offsets[0]:offsets[1]]
    assert len(p) > 3
    rng = np.random.default_rng(0)
    xs = []
    for _ in range(20000):
        ok, x, y = free_region.hull_candidate(verts, offsets, 0, tri.reshape(1, 6), tr, rho,
                                              True, rng)
        assert _polygon_holds(p, np.array([x]), np.array([y]))[0]
        xs.append(x)
    edges = np.linspace(p[:, 0].min(), p[:, 0].max(), 11)
    # the polygon's area left of each x (exact: clip it at that x)
    fine = np.linspace(p[:, 0].min(), p[:, 0].max(), 20001)
    yy = np.linspace(p[:, 1].min(), p[:, 1].max(), 2001)
    X, Y = np.meshgrid(fine, yy, indexing="ij")
    width = _polygon_holds(p, X, Y).sum(axis=1).astype(float)
    cum = np.concatenate([[0], np.cumsum(0.5 * (width[1:] + width[:-1]))])
    expected = np.diff(np.interp(edges, fine, cum))
    got = np.histogram(xs, edges)[0]
    assert stats.chisquare(got, expected / expected.sum() * got.sum()).pvalue > 1e-3
    assert abs(areas[0] - cum[-1] * (fine[1] - fine[0]) * (yy[1] - yy[0])) < 0.02 * areas[0]
