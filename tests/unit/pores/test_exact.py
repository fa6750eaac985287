"""The exact continuum pores (fracpack.pores.exact, .tangent) against brute-force clearance
sums, closed forms and Euler's count of Voronoi vertices on the torus."""

import numpy as np
import pytest

from fracpack import disks, pores
from fracpack.errors import ConfigError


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
    from fracpack.dt import place
    ds = disks.power_law_disks(1.5, 300, 0.7, m=3)
    pk, _ = place.pack(ds.radii, "zero", np.random.default_rng(5))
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
    from fracpack.dt import place
    ds = disks.power_law_disks(1.5, N, phi, m=m)
    pk, _ = place.pack(ds.radii, bc, np.random.default_rng(seed))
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
    from fracpack.dt.trim import trim
    from fracpack.packing import Packing
    pos, r = zero_packing
    tp = trim(Packing(positions=pos, radii=r, attrs={"bc": "zero"}), 0.9)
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
