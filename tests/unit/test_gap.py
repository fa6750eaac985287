"""Tests of the space-filling bearing (fracpack.gap).

Independent references: the geometry conditions of the construction checked
directly; an exact integer generation of the (0, 0) member (its circles have
integer curvature b, sqrt(2) x b and y b, so inversions and reflections act on
integer vectors and tangency is an exact integer identity); brute-force O(N^2)
pair checks at small N.
"""

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import cKDTree

from fracpack import gap
from fracpack.errors import ConfigError
from fracpack.io.layouts import read_packing, write_packing

R00 = 0.25  # largest radius of the (0, 0) member, strip units


def strip(ratio, n1=0, n2=0):
    geo = gap.bearing_geometry(n1, n2)
    return gap.generate_strip(max(geo.r1, geo.r2) / ratio, n1, n2)


# ---------------------------------------------------------------- geometry

def invert(c, r, o, rho_sq):
    c, o = np.asarray(c, float), np.asarray(o, float)
    s = rho_sq / (np.sum((c - o) ** 2) - r * r)
    return o + s * (c - o), abs(s) * r


def test_spec_numbers_for_the_study_member():
    g = gap.bearing_geometry(0, 0)
    assert gap.z_k(0) == pytest.approx(4.0, rel=1e-15)
    assert g.half_period == pytest.approx(1 / (2 * math.sqrt(2)), rel=1e-15)
    assert g.period == pytest.approx(0.70710678, abs=1e-8)
    assert (g.r1, g.r2) == (pytest.approx(0.25), pytest.approx(0.25))
    assert g.rho1_sq == pytest.approx(0.5) and g.rho2_sq == pytest.approx(0.5)


@pytest.mark.parametrize("n1,n2", [(0, 0), (1, 0), (0, 2), (3, 0)])
def test_construction_conditions(n1, n2):
    g = gap.bearing_geometry(n1, n2)
    c1, c2 = (0.0, 1 - g.r1), (0.0, g.r2)
    assert g.r1 + g.r2 == pytest.approx(0.5)             # T - C1 - C2 - B touch
    # I2 fixes C1 (orthogonal) and sends C2, which passes through its centre, to T:
    # the top point of C2 goes to y = 1.
    assert invert(c1, g.r1, (0, 0), g.rho2_sq)[1] == pytest.approx(g.r1, rel=1e-12)
    assert g.rho2_sq / (2 * g.r2) == pytest.approx(1.0)
    assert invert(c2, g.r2, (0, 1), g.rho1_sq)[1] == pytest.approx(g.r2, rel=1e-12)
    assert g.rho1_sq / (2 * g.r1) == pytest.approx(1.0)
    # I1 and I2 orthogonal; each meets the mirror x = a_s at pi/(n+3).
    assert g.rho1_sq + g.rho2_sq == pytest.approx(1.0)
    for rho_sq, n in ((g.rho1_sq, n1), (g.rho2_sq, n2)):
        angle = math.acos(g.half_period / math.sqrt(rho_sq))
        assert angle == pytest.approx(math.pi / (n + 3), rel=1e-12)


@pytest.mark.parametrize("bad", [dict(n1=4), dict(n1=1, n2=1), dict(n1=-1), dict(n2=0.5),
                                 dict(n1="x")])
def test_unsupported_members_are_refused(bad):
    with pytest.raises(ConfigError, match="n1|n2"):
        gap.bearing_geometry(**bad)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2e5, float("nan")])
def test_bad_ratio(ratio):
    with pytest.raises(ConfigError, match="ratio"):
        gap.gap_packing(ratio)


@pytest.mark.parametrize("window,field", [(gap.Window(side=1.2), "side"),
                                          (gap.Window(side=0.5, y_centre=0.2), "y_centre"),
                                          (gap.Window(keep="clip"), "keep")])
def test_bad_window(window, field):
    with pytest.raises(ConfigError, match=field):
        gap.gap_packing(50, window=window)


# ------------------------------------------- exact integer reference (0, 0)

def exact_strip(b_max):
    """Exact orbit of {C1, C2} for (0, 0): circles (b, p, q) with b = 1/r,
    p = sqrt(2) x / r, q = y / r, all integers; canonical 0 <= p <= b/2 (the
    mirror group acts as p -> -p, p -> p + b). Keeps b <= b_max."""
    def canon(b, p, q):
        p %= b
        return (b, min(p, b - p), q)

    seen = {canon(4, 0, 3), canon(4, 0, 1)}
    frontier = list(seen)
    while frontier:
        new = []
        for b, p, q in frontier:
            # all translates p + k b whose images can have b' <= b_max
            kmax = int(math.isqrt(b_max * b + 2) // b) + 2
            for k in range(-kmax, kmax + 1):
                pk = p + k * b
                # I2 (centre (0,0), rho^2 = 1/2): b' = 2 bbar, w unchanged
                num = pk * pk + 2 * q * q - 2
                assert num % b == 0
                b2 = num // b
                # I1 (centre (0,1)): b' = 2 (bbar - 2q + b), q' = q - b + b'
                num = pk * pk + 2 * (q - b) ** 2 - 2
                assert num % b == 0
                b1 = num // b
                for bb, qq in ((b2, q), (b1, q - b + b1)):
                    if 0 < bb <= b_max:
                        c = canon(bb, pk, qq)
                        if c not in seen:
                            seen.add(c)
                            new.append(c)
        frontier = new
    return seen


def test_float_generation_equals_exact_integer_orbit():
    b_max = 4 * 150                       # r >= R/150
    exact = exact_strip(b_max)
    s = gap.generate_strip(1.0 / b_max)
    a_s = s.geometry.half_period
    half = s.x <= a_s + 1e-12             # the folded domain [0, a_s]
    b = 1 / s.r[half]
    got = {(int(round(bi)), int(round(math.sqrt(2) * xi * bi)), int(round(yi * bi)))
           for bi, xi, yi in zip(b, s.x[half], s.y[half])}
    assert len(got) == half.sum()          # no duplicates
    assert got == exact
    # each float circle is the exact one rounded (a few ulp of the unit strip)
    e = np.array(sorted(exact))
    eb, ep, eq = e[:, 0].astype(float), e[:, 1], e[:, 2]
    ref = np.c_[ep / (math.sqrt(2) * eb), eq / eb]
    d, _ = cKDTree(ref).query(np.c_[s.x[half], s.y[half]])
    assert d.max() < 4e-16


def integer_coords(s):
    b = 1 / s.r
    p = math.sqrt(2) * s.x * b
    q = s.y * b
    ib, ip, iq = np.rint(b), np.rint(p), np.rint(q)
    assert np.max(np.abs(np.c_[b - ib, p - ip, q - iq]) / ib[:, None]) < 1e-13
    return ib, ip, iq


def test_study_strip_no_overlap_in_exact_arithmetic():
    """At the study's R/a = 1575: the float circles round to integer circles;
    every near pair has inversive product >= 1 exactly (no overlap), and the
    float contacts are exactly the pairs with product 1 (tangent)."""
    s = strip(1575)
    b, p, q = integer_coords(s)
    bbar = (p * p / 2 + q * q - 1) / b
    assert np.array_equal(bbar, np.rint(bbar))       # b bbar - |w|^2 = -1
    P = s.geometry.period
    i, j, gap_rel = gap.near_pairs(s.x, s.y, s.r, period=P, reach=0.5)
    k = np.rint((s.x[i] - s.x[j]) / P)               # image of j nearest i
    pj = p[j] + k * b[j]
    bbj = (pj * pj / 2 + q[j] ** 2 - 1) / b[j]
    two_ip = b[i] * bbj + bbar[i] * b[j] - p[i] * pj - 2 * q[i] * q[j]
    assert np.all(two_ip == np.rint(two_ip))          # exact in float64 here
    assert two_ip.min() == 2.0
    touching = np.abs(gap_rel) < 1e-9
    assert np.array_equal(touching, two_ip == 2.0)
    # the float64 gaps are rounding only: ~1 ulp of the strip coordinates
    assert gap_rel.min() * s.r_min > -4e-16


# ------------------------------------------------------------ packing checks

@pytest.mark.parametrize("n1,n2,ratio", [(0, 0, 400), (1, 0, 300), (0, 2, 300), (3, 0, 300)])
def test_no_overlaps(n1, n2, ratio):
    s = strip(ratio, n1, n2)
    _, _, g = gap.near_pairs(s.x, s.y, s.r, period=s.geometry.period, reach=1e-3)
    assert g.min() >= -1e-12
    assert np.all(s.y - s.r >= -1e-15) and np.all(s.y + s.r <= 1 + 1e-15)


def test_near_pairs_matches_brute_force():
    """Every pair within reach, once per periodic image of the partner."""
    s = strip(40)
    P = s.geometry.period
    i, j, g = gap.near_pairs(s.x, s.y, s.r, period=P, reach=0.3)
    iu = np.triu_indices(s.N, 1)
    want = []
    for k in (-1, 0, 1):
        d = np.hypot(s.x[:, None] - s.x[None, :] - k * P, s.y[:, None] - s.y[None, :])
        rel = (d - s.r[:, None] - s.r[None, :]) / np.minimum(s.r[:, None], s.r[None, :])
        want += [(a, b, v) for a, b, v in zip(*iu, rel[iu]) if v <= 0.3]
    assert len(i) == len(want)
    key = lambda a, b, v: (min(a, b), max(a, b), round(v, 9))
    assert sorted(key(*t) for t in zip(i, j, g)) == sorted(key(*t) for t in want)


def contact_graph(s):
    """Contacts (relative gap < 1e-9) plus lines T (node N) and B (node N+1)."""
    i, j, _ = gap.near_pairs(s.x, s.y, s.r, period=s.geometry.period, reach=1e-9)
    n = s.N
    top = np.flatnonzero(np.abs(s.y + s.r - 1) <= 1e-9 * s.r)
    bottom = np.flatnonzero(np.abs(s.y - s.r) <= 1e-9 * s.r)
    I = np.concatenate([i, top, bottom])
    J = np.concatenate([j, np.full(len(top), n), np.full(len(bottom), n + 1)])
    return I, J, n + 2


@pytest.mark.parametrize("n1,n2,ratio,c", [(0, 0, 1000, 2.0), (1, 0, 600, 10.0),
                                           (0, 2, 600, 10.0), (3, 0, 600, 10.0)])
def test_bearing(n1, n2, ratio, c):
    """Every circle touches >= 3 circles or lines; the contact graph is bipartite and
    connects every circle to T. Circles within a factor c of the cut-off lose
    contacts to circles below it, so degree and connection are checked for
    r >= c r_min (i.e. the packing to R/(ratio/c), with its contacts complete)."""
    s = strip(ratio, n1, n2)
    I, J, n = contact_graph(s)
    deg = np.bincount(np.concatenate([I, J]), minlength=n)[: s.N]
    assert deg[s.r >= c * s.r_min].min() >= 3
    A = coo_matrix((np.ones(len(I)), (I, J)), shape=(n, n)).tocsr()
    A = A + A.T
    _, label = connected_components(A, directed=False)
    big = np.flatnonzero(s.r >= c * s.r_min)
    assert np.all(label[big] == label[n - 2]) and label[n - 1] == label[n - 2]
    depth = np.full(n, -1, dtype=np.int64)
    for root in np.unique(label, return_index=True)[1]:
        order, pred = breadth_first_order(A, root, directed=False)
        depth[root] = 0
        for v in order[1:]:
            depth[v] = depth[pred[v]] + 1
    assert depth.min() == 0
    assert np.all(depth[I] % 2 != depth[J] % 2)


def test_space_filling_exponents():
    """1 - phi ~ r_min^(2-D) and N(r) ~ r^-D, D in 1.44-1.50 (Oron & Herrmann
    give D ~ 1.46-1.48 for this member)."""
    s = strip(3000)
    ratios = np.geomspace(100, 3000, 8)
    one_minus = np.array([1 - np.pi * np.sum(s.r[s.r >= R00 / q] ** 2) / s.geometry.period
                          for q in ratios])
    assert np.all(np.diff(one_minus) < 0)
    D_phi = 2 - np.polyfit(np.log(R00 / ratios), np.log(one_minus), 1)[0]
    assert 1.44 <= D_phi <= 1.50
    # N(r) over the study's M(r) fit band r/R in [3.97e-3, 36.6e-3]
    grid = R00 * np.geomspace(3.97e-3, 36.6e-3, 12)
    N = np.array([(s.r >= g).sum() for g in grid])
    D_N = -np.polyfit(np.log(grid), np.log(N), 1)[0]
    assert 1.44 <= D_N <= 1.50
    assert gap.measured_dimension(s.r, 3000) == pytest.approx(D_N, abs=0.03)
    # under a decade between 10 a and R/10: no measured dimension (None, not NaN)
    assert gap.measured_dimension(s.r, 500) is None and gap.measured_dimension(s.r, 50) is None


def test_two_cutoffs_give_the_same_large_circles():
    big = gap.generate_strip(1 / 1001)       # 1/r is even for every circle: no ties
    small = gap.generate_strip(1 / 4001)
    keep = small.r >= big.r_min
    assert keep.sum() == big.N
    d, idx = cKDTree(np.c_[big.x, big.y]).query(np.c_[small.x[keep], small.y[keep]])
    assert d.max() < 1e-15
    assert np.array_equal(np.sort(idx), np.arange(big.N))
    np.testing.assert_allclose(small.r[keep], big.r[idx], rtol=1e-14)


# ------------------------------------------------------------------- window

def test_default_window_and_file_round_trip(tmp_path):
    ratio = 120
    p = gap.gap_packing(ratio)
    s = strip(ratio)
    # independent count: copies with centres in [-1, 1], wholly inside [-1/2, 1/2] x [0, 1]
    x, y, r, _ = s.copies(-1.0, 1.0)
    inside = (np.abs(x) + r <= 0.5) & (r >= R00 / ratio * (1 - 1e-12))
    assert p.N == inside.sum()
    assert p.phi == pytest.approx(np.pi * np.sum(r[inside] ** 2), rel=1e-12)
    assert p.radii[0] == pytest.approx(0.25) and p.radii[1] == pytest.approx(0.25)
    lo = np.minimum(p.positions, 1 - p.positions).min(axis=1)
    assert np.all(p.radii <= lo + 1e-15)          # zero BC: wholly inside the unit square
    assert p.radii.min() >= p.attrs["cutoff"] * (1 - 1e-12)
    assert p.attrs["D_source"] == "nominal" and p.attrs["D"] == gap.D_NOMINAL
    _, _, g = gap.near_pairs(p.positions[:, 0], p.positions[:, 1], p.radii, reach=1e-3)
    assert g.min() >= -1e-12
    write_packing(tmp_path / "g.h5", p, gsd=tmp_path / "g.gsd")
    q = read_packing(tmp_path / "g.h5")
    assert np.array_equal(q.positions, p.positions) and np.array_equal(q.radii, p.radii)
    for k in ("protocol", "bc", "l", "n1", "n2", "window", "cutoff", "D", "ratio"):
        assert q.attrs[k] == p.attrs[k]
    assert q.attrs["protocol"] == "gap" and q.attrs["bc"] == "zero" and q.attrs["N"] == p.N


def test_study_window_numbers():
    """The default window at R/a = 1575 against docs/methods.md section 4: a unit-square
    window keeping the circles of r >= R/1575 wholly inside holds about 64600 of
    them at phi 0.946 (the study's unpublished rule gives N = 52366, phi = 0.943)."""
    p = gap.gap_packing(1575)
    assert abs(p.N - 64600) < 0.01 * 64600
    assert p.phi == pytest.approx(0.946, abs=1e-3)
    assert p.attrs["D_source"] == "measured" and 1.44 <= p.attrs["D"] <= 1.50


def test_centre_rule_and_smaller_window():
    w = gap.Window(side=0.9, keep="centre")
    p = gap.gap_packing(200, window=w)
    assert np.all((p.positions >= 0) & (p.positions < 1))
    inside = gap.gap_packing(200, window=gap.Window(side=0.9))
    assert p.N > inside.N
    assert p.attrs["cutoff"] == pytest.approx(R00 / 200 / 0.9)


def test_deterministic():
    a, b = gap.gap_packing(300), gap.gap_packing(300)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.radii, b.radii)


def test_cli_pack_gap(tmp_path):
    from fracpack.cli import main

    out = tmp_path / "g.h5"
    assert main(["pack", "gap", "--ratio", "80", "--out", str(out), "--no-progress"]) == 0
    p = read_packing(out)
    assert (tmp_path / "g.gsd").is_file()
    ref = gap.gap_packing(80)
    assert np.array_equal(p.radii, ref.radii) and p.attrs["protocol"] == "gap"
    with pytest.raises(SystemExit) as err:
        main(["pack", "gap", "--ratio", "80", "--window-side", "2", "--out", str(out)])
    assert err.value.code == 2
