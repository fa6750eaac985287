"""Tests of fracpack.pores against independent references.

References: the literal step-by-step erosion, scipy.ndimage's chamfer
transforms, analytic shapes (circles, squares, power-law lists), brute-force
clearance sums, and Euler's count of Voronoi vertices on the torus.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import ndimage

from fracpack import disks, pores
from fracpack.disks import ConfigError


def rsa(radii, rng, bc="periodic", tries=20000):
    """Brute-force random sequential addition (small N): an independent packer."""
    pos = np.empty((0, 2))
    placed = np.empty(0)
    for r in radii:
        for _ in range(tries):
            p = rng.random(2)
            if bc == "zero" and (np.any(p < r) or np.any(p > 1 - r)):
                continue
            d = pos - p
            if bc == "periodic":
                d -= np.round(d)
            if np.all(np.hypot(d[:, 0], d[:, 1]) >= placed + r):
                pos = np.vstack([pos, p])
                placed = np.append(placed, r)
                break
        else:
            raise RuntimeError("RSA jammed")
    return pos, placed


@pytest.fixture(scope="module")
def packing():
    ds = disks.power_law_disks(1.5, 400, 0.6, m=2)
    return rsa(ds.radii, np.random.default_rng(11))


def disk_image(P, cy, cx, rho):
    """Mass everywhere except the pixels whose centres lie within rho of (cy, cx)."""
    iy, ix = np.mgrid[0:P, 0:P]
    return ((iy - cy) ** 2 + (ix - cx) ** 2 <= rho**2).astype(np.uint8)


def same(a, b):
    return len(a[0]) == len(b[0]) and all(np.allclose(x, y) for x, y in zip(a, b))


# --- one pass == literal erosion -------------------------------------------------

@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(P=st.integers(3, 18), density=st.floats(0.3, 0.995), seed=st.integers(0, 2**31),
       nb=st.sampled_from([8, 4]), bc=st.sampled_from(["zero", "periodic"]),
       count=st.sampled_from(["pixels", "islands", "sequential"]))
def test_one_pass_equals_literal_erosion(P, density, seed, nb, bc, count):
    img = (np.random.default_rng(seed).random((P, P)) < density).astype(np.uint8)
    if bc == "periodic" and img.all():
        img[0, 0] = 0
    *lit, steps = pores.erosion_pores_literal(img, nb, bc, count, return_steps=True)
    assert same(pores.erosion_pores(img, nb, bc, count), lit)
    np.testing.assert_array_equal(pores.distance_transform(img, nb, bc), steps)


def sequential_erosion(img, nb, bc):
    """The study's erosion, pixel by pixel, in plain Python (reference of "sequential").

    Each step fixes the pore pixels that touch a zero pixel, then removes them
    one at a time in row-major order; a pixel is recorded when all its
    neighbours are zero at the moment it is removed.
    """
    P = len(img)
    grid = [[int(v != 0) for v in row] for row in img]
    offsets = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
               if (dy, dx) != (0, 0) and (nb == 8 or dy == 0 or dx == 0)]

    def neighbour_values(y, x):
        for dy, dx in offsets:
            v, u = y + dy, x + dx
            if bc == "periodic":
                yield grid[v % P][u % P]
            elif 0 <= v < P and 0 <= u < P:
                yield grid[v][u]
            else:
                yield 0                                   # outside the square is mass

    found, step = [], 0
    while any(map(any, grid)):
        step += 1
        leaving = [(y, x) for y in range(P) for x in range(P)
                   if grid[y][x] and 0 in neighbour_values(y, x)]
        for y, x in leaving:
            if not any(neighbour_values(y, x)):
                found.append((y, x, step))
            grid[y][x] = 0
    return found


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(P=st.integers(3, 14), density=st.floats(0.5, 1.0), seed=st.integers(0, 2**31),
       nb=st.sampled_from([8, 4]), bc=st.sampled_from(["zero", "periodic"]))
def test_sequential_reading_equals_pixel_by_pixel_erosion(P, density, seed, nb, bc):
    img = (np.random.default_rng(seed).random((P, P)) < density).astype(np.uint8)
    if bc == "periodic" and img.all():
        img[seed % P, (seed // P) % P] = 0
    y, x, n = pores.erosion_pores(img, nb, bc, "sequential")
    assert sorted(zip(y.astype(int), x.astype(int), n)) == sorted(sequential_erosion(img, nb, bc))


def test_sequential_plateaus_keep_their_last_pixel():
    # a 4 x 4 pore: its 2 x 2 top leaves at step 2; in row-major order only
    # the last of the four has no pore neighbour left; a 1-wide ridge: its last pixel
    img = np.zeros((8, 8), np.uint8)
    img[2:6, 2:6] = 1
    for nb in (8, 4):
        y, x, n = pores.erosion_pores(img, nb, "zero", "sequential")
        top = n == n.max()
        assert list(zip(y[top], x[top])) == [(4, 4)] and n.max() == 2
    ridge = np.zeros((5, 9), np.uint8)
    ridge[2, 1:8] = 1
    img = np.zeros((9, 9), np.uint8)
    img[:5] = ridge
    y, x, n = pores.erosion_pores(img, 8, "zero", "sequential")
    assert list(zip(y, x, n)) == [(2, 7, 1)]
    y, x, n = pores.erosion_pores(img, 8, "zero", "pixels")
    assert len(n) == 7


@pytest.mark.parametrize("nb,metric", [(8, "chessboard"), (4, "taxicab")])
def test_distance_transform_matches_scipy_with_walls(nb, metric):
    img = (np.random.default_rng(5).random((60, 60)) < 0.97).astype(np.uint8)
    ref = ndimage.distance_transform_cdt(np.pad(img, 1), metric=metric)[1:-1, 1:-1]
    np.testing.assert_array_equal(pores.distance_transform(img, nb, "zero"), ref)


def test_plateau_counts_pixel_by_pixel():
    # a 4 x 4 pore: the central 2 x 2 all vanish at step 2 -> four disks, one island
    img = np.zeros((8, 8), np.uint8)
    img[2:6, 2:6] = 1
    y, x, n = pores.erosion_pores(img, 8, "zero", "pixels")
    assert sorted(zip(y, x)) == [(3, 3), (3, 4), (4, 3), (4, 4)] and set(n) == {2}
    y, x, n = pores.erosion_pores(img, 8, "zero", "islands")
    assert [list(y), list(x), list(n)] == [[3.5], [3.5], [2]]


# --- analytic shapes ---------------------------------------------------------------

@pytest.mark.parametrize("rho", [4.3, 9.7, 17.2])
def test_circular_pore(rho):
    P, c = 64, 31.0
    img = disk_image(P, c, c, rho)
    # city-block front is a diamond: one island of radius about rho (pixel centres -> +1)
    y, x, n = pores.erosion_pores(img, 4, "zero", "islands")
    assert len(n) == 1 and (y[0], x[0]) == (c, c) and rho <= n[0] <= rho + 1
    # pixel by pixel, the same largest disk (the 4-neighbour rule also records
    # pixels whose larger neighbour is diagonal: smaller disks around it)
    y4, x4, n4 = pores.erosion_pores(img, 4, "zero", "pixels")
    assert np.sum(n4 == n4.max()) == 1 and n4.max() == n[0]
    # chessboard front is a square: one island at the centre, radius about rho/sqrt(2)
    y, x, n = pores.erosion_pores(img, 8, "zero", "islands")
    assert len(n) == 1 and np.allclose((y[0], x[0]), (c, c))
    assert rho / np.sqrt(2) <= n[0] <= rho / np.sqrt(2) + 1


@pytest.mark.parametrize("side", [5, 6, 11, 16])
@pytest.mark.parametrize("nb", [8, 4])
def test_square_pore_gives_inscribed_circle(side, nb):
    P, lo = 40, 7
    img = np.zeros((P, P), np.uint8)
    img[lo:lo + side, lo:lo + side] = 1
    y, x, n = pores.erosion_pores(img, nb, "zero", "islands")
    centre = lo + (side - 1) / 2
    assert len(n) == 1 and np.allclose((y[0], x[0]), (centre, centre))
    assert abs(n[0] - side / 2) <= 0.5                  # inscribed radius side/2, +- half a pixel
    yp, xp, n_pix = pores.erosion_pores(img, nb, "zero", "pixels")
    central = n_pix == n_pix.max()
    assert n_pix.max() == n[0] and central.sum() == (1 if side % 2 else 4)
    # the 4-neighbour rule also records every pixel of the diagonals (their
    # larger neighbours are diagonal ones), with radius = distance to the edge
    if nb == 8:
        assert central.all()
    else:
        on_diag = np.abs(yp - centre) == np.abs(xp - centre)
        assert on_diag.all() and len(n_pix) == 2 * side - side % 2
        assert np.array_equal(n_pix, np.minimum(yp - lo, lo + side - 1 - yp) + 1)


def test_mass_of_disk_set_gives_the_disks():
    # disks as pore: the 4-neighbour erosion returns each disk, centre and radius
    rng = np.random.default_rng(3)
    P = 256
    centres = np.array([[40.3, 50.8], [120.6, 60.1], [200.2, 190.7], [70.9, 180.4],
                        [160.5, 120.5]])
    rhos = rng.uniform(8, 30, len(centres))
    img = np.zeros((P, P), np.uint8)
    for (cy, cx), r in zip(centres, rhos):
        img |= disk_image(P, cy, cx, r)
    y, x, n = pores.erosion_pores(img, 4, "zero", "islands")
    assert len(n) == len(centres)
    for (cy, cx), r in zip(centres, rhos):
        k = np.argmin((y - cy) ** 2 + (x - cx) ** 2)
        assert np.hypot(y[k] - cy, x[k] - cx) <= 1.0
        assert r - 1 <= n[k] <= r + 1.5


# --- packings ------------------------------------------------------------------------

@pytest.mark.slow
def test_normalisation_and_raster_area(packing):
    pos, r = packing
    phi = np.pi * np.sum(r**2)
    ps = pores.find_pores(pos, r, "periodic", 1024)
    assert np.isclose(np.sum(np.pi * ps.radii**2) / ps.F_p, 1 - phi, rtol=1e-12)
    assert np.isclose(pores.pore_distribution(ps, 0.0) * ps.F_p, len(ps.radii))
    img = pores.rasterize(pos, r, 1024, "periodic")
    # pore pixel fraction: 1 - phi up to the pixels cut by the perimeter
    perimeter_pixels = 2 * np.pi * r.sum() * 1024
    assert abs(img.mean() - (1 - phi)) < 0.3 * perimeter_pixels / 1024**2


def test_periodic_seam_pore_found_once():
    P = 48
    img = np.zeros((P, P), np.uint8)
    img[np.ix_(np.r_[40:48, 0:9], np.r_[43:48, 0:6])] = 1        # pore across both seams
    for count in ("pixels", "islands"):
        y, x, n = pores.erosion_pores(img, 8, "periodic", count)
        ys, xs, ns = pores.erosion_pores(np.roll(img, (10, 8), axis=(0, 1)), 8, "periodic", count)
        a = sorted(zip(np.round(y, 9), np.round(x, 9), n))
        b = sorted(zip(np.round((ys - 10) % P, 9), np.round((xs - 8) % P, 9), ns))
        assert a == b
        if count == "islands":
            assert len(n) == 1


def test_periodic_packing_shift_invariance(packing):
    pos, r = packing
    P = 512
    pos = np.round(pos * 2**20) / 2**20                     # exact under pixel shifts
    a = pores.find_pores(pos, r, "periodic", P, 8, "islands")
    b = pores.find_pores((pos + (200 / P, 77 / P)) % 1.0, r, "periodic", P, 8, "islands")
    ka = sorted(zip(np.round(a.centers[:, 0] * P, 6) % P, np.round(a.centers[:, 1] * P, 6) % P,
                    a.radii))
    kb = sorted(zip(np.round(((b.centers[:, 0] - 200 / P) % 1) * P, 6) % P,
                    np.round(((b.centers[:, 1] - 77 / P) % 1) * P, 6) % P, b.radii))
    assert ka == kb


def test_same_input_same_bits(packing):
    pos, r = packing
    a = pores.find_pores(pos, r, "periodic", 512)
    b = pores.find_pores(pos, r, "periodic", 512)
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)


# --- exact continuum pores -----------------------------------------------------------

def clearance(x, pos, r):
    d = pos - x
    d -= np.round(d)
    return np.hypot(d[:, 0], d[:, 1]) - r


@pytest.mark.slow
def test_exact_pores_are_tangent_empty_complete_maxima(packing):
    pos, r = packing
    ex = pores.exact_pores(pos, r)
    assert ex.complete                                  # 2N vertices on the torus (Euler)
    rng = np.random.default_rng(0)
    for c, rho, trip, is_max in zip(ex.centers, ex.radii, ex.disks, ex.is_max):
        g = clearance(c, pos, r)
        np.testing.assert_allclose(g[trip], rho, rtol=1e-9, atol=1e-13)
        assert g.min() >= rho * (1 - 1e-9) - 1e-13
        if is_max:                                      # clearance falls in every direction
            ang = rng.uniform(0, 2 * np.pi, 16)
            probe = c + 1e-4 * rho * np.column_stack([np.cos(ang), np.sin(ang)])
            assert all(clearance(p, pos, r).min() < rho for p in probe)


def test_exact_and_pixel_radii_agree_for_small_gaps():
    # three disks around a gap a few pixels wide, in a sparse periodic box
    P = 1024
    R = 0.02
    side = 2 * R + 0.0005
    c0 = np.array([0.5, 0.5])
    tri = c0 + side / np.sqrt(3) * np.array([[np.cos(t), np.sin(t)] for t in
                                             (np.pi / 2, np.pi / 2 + 2 * np.pi / 3,
                                              np.pi / 2 + 4 * np.pi / 3)])
    pos = np.vstack([tri, [[0.1, 0.1], [0.9, 0.15], [0.15, 0.85], [0.85, 0.9]]])
    r = np.array([R, R, R, 0.05, 0.05, 0.05, 0.05])
    ex = pores.exact_pores(pos, r)
    c, rho = ex.pores()
    k = np.argmin(np.hypot(*(c - c0).T))
    assert np.hypot(*(c[k] - c0)) < 1e-12 and 2 < rho[k] * P < 6
    for nb in (8, 4):
        ps = pores.find_pores(pos, r, "periodic", P, nb, "islands")
        j = np.argmin(np.hypot(*(ps.centers - c0).T))
        assert abs(ps.radii[j] - rho[k]) * P <= 1.0
        assert np.hypot(*(ps.centers[j] - c0)) * P <= 1.5


@pytest.mark.slow
def test_pixel_radii_bracket_exact_radii(packing):
    # chessboard <= Euclidean <= city-block, up to a pixel: a check of both
    pos, r = packing
    c, rho = pores.exact_pores(pos, r).pores()
    P = 2048
    from scipy.spatial import cKDTree
    for nb in (8, 4):
        ps = pores.find_pores(pos, r, "periodic", P, nb, "pixels")
        tree = cKDTree(ps.centers, boxsize=1.0)
        for ci, ri in zip(c, rho):
            n = ps.radii[tree.query_ball_point(ci, 0.5 * ri + 2.0 / P)].max() * P
            if nb == 8:
                assert ri * P / np.sqrt(2) - 1 <= n <= ri * P + 1
            else:
                assert ri * P - 1 <= n <= np.sqrt(2) * ri * P + 2


# --- exact continuum pores with walls (bc = "zero") ------------------------------------

WALL_LINES = {-1: (0, 0.0), -2: (0, 1.0), -3: (1, 0.0), -4: (1, 1.0)}   # code: (axis, value)


def clearance_zero(x, pos, r):
    """Brute-force clearance at point x: distances to every disk, then to the four walls."""
    g = np.hypot(*(pos - x).T) - r
    return np.concatenate([g, [x[0], 1 - x[0], x[1], 1 - x[1]]])


def generator_distance(x, gen, pos, r):
    if gen >= 0:
        return np.hypot(*(x - pos[gen])) - r[gen]
    axis, value = WALL_LINES[gen]
    return abs(x[axis] - value)


@pytest.fixture(scope="module")
def zero_packing():
    from fracpack import dt
    ds = disks.power_law_disks(1.5, 300, 0.7, m=3)
    pk, _ = dt.pack(ds.radii, "zero", np.random.default_rng(5))
    return pk.positions, pk.radii


def corner_rho(x0, y0, r):
    # circle (rho, rho) tangent to x = 0, y = 0 and the disk: (x0-rho)^2 + (y0-rho)^2 = (rho+r)^2
    s = x0 + y0 + r
    return s - np.sqrt(s * s - (x0 * x0 + y0 * y0 - r * r))


@pytest.mark.parametrize("flip", [(0, 0), (1, 0), (0, 1), (1, 1)])
def test_exact_corner_pore_closed_form(flip):
    # one disk near a corner (mirrored into each corner): the corner pore, the
    # saddle behind the disk, and the square's inscribed circle are all there is
    x0, y0, r = 0.12, 0.07, 0.04
    pos = np.array([[1 - x0 if flip[0] else x0, 1 - y0 if flip[1] else y0]])
    ex = pores.exact_pores(pos, [r], "zero")
    assert ex.complete and len(ex.radii) == 3                 # weighted count 2N + 2 = 4
    c, rho = ex.pores()
    k = np.argmin(rho)
    corner = np.array(flip, float)
    assert abs(rho[k] - corner_rho(x0, y0, r)) < 1e-12
    np.testing.assert_allclose(np.abs(c[k] - corner), rho[k], atol=1e-12)
    walls = {-1 - 0 - flip[0], -3 - flip[1]}                    # x = 0 or 1, y = 0 or 1
    assert set(ex.disks[ex.is_max][k]) == walls | {0}
    big = np.argmax(rho)                                        # the inscribed circle
    assert np.allclose(c[big], 0.5) and rho[big] == 0.5
    assert ex.disks[ex.is_max][big].tolist() == [-3, -2, -1]
    saddle = ~ex.is_max
    assert saddle.sum() == 1 and set(ex.disks[saddle][0]) == walls | {0}


@pytest.mark.parametrize("wall", [0, 1, 2, 3])
def test_exact_pore_between_two_disks_and_a_wall_closed_form(wall):
    # disks (x_i, y_i, r_i) near x = 0; the tangent circle (rho, y) has
    # rho = ((y - y_i)^2 + x_i^2 - r_i^2) / (2 (x_i + r_i)) for both i: a quadratic in y
    d = np.array([[0.1, 0.4, 0.06], [0.08, 0.55, 0.05], [0.6, 0.5, 0.1]])
    al = 1 / (2 * (d[:2, 0] + d[:2, 2]))
    cst = d[:2, 0] ** 2 - d[:2, 2] ** 2
    ys = np.roots([al[0] - al[1], -2 * (al[0] * d[0, 1] - al[1] * d[1, 1]),
                   al[0] * (d[0, 1] ** 2 + cst[0]) - al[1] * (d[1, 1] ** 2 + cst[1])]).real
    y = ys[(ys > d[0, 1]) & (ys < d[1, 1])][0]                  # the pore between the disks
    rho = al[0] * ((y - d[0, 1]) ** 2 + cst[0])
    # map x = 0 onto the requested wall by a symmetry of the square
    def to_wall(p):
        x, yy = p[..., 0], p[..., 1]
        return np.stack([(x, yy), (1 - x, yy), (yy, x), (yy, 1 - x)][wall], axis=-1)
    ex = pores.exact_pores(to_wall(d[:, :2]), d[:, 2], "zero")
    assert ex.complete
    c, rr = ex.pores()
    k = np.argmin(np.hypot(*(c - to_wall(np.array([rho, y]))).T))
    assert abs(rr[k] - rho) < 1e-12 and np.hypot(*(c[k] - to_wall(np.array([rho, y])))) < 1e-12
    assert sorted(ex.disks[ex.is_max][k]) == sorted([-1 - wall, 0, 1])


def test_exact_zero_bc_pores_are_tangent_empty_and_classified(zero_packing):
    pos, r = zero_packing
    ex = pores.exact_pores(pos, r, "zero")
    assert ex.inside and ex.complete                      # 2N + 2 vertices (Euler, walls)
    assert np.any(ex.disks < 0) and np.any(ex.is_max & np.any(ex.disks < 0, axis=1))
    for c, rho, gens, is_max in zip(ex.centers, ex.radii, ex.disks, ex.is_max):
        g = clearance_zero(c, pos, r)
        assert g.min() >= rho - 1e-12                     # empty: no disk or wall intrudes
        for gen in gens:
            assert abs(generator_distance(c, gen, pos, r) - rho) <= 1e-9 * rho + 1e-13
        # directions from the centre to the three tangency points
        u = np.array([pos[gen] - c if gen >= 0 else
                      -np.eye(2)[WALL_LINES[gen][0]] * (1 if WALL_LINES[gen][1] == 0 else -1)
                      for gen in gens])
        ang = np.sort(np.arctan2(u[:, 1], u[:, 0]))
        gaps = np.diff(np.append(ang, ang[0] + 2 * np.pi))
        h = 1e-4 * rho
        if is_max:                                        # clearance falls every way
            probe = np.linspace(0, 2 * np.pi, 16, endpoint=False)
            assert all(clearance_zero(c + h * np.array([np.cos(t), np.sin(t)]), pos, r).min()
                       < rho for t in probe)
        else:                                             # and rises away from all three
            assert gaps.max() > np.pi
            t = ang[np.argmax(gaps)] + gaps.max() / 2
            assert clearance_zero(c + h * np.array([np.cos(t), np.sin(t)]), pos, r).min() > rho


def brute_force_tangent_circles(pos, r):
    """Every empty circle tangent to three of {disks, walls}: all triples, numpy, O(N^3).

    Independent of the library's solver: each generator is a row of
    a.(x, y) + e rho = b (walls) or a circle; circle j minus circle 0 is linear;
    (x, y) = u + v rho by Cramer's rule, then circle 0 gives a quadratic in rho.
    Singular (x, y) blocks are the two-opposite-walls triples (rho = 1/2 fixed)
    and three walls; they are solved apart.
    """
    from itertools import combinations
    N = len(r)
    walls = {N: ((1, 0), 0.0), N + 1: ((-1, 0), -1.0), N + 2: ((0, 1), 0.0),
             N + 3: ((0, -1), -1.0)}            # n.p - rho = d
    out = []
    for tri in combinations(range(N + 4), 3):
        ds = [g for g in tri if g < N]
        ws = [g for g in tri if g >= N]
        if not ds:
            out.append((0.5, 0.5, 0.5, tri))            # the inscribed circle
            continue
        c0, r0 = pos[ds[0]], r[ds[0]]
        rows = []
        for g in ds[1:]:
            rows.append((2 * (pos[g] - c0), 2 * (r[g] - r0),
                         pos[g] @ pos[g] - c0 @ c0 - r[g] ** 2 + r0 ** 2))
        for g in ws:
            n, dd = walls[g]
            rows.append((np.array(n, float), -1.0, dd))
        M = np.array([rows[0][0], rows[1][0]])
        e = np.array([rows[0][1], rows[1][1]])
        b = np.array([rows[0][2], rows[1][2]])
        if abs(np.linalg.det(M)) < 1e-12:
            if len(ws) == 2 and np.allclose(M[0], -M[1]):          # opposite walls
                axis = int(np.argmax(np.abs(M[0])))            # centre on the mid-line
                disc = (0.5 + r0) ** 2 - (0.5 - c0[axis]) ** 2
                for s in ((-1, 1) if disc >= 0 else ()):
                    q = np.full(2, 0.5)
                    q[1 - axis] = c0[1 - axis] + s * np.sqrt(disc)
                    out.append((q[0], q[1], 0.5, tri))
            continue
        u = np.linalg.solve(M, b)
        v = np.linalg.solve(M, -e)
        w0 = u - c0
        A = v @ v - 1
        B = 2 * (w0 @ v - r0)
        C = w0 @ w0 - r0 ** 2
        for rho in np.roots([A, B, C]):
            if abs(rho.imag) < 1e-12 and rho.real > 0:
                p = u + v * rho.real
                out.append((p[0], p[1], rho.real, tri))
    keep = [o for o in out
            if clearance_zero(np.array(o[:2]), pos, r).min() >= o[2] * (1 - 1e-9) - 1e-13]
    # one per circle (the inscribed circle is tangent to four walls, so four triples)
    uniq = {}
    for x, y, rho, tri in keep:
        uniq.setdefault((round(x, 9), round(y, 9), round(rho, 9)), (x, y, rho, tri))
    return np.array([v[:3] for v in uniq.values()])


def small_packing(bc, N, phi, m, seed, brute_force):
    """A small DT packing and its brute-force tangent circles: (positions, radii, circles)."""
    from fracpack import dt
    ds = disks.power_law_disks(1.5, N, phi, m=m)
    pk, _ = dt.pack(ds.radii, bc, np.random.default_rng(seed))
    return pk.positions, pk.radii, brute_force(pk.positions, pk.radii)


@pytest.fixture(scope="module")
def small_zero_packing():
    """A zero-BC DT packing and its brute-force tangent circles."""
    return small_packing("zero", 60, 0.6, 3, 2, brute_force_tangent_circles)


@pytest.mark.slow
def test_exact_zero_bc_matches_brute_force_enumeration(small_zero_packing):
    pos, r, ref = small_zero_packing
    ex = pores.exact_pores(pos, r, "zero")
    four = np.isclose(ref[:, 2], 0.5) & np.all(np.isclose(ref[:, :2], 0.5), axis=1)
    assert len(ref) + four.sum() == 2 * len(r) + 2           # the rule holds for the reference
    assert ex.complete and len(ex.radii) == len(ref)
    a = ref[np.lexsort(ref.T[::-1])]
    got = np.column_stack([ex.centers, ex.radii])
    b = got[np.lexsort(got.T[::-1])]
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-10)


def brute_force_periodic_tangent_circles(pos, r):
    """Every empty circle tangent to three disks on the unit torus: all triples, O(N^3).

    Small circles only (disks and circles well under half the box): each
    triple is unwrapped about its first disk by the minimum image; circle j
    minus circle i is linear in (x, y, rho), Cramer's rule, then a quadratic.
    """
    from itertools import combinations
    out = []
    for i, j, k in combinations(range(len(r)), 3):
        c = np.array([pos[i], pos[j], pos[k]])
        c[1:] = c[0] + (c[1:] - c[0]) - np.round(c[1:] - c[0])
        rr = r[[i, j, k]]
        M = 2 * (c[1:] - c[0])
        e = 2 * (rr[1:] - rr[0])
        b = (c[1:] ** 2).sum(1) - (c[0] ** 2).sum() - rr[1:] ** 2 + rr[0] ** 2
        if abs(np.linalg.det(M)) < 1e-14:
            continue
        u, v = np.linalg.solve(M, b), np.linalg.solve(M, -e)
        w0 = u - c[0]
        for rho in np.roots([v @ v - 1, 2 * (w0 @ v - rr[0]), w0 @ w0 - rr[0] ** 2]):
            if abs(rho.imag) < 1e-12 and 0 < rho.real < 0.2:
                p = (u + v * rho.real) % 1.0
                if clearance(p, pos, r).min() >= rho.real * (1 - 1e-9) - 1e-13:
                    out.append((p[0], p[1], rho.real))
    return np.array(out)


@pytest.fixture(scope="module")
def small_periodic_packing():
    """A periodic DT packing and its brute-force tangent circles."""
    return small_packing("periodic", 48, 0.7, 4, 4, brute_force_periodic_tangent_circles)


def sorted_rows(a):
    a = np.asarray(a)
    return a[np.lexsort(np.round(a, 9).T[::-1])]


@pytest.mark.slow
def test_exact_periodic_matches_brute_force_enumeration(small_periodic_packing):
    pos, r, ref = small_periodic_packing
    ex = pores.exact_pores(pos, r)
    assert len(ref) == 2 * len(r) and ex.complete      # Euler's count holds for the reference
    np.testing.assert_allclose(sorted_rows(np.column_stack([ex.centers, ex.radii])),
                               sorted_rows(ref), rtol=0, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("bc", ["periodic", "zero"])
def test_exact_edge_following_alone_finds_every_vertex(bc, small_periodic_packing,
                                                       small_zero_packing, monkeypatch):
    # no seed triple at all: a first vertex of each disk comes from the edge
    # to its nearest generator, every other one from following edges
    from fracpack.pores import exact
    pos, r, ref = small_periodic_packing if bc == "periodic" else small_zero_packing
    seeds = exact._seed_triples
    monkeypatch.setattr(exact, "_seed_triples",
                        lambda *a: tuple(x[:0] for x in seeds(*a)))
    ex = pores.exact_pores(pos, r, bc)
    assert ex.complete
    np.testing.assert_allclose(sorted_rows(np.column_stack([ex.centers, ex.radii])),
                               sorted_rows(ref), rtol=0, atol=1e-10)


@pytest.mark.parametrize("sym", range(8))
def test_exact_zero_bc_symmetries_of_the_square(zero_packing, sym):
    # the 8 symmetries of the square permute the walls; the pores must follow
    pos, r = zero_packing
    ref = pores.exact_pores(pos, r, "zero")
    quarter = np.array([[0, -1], [1, 0]])
    M = np.linalg.matrix_power(quarter, sym % 4) @ (np.diag([-1, 1]) if sym >= 4 else np.eye(2))
    move = lambda p: (p - 0.5) @ M.T + 0.5                      # noqa: E731
    ex = pores.exact_pores(move(pos), r, "zero")
    assert ex.complete and len(ex.radii) == len(ref.radii)
    a = np.column_stack([move(ref.centers), ref.radii, ref.is_max])
    b = np.column_stack([ex.centers, ex.radii, ex.is_max])
    a = a[np.lexsort(np.round(a, 9).T[::-1])]
    b = b[np.lexsort(np.round(b, 9).T[::-1])]
    np.testing.assert_allclose(b, a, atol=1e-10)


def test_exact_and_pixel_radii_agree_for_small_wall_gaps():
    # pores of about 3 pixels where walls take part: two disks on x = 0, two
    # disks under y = 1, one disk in the corner (1, 0); big disks elsewhere
    P = 1024
    R, h, g = 0.012, 0.0005, 0.0002
    y0 = 0.5 + 0.37 / P                                          # off the pixel grid
    pos = np.array([[R + h, y0 - R - g / 2], [R + h, y0 + R + g / 2],
                    [0.3 - R - g / 2, 1 - R - h], [0.3 + R + g / 2, 1 - R - h],
                    [1 - 0.0128, 0.0131], [0.6, 0.35], [0.7, 0.75], [0.3, 0.6]])
    r = np.array([R, R, R, R, 0.011, 0.05, 0.05, 0.05])
    ex = pores.exact_pores(pos, r, "zero")
    assert ex.complete
    c, rho = ex.pores()
    for target, wall in (((0.0, y0), -1), ((0.3, 1.0), -4), ((1.0, 0.0), -2)):
        k = np.argmin(np.hypot(*(c - target).T))
        assert wall in ex.disks[ex.is_max][k] and 2 < rho[k] * P < 4
        for nb in (8, 4):
            ps = pores.find_pores(pos, r, "zero", P, nb, "islands")
            j = np.argmin(np.hypot(*(ps.centers - c[k]).T))
            assert abs(ps.radii[j] - rho[k]) * P <= 1.0
            assert np.hypot(*(ps.centers[j] - c[k])) * P <= 1.5


def test_exact_zero_bc_trimmed_packing_has_no_count_rule(zero_packing):
    # trimming rescales the kept disks onto the square, so some cross a wall:
    # the circles stay exact and empty, but no vertex count applies
    from fracpack import dt, io
    pos, r = zero_packing
    tp = dt.trim(io.Packing(positions=pos, radii=r, attrs={"bc": "zero"}), 0.9)
    ex = pores.exact_pores(tp.positions, tp.radii, "zero")
    assert not ex.inside and ex.expected is None and not ex.complete
    pos, r = tp.positions, tp.radii
    for c, rho, gens in zip(ex.centers, ex.radii, ex.disks):
        assert clearance_zero(c, pos, r).min() >= rho - 1e-12
        for gen in gens:
            assert abs(generator_distance(c, gen, pos, r) - rho) <= 1e-9 * rho + 1e-13

def test_exact_zero_bc_bad_input():
    with pytest.raises(ConfigError, match="unit square"):
        pores.exact_pores([[1.2, 0.5]], [0.01], "zero")
    with pytest.raises(ConfigError, match="N = 2"):
        pores.exact_pores([[0.2, 0.5], [0.7, 0.5]], [0.01, 0.01], "periodic")


# --- parameters ------------------------------------------------------------------------

def test_parameters_of_a_power_law_pore_list():
    # pore radii r_k = r0 k^(-1/Dp) -> #{r_p >= r} ~ r^-Dp; S_d and <r>_p by hand
    Dp, K = 1.6, 20000
    rp = 1e-2 * np.arange(1, K + 1) ** (-1 / Dp)
    disk_r = np.geomspace(1e-4, 2e-2, 300)
    ps = pores.pore_set(np.zeros((K, 2)), rp, disk_r)
    a = disk_r.min()
    par = pores.pore_parameters(ps, disk_r, p_range=(1.0, 5.0))
    assert abs(par["D_p"] - Dp) < 0.02
    d = 2 * (1 - np.pi * np.sum(disk_r**2)) / (2 * np.pi * disk_r.sum())
    assert np.isclose(par["d"], d) and np.isclose(par["d_over_a"], d / a)
    assert np.isclose(par["S_d"], np.sum(rp[rp > d] ** 2) / np.sum(rp**2))
    assert np.isclose(par["mean_rp_over_d"] * d, np.sum(rp**3) / np.sum(rp**2))
    assert np.isclose(par["Np_d"] * ps.F_p, np.sum(rp >= d))


def test_pore_fit_reported_only_over_a_range():
    # N_p ~ r^-Dp from a (the smallest disk) up to r_max: a fit over [a, r_max]
    # is reported when r_max/a >= FIT_MIN_SPAN and the range holds >= FIT_MIN_RADII
    # distinct radii; otherwise "no range" (NaN, the only NaN a fit gives)
    Dp = 1.6
    disk_r = np.geomspace(1e-3, 2e-2, 300)
    a = disk_r.min()

    def params(rp, **kw):
        return pores.pore_parameters(pores.pore_set(np.zeros((rp.size, 2)), rp, disk_r),
                                     disk_r, **kw)

    wide = a * 30 * np.arange(1, 20001) ** (-1 / Dp)      # pores up to 30 a
    par = params(wide)
    assert abs(par["D_p"] - Dp) < 0.05 and par["D_p_err"] > 0
    assert par["p_hi"] == pytest.approx(np.sort(wide)[-pores.FIT_TOP_COUNT] / a)
    short = wide[wide <= 0.99 * pores.FIT_MIN_SPAN * a]   # radii stop under 4 a
    par = params(short)
    assert np.isnan(par["D_p"]) and np.isnan(par["D_p_err"])
    # the same span as `wide`, but a staircase of 9 distinct radii (pixel radii)
    steps = a * np.round(np.geomspace(1, 30, pores.FIT_MIN_RADII - 1))
    par = params(np.repeat(steps, 50))
    assert np.isnan(par["D_p"])
    assert np.isfinite(params(np.repeat(a * np.geomspace(1, 30, pores.FIT_MIN_RADII), 50))["D_p"])
    # D_c over [a, R] (R/a = 20): the disks make the range whatever the pores do
    assert np.isfinite(params(short)["D_c"])
    # fewer than FIT_TOP_COUNT pores: the default upper end does not exist
    assert np.isnan(params(wide[:5])["D_p"])


# --- bad input -------------------------------------------------------------------------

# (the ranges of pixels and the other settings: tests/unit/test_settings.py)
@pytest.mark.parametrize("kw,field", [({"neighbourhood": 6}, "neighbourhood"),
                                      ({"bc": "open"}, "bc"), ({"reading": "all"}, "reading")])
def test_bad_input_names_the_field(kw, field):
    args = {"positions": [[0.5, 0.5]], "radii": [0.1], "bc": "periodic", "pixels": 64}
    args.update(kw)
    with pytest.raises(ConfigError, match=field):
        pores.find_pores(**args)


def test_periodic_image_without_mass_is_an_error():
    with pytest.raises(ConfigError, match="no mass"):
        pores.erosion_pores(np.ones((5, 5), np.uint8), 8, "periodic")


# --- files: CLI, case summary, Table II ---------------------------------------------------

def test_cli_summary_and_table_round_trip(packing, tmp_path):
    from fracpack import cli, io, plots_pores, stages

    pos, r = packing
    files = []
    for k in range(2):
        attrs = {"protocol": "dt", "bc": "periodic", "D": 1.5, "ratio": 14.1, "m": 2,
                 "seed": 1, "trial": k}
        kf = tmp_path / f"packing-{k}.h5"
        io.write_packing(kf, io.Packing(positions=(pos + 0.1 * k) % 1.0, radii=r, attrs=attrs))
        pf = tmp_path / f"pores-{k}.h5"
        assert cli.main(["pores", str(kf), "--pixels", "512", "--p-range", "0.2", "auto",
                         "--out", str(pf)]) == 0
        files.append((pf, kf))
    data, attrs = io.read_h5(files[0][0])
    assert data["centers"].shape == (attrs["K"], 2) and data["radii"].shape == (attrs["K"],)
    assert attrs["pixels"] == 512 and np.isclose(attrs["phi"], np.pi * np.sum(r**2))
    assert np.isclose(attrs["F_p"], np.pi * np.sum(data["radii"] ** 2) / (1 - attrs["phi"]))
    sdata, sattrs = stages.summarize_pores([f[0] for f in files], [f[1] for f in files])
    per_trial = [io.read_h5(f[0])[1]["S_pcov"] for f in files]
    assert np.isclose(sattrs["S_pcov"], np.mean(per_trial))
    assert np.isclose(sattrs["S_pcov_sem"], np.std(per_trial, ddof=1) / np.sqrt(2))
    assert sdata["Np"].shape == (2, pores.CURVE_POINTS)
    _, one = stages.summarize_pores([files[0][0]], [files[0][1]])      # one trial: no error (NaN)
    assert one["S_pcov"] == per_trial[0] and np.isnan(one["S_pcov_sem"])
    out = [tmp_path / f"t.{e}" for e in ("csv", "md", "tex")]
    plots_pores.write_pores_table([("c1", sattrs)], *out, alpha={"c1": (1.49, 0.01)})
    import pandas as pd
    row = pd.read_csv(out[0]).iloc[0]
    assert np.isclose(row["S_pcov"], sattrs["S_pcov"], rtol=1e-5) and row["alpha"] == 1.49
    assert np.isclose(row["Np_d"], sattrs["Np_d"], rtol=1e-5)
    assert "| c1 |" in out[1].read_text() and r"\end{tabular}" in out[2].read_text()


# --- the erosion picture's window --------------------------------------------------

def brute_window_counts(iy, ix, P, size, bc, starts):
    """Points in each candidate window, counted point by point (the reference)."""
    def inside(v, a):
        return (v - a) % P < size if bc == "periodic" else (v >= a) & (v < a + size)
    return np.array([[np.sum(inside(iy, a) & inside(ix, b)) for b in starts] for a in starts])


@pytest.mark.parametrize("bc", ["periodic", "zero"])
@pytest.mark.parametrize("P,size,stride", [(50, 7, 2), (64, 16, 3), (40, 40, 5), (33, 5, 1)])
def test_densest_window_counts_every_candidate_exactly(bc, P, size, stride):
    rng = np.random.default_rng(P + size)
    iy, ix = rng.integers(0, P, 300), rng.integers(0, P, 300)
    iy[:40], ix[:40] = rng.integers(0, 6, 40), P - 1 - rng.integers(0, 6, 40)   # at the seam
    origin, count, counts = pores.densest_window(iy, ix, P, size, bc, stride)
    starts = pores.window_starts(P, size, bc, stride)
    ref = brute_window_counts(iy, ix, P, size, bc, starts)
    assert np.array_equal(counts, ref)
    assert count == ref.max() and origin[0] in starts and origin[1] in starts
    if bc == "zero":
        assert starts.max() == P - size and origin[0] + size <= P


@pytest.mark.parametrize("bc", ["periodic", "zero"])
def test_erosion_window_holds_the_most_pores(bc):
    """Against the literal step-by-step erosion of the same raster, window by window."""
    ds = disks.power_law_disks(1.5, 200, 0.6, m=2)
    pos, rad = rsa(ds.radii, np.random.default_rng(3), bc=bc)
    P, size = 160, 24
    win = pores.erosion_window(pos, rad, bc, pixels=P, size=size)
    y, x, n = pores.erosion_pores_literal(pores.rasterize(pos, rad, P, bc), 8, bc)
    iy, ix = y.astype(int), x.astype(int)
    starts = pores.window_starts(P, size, bc, max(1, size // 8))
    ref = brute_window_counts(iy, ix, P, size, bc, starts)
    y0, x0 = win.origin
    assert len(win.pore_steps) == ref.max()                 # the maximum pore count
    assert ref.max() > np.median(ref)                       # a real choice, not any window
    # the pores drawn are the literal erosion's pores in the window, with their steps
    inside = ((iy - y0) % P < size) & ((ix - x0) % P < size)
    got = sorted(zip(win.pore_yx[:, 0], win.pore_yx[:, 1], win.pore_steps))
    want = sorted(zip((iy[inside] - y0) % P, (ix[inside] - x0) % P, n[inside]))
    assert np.allclose(np.array(got, dtype=float), np.array(want, dtype=float))
    # and the map is the distance map's window: the step of each pore's pixel is its radius
    assert all(win.map[int(a), int(b)] == s for a, b, s in got)
