import numpy as np
import pytest

from fracpack.geometry import contact_pairs, disk_square_overlap, max_overlap, max_wall_excess


def brute_gaps(pos, r, bc):
    d = pos[:, None, :] - pos[None, :, :]
    if bc == "periodic":
        d -= np.round(d)
    gap = np.hypot(d[..., 0], d[..., 1]) - r[:, None] - r[None, :]
    i, j = np.triu_indices(len(r), 1)
    return i, j, gap[i, j]


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_contact_pairs_match_the_all_pairs_sum(bc):
    rng = np.random.default_rng(0)
    pos = rng.random((400, 2))
    r = rng.permutation(0.002 + 0.05 * rng.random(400) ** 4)  # polydisperse, unsorted
    i, j, gap = contact_pairs(pos, r, bc)
    bi, bj, bgap = brute_gaps(pos, r, bc)
    close = bgap < 0
    assert set(zip(i.tolist(), j.tolist())) == set(zip(bi[close].tolist(), bj[close].tolist()))
    np.testing.assert_allclose(np.sort(gap), np.sort(bgap[close]), rtol=1e-12, atol=1e-15)
    assert max_overlap(pos, r, bc) == pytest.approx(-bgap.min())


def test_small_disk_before_a_large_one_is_seen():
    pos = np.array([[0.5, 0.5], [0.5, 0.65]])
    r = np.array([0.01, 0.145])
    assert max_overlap(pos, r, "zero") == pytest.approx(0.005)


def test_wall_excess():
    pos = np.array([[0.05, 0.5], [0.5, 0.97]])
    r = np.array([0.06, 0.02])
    assert max_wall_excess(pos, r) == pytest.approx(0.01)


def polygon_square_area(cx, cy, r, lo=0.0, hi=1.0, n=4096):
    """Area of the regular n-gon inscribed in the circle, clipped to the square.

    Sutherland-Hodgman clipping against the four edges, then the shoelace
    formula: an independent reference for the circle-square area (the n-gon
    misses (2 pi / n)^2 / 6 of the disk, about 4e-7 at n = 4096).
    """
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    poly = list(zip(cx + r * np.cos(t), cy + r * np.sin(t)))
    for axis, bound, keep_below in ((0, lo, False), (0, hi, True), (1, lo, False), (1, hi, True)):
        def inside(p):
            return p[axis] <= bound if keep_below else p[axis] >= bound
        out = []
        for k, cur in enumerate(poly):
            prev = poly[k - 1]
            if inside(cur) != inside(prev):
                f = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append((prev[0] + f * (cur[0] - prev[0]), prev[1] + f * (cur[1] - prev[1])))
            if inside(cur):
                out.append(cur)
        poly = out
        if not poly:
            return 0.0
    x, y = np.array(poly).T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_disk_square_overlap_against_clipped_polygons():
    rng = np.random.default_rng(7)
    r = rng.uniform(0.01, 0.4, 60)
    pos = rng.uniform(-0.3, 1.3, (60, 2))
    pos[:10] = rng.choice([0.0, 1.0], (10, 2)) + rng.uniform(-0.05, 0.05, (10, 2))  # corners
    got = disk_square_overlap(pos, r)
    ref = np.array([polygon_square_area(x, y, s) for (x, y), s in zip(pos, r)])
    # the n-gon's deficit bounds the reference's error: 1e-6 of each disk's area
    assert np.all(np.abs(got - ref) <= 1e-6 * np.pi * r**2) and np.all(got >= 0)
    assert (got > 0).sum() > 30 and (got < np.pi * r**2 * (1 - 1e-3)).sum() > 20   # real cuts
    # closed forms: inside, centred on an edge, on a corner, outside, a disk bigger than the square
    c = disk_square_overlap([[0.5, 0.5], [0.0, 0.4], [1.0, 1.0], [1.5, 0.5], [0.5, 0.5]],
                            [0.1, 0.1, 0.1, 0.2, 2.0])
    np.testing.assert_allclose(c, [np.pi * 0.01, np.pi * 0.005, np.pi * 0.0025, 0.0, 1.0],
                               rtol=1e-13, atol=1e-15)
    # another square: a translation of the problem
    np.testing.assert_allclose(disk_square_overlap(pos * 2 - 1, r * 2, -1.0, 1.0), 4 * got,
                               rtol=1e-10, atol=1e-12)
