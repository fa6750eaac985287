"""Tests of fracpack.structure against exact sums and analytic cases."""

import numpy as np
import pytest
from scipy.spatial.distance import pdist
from scipy.special import j0 as scipy_j0

from fracpack import structure as st
from fracpack.errors import ConfigError


def uniform(n, seed=0):
    return np.random.default_rng(seed).random((n, 2))


def clustered(n, seed=1, centres=6, width=0.02):
    rng = np.random.default_rng(seed)
    c = rng.random((centres, 2))
    p = c[rng.integers(0, centres, n)] + width * rng.standard_normal((n, 2))
    return np.mod(p, 1.0)


def test_j0_matches_scipy():
    x = np.concatenate([np.linspace(0, 40, 4001), np.geomspace(1e-8, 1e6, 2000)])
    ours = np.array([st.j0(v) for v in x])
    assert np.max(np.abs(ours - scipy_j0(x))) < 1e-15


def test_debye_matches_pair_distance_sum():
    pos = clustered(300)
    q = np.geomspace(0.3, 3000, 25)
    d = pdist(pos)
    ref = 1 + 2 * scipy_j0(np.outer(q, d)).sum(axis=1) / len(pos)
    assert np.allclose(st.structure_factor_debye(pos, q), ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("points", [uniform(600), clustered(600)], ids=["uniform", "clustered"])
def test_zero_bc_nufft_matches_debye(points):
    q = np.geomspace(0.5, 4000, 40)
    ref = st.structure_factor_debye(points, q)
    S9, nang = st.structure_factor_zero(points, q, eps=1e-9)
    assert np.max(np.abs(S9 / ref - 1)) < 1e-7
    S6, _ = st.structure_factor_zero(points, q, eps=1e-6)
    assert np.max(np.abs(S6 / ref - 1)) < 1e-4
    # angles grow with q as the exact quadrature requires
    d_box = np.hypot(*np.ptp(points, axis=0))
    assert nang[-1] > 4000 * d_box / 2


def test_zero_bc_chunking_does_not_change_result():
    pos = clustered(400)
    q = np.geomspace(1, 1000, 20)
    a, _ = st.structure_factor_zero(pos, q, eps=1e-10)
    b, _ = st.structure_factor_zero(pos, q, eps=1e-10, grid_budget=2**15)
    assert np.max(np.abs(a / b - 1)) < 1e-8


def test_two_points():
    pos = np.array([[0.2, 0.3], [0.5, 0.7]])
    q = np.geomspace(0.1, 2000, 50)
    S, _ = st.structure_factor_zero(pos, q, eps=1e-12)
    assert np.allclose(S, 1 + scipy_j0(q * 0.5), atol=1e-9)


def test_forward_scattering_is_N():
    pos = uniform(500)
    S, _ = st.structure_factor_zero(pos, np.array([0.0, 1e-6, 1.0]), eps=1e-10)
    assert S[0] == pytest.approx(500, rel=1e-9)
    assert S[1] == pytest.approx(500, rel=1e-6)


def test_large_q_tends_to_one():
    pos = uniform(2000, seed=3)
    # mean spacing 1/sqrt(N): q * spacing ~ 50-100 >> 2 pi
    q = np.geomspace(2e3, 4e3, 8)
    S, _ = st.structure_factor_zero(pos, q, eps=1e-6)
    assert abs(S.mean() - 1) < 0.03
    Sp, _ = st.structure_factor_periodic(pos, q, eps=1e-6, max_vectors=4000)
    assert abs(np.nanmean(Sp) - 1) < 0.03


def test_finite_square_lattice_bragg_ring():
    L, b = 16, 1 / 20
    g = (np.arange(L) + 0.5) * b
    pos = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    q0 = 2 * np.pi / b
    q = np.linspace(0.6 * q0, 1.3 * q0, 141)
    S, _ = st.structure_factor_zero(pos, q, eps=1e-9)
    assert abs(q[np.argmax(S)] / q0 - 1) < 0.01
    # the next ring (1, 1) at sqrt(2) q0 is a peak too
    q2 = np.linspace(1.3 * q0, 1.6 * q0, 61)
    S2, _ = st.structure_factor_zero(pos, q2, eps=1e-9)
    assert abs(q2[np.argmax(S2)] / (np.sqrt(2) * q0) - 1) < 0.01
    assert S.max() > 10 * np.median(S)


def test_periodic_square_lattice_bragg_shells():
    L = 12
    g = (np.arange(L) + 0.25) / L
    pos = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    N = len(pos)
    q = np.geomspace(2 * np.pi, 2 * np.pi * 40, 60)
    S, nvec = st.structure_factor_periodic(pos, q, eps=1e-10)
    edges = st.shell_edges(q)
    for k in range(q.size):
        qx, qy = st.shell_vectors(edges[k], edges[k + 1])
        n = np.rint(np.stack([qx, qy], 1) / (2 * np.pi)).astype(int)
        bragg = np.all(n % L == 0, axis=1).sum()
        assert nvec[k] == len(qx)
        if len(qx) == 0:
            assert np.isnan(S[k])
        else:
            assert S[k] == pytest.approx(N * bragg / len(qx), abs=1e-6 * N)
    assert np.nanmax(S) > 5  # shells holding a Bragg vector stand out


@pytest.mark.parametrize("points", [uniform(300, 5), clustered(300, 6)], ids=["uniform", "clustered"])
def test_periodic_folded_nufft_matches_direct_sum(points):
    # a small budget makes the high shells use strides 2, 4, 8 (folded positions)
    q = np.geomspace(2 * np.pi, 2 * np.pi * 300, 30)
    S, nvec = st.structure_factor_periodic(points, q, eps=1e-9, max_vectors=1500)
    edges = st.shell_edges(q)
    strides = st.shell_strides(edges, 1500)
    assert strides.max() >= 8
    for k in range(q.size):
        qx, qy = st.shell_vectors(edges[k], edges[k + 1], strides[k])
        assert nvec[k] == qx.size
        if qx.size:
            ref = st.structure_factor_direct(points, np.stack([qx, qy], 1)).mean()
            assert S[k] == pytest.approx(ref, rel=1e-7)


def test_shell_rule():
    q = np.geomspace(10, 1000, 20)
    edges = st.shell_edges(q)
    assert np.allclose(edges[1:-1], np.sqrt(q[1:] * q[:-1]))
    assert np.allclose(edges[1:] / edges[:-1], q[1] / q[0])
    lo, hi = edges[5], edges[6]
    qx, qy = st.shell_vectors(lo, hi)
    n = np.rint(np.stack([qx, qy], 1) / (2 * np.pi)).astype(int)
    # brute-force count of lattice points in the half plane
    m = int(hi / (2 * np.pi)) + 1
    NX, NY = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))
    r = 2 * np.pi * np.hypot(NX, NY)
    half = (NY > 0) | ((NY == 0) & (NX > 0))
    assert len(n) == np.sum((r >= lo) & (r < hi) & half)
    assert len({tuple(v) for v in n}) == len(n)
    # a strided shell: the vectors of the full shell whose indices are multiples of 4
    lo, hi = 2 * np.pi * 300, 2 * np.pi * 320
    qx, qy = st.shell_vectors(lo, hi, 4)
    n = np.rint(np.stack([qx, qy], 1) / (2 * np.pi)).astype(int)
    full = np.rint(np.stack(st.shell_vectors(lo, hi), 1) / (2 * np.pi)).astype(int)
    assert {tuple(v) for v in n} == {tuple(v) for v in full if v[0] % 4 == 0 and v[1] % 4 == 0}
    # strides: all vectors while the shell fits the budget, then about the budget or fewer
    edges = st.shell_edges(np.geomspace(2 * np.pi, 2 * np.pi * 5000, 100))
    strides = st.shell_strides(edges, 2000)
    counts = np.array([st.shell_vectors(edges[k], edges[k + 1], strides[k])[0].size
                       for k in range(100)])
    full_fits = 0.5 * np.pi * np.diff((edges / (2 * np.pi)) ** 2) <= 2000
    assert np.all(strides[full_fits] == 1) and np.all(strides[~full_fits] > 1)
    assert counts.max() <= 1.05 * 2000 and counts[~full_fits].min() >= 2000 / 4 * 0.9


def test_ring_arcs_cover_every_wavevector():
    # rings whose arc edges fall on wavevector angles: with a = 32 arcs, comparing
    # arctan2 angles against computed edges misses one vector of the M = 144 ring
    for a, M in [(32, 144), (32, 784), (32, 880), (8, 12), (1, 5), (64, 29168)]:
        th = (np.arange(M) + 0.5) * np.pi / M
        order, bounds = st._arc_partition(np.arctan2(np.sin(th), np.cos(th)), a)
        assert np.array_equal(np.sort(order), np.arange(M))
        assert bounds[0] == 0 and bounds[-1] == M
        for j in range(a):
            arc = th[order[bounds[j]:bounds[j + 1]]]
            assert np.all((arc >= j * np.pi / a - 1e-12) & (arc <= (j + 1) * np.pi / a + 1e-12))
    # and the values, many arcs forced by a small grid budget, equal the direct sum
    pos = uniform(200, 11)
    rings = []
    for M in (7, 48, 144, 256):
        th = (np.arange(M) + 0.5) * np.pi / M
        rings.append((400.0 * np.cos(th), 400.0 * np.sin(th)))
    centre = 0.5 * (pos.min(axis=0) + pos.max(axis=0))
    vals = st._rho_sq_rings(pos, rings, 1e-12, 2**12, 1)
    for (qx, qy), v in zip(rings, vals):
        ref = st.structure_factor_direct(pos - centre, np.stack([qx, qy], 1))
        assert np.allclose(v, ref, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("bc", ["zero", "periodic"])
@pytest.mark.parametrize("points", [uniform(1500, 7), clustered(1500, 8)], ids=["uniform", "clustered"])
def test_mass_radius_cell_list_equals_all_pairs(points, bc):
    for rmax in (0.02, 0.15, 0.45):
        r = np.geomspace(1e-4, rmax, 60)
        assert np.array_equal(st.mass_radius(points, r, bc), st.mass_radius_exact(points, r, bc))


def test_mass_radius_limits():
    pos = uniform(400, 9)
    d = pdist(pos)
    r = np.array([0.999 * d.min(), d.min(), 0.5 * (d.min() + d.max()), d.max(), 1.5])
    M = st.mass_radius(pos, r, "zero")
    assert M[0] == 1.0
    assert M[1] == 1.0 + 2.0 / 400
    assert M[3] == 400.0 and M[4] == 400.0


def test_periodic_minimum_image_equals_image_copies():
    pos = clustered(500, 10, width=0.05)
    r = np.geomspace(1e-3, 0.49, 40)
    shifts = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)])
    images = (pos[None, :, :] + shifts[:, None, :]).reshape(-1, 2)
    d = np.sqrt(((pos[:, None, :] - images[None, :, :]) ** 2).sum(-1))
    d = d[d > 0]  # drop each point's own copy
    ref = 1 + np.searchsorted(np.sort(d), r, side="right") / len(pos)
    assert np.array_equal(st.mass_radius(pos, r, "periodic"), ref)


def test_lognormal_weights():
    for sr in (0.2, 0.25):
        x, w = st.lognormal_nodes(sr)
        assert w.sum() == pytest.approx(1, abs=1e-14)
        assert (w * x).sum() == pytest.approx(1, abs=1e-13)
        assert np.sqrt((w * x * x).sum() - 1) == pytest.approx(sr, rel=1e-12)


def test_smoothing_keeps_power_law_exponent():
    q = np.geomspace(1, 1e4, 200)
    alpha, sr = 1.5, 0.2
    Ss = st.lognormal_smooth(q, 3.0 * q**-alpha, sr)
    inner = slice(30, -30)
    slope = np.diff(np.log(Ss[inner])) / np.diff(np.log(q[inner]))
    assert np.allclose(slope, -alpha, atol=1e-10)
    s2 = np.log1p(sr**2)
    # E[x^-alpha] for the log-normal weight, up to the linear interpolation between grid
    # points (relative error below (dlnq * alpha)^2 / 8 = 7e-4 here)
    dlnq = np.log(q[1] / q[0])
    assert Ss[100] / (3.0 * q[100] ** -alpha) == pytest.approx(np.exp(s2 * alpha * (alpha + 1) / 2),
                                                              rel=(dlnq * alpha) ** 2 / 8)


def test_smoothing_is_linear_and_unbiased_for_noise():
    # exponential noise (a shell of one lattice vector) around a power law: the
    # smoothed mean over many draws equals the smoothed power law
    q = np.geomspace(1, 1e3, 150)
    base = q**-1.5
    noisy = base * np.random.default_rng(3).exponential(size=(4000, q.size))
    mean_of_smoothed = st.lognormal_smooth(q, noisy, 0.2).mean(axis=0)
    assert np.allclose(mean_of_smoothed, st.lognormal_smooth(q, noisy.mean(axis=0), 0.2),
                       rtol=1e-12)
    inner = slice(20, -20)
    assert np.allclose(mean_of_smoothed[inner] / st.lognormal_smooth(q, base, 0.2)[inner], 1,
                       atol=0.02)


def test_smoothing_removes_oscillation():
    q = np.geomspace(1, 1e3, 400)
    S = q**-1.2 * (1 + 0.5 * np.cos(12 * np.log(q)))
    Ss = st.lognormal_smooth(q, S, 0.2)
    inner = slice(80, -80)
    wig = lambda y: np.std(np.diff(np.log(y[inner])) / np.diff(np.log(q[inner])))
    assert wig(Ss) < 0.15 * wig(S)  # Gaussian damping exp(-(12 s)^2 / 2) = 0.06


def test_trial_mean():
    c = np.random.default_rng(0).random((5, 7))
    m, e = st.trial_mean(c)
    assert np.allclose(m, c.mean(0))
    assert np.allclose(e, c.std(0, ddof=1) / np.sqrt(5))
    m1, e1 = st.trial_mean(c[:1])
    assert np.allclose(m1, c[0]) and np.all(np.isnan(e1))


def test_bad_input_names_field():
    pos = uniform(50)
    with pytest.raises(ConfigError, match="q"):
        st.structure_factor_zero(pos, [-1.0, 2.0])
    with pytest.raises(ConfigError, match="strictly increasing"):
        st.structure_factor_zero(pos, [3.0, 2.0])
    with pytest.raises(ConfigError, match="eps"):
        st.structure_factor_zero(pos, [1.0, 2.0], eps=0.5)
    with pytest.raises(ConfigError, match="0.5"):
        st.mass_radius(pos, [0.1, 0.6], "periodic")
    with pytest.raises(ConfigError, match=r"\[0, 1\)"):
        st.structure_factor_periodic(pos + 1.0, [10.0, 20.0])
    with pytest.raises(ConfigError, match="bc"):
        st.mass_radius(pos, [0.1], "open")
    with pytest.raises(ConfigError, match="sigma_r"):
        st.lognormal_smooth([1.0, 2.0, 3.0], [1.0, 1.0, 1.0], 0.0)


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_analyse_shapes_and_determinism(bc):
    pos = clustered(400, 11)
    radii = np.full(400, 0.01)
    qR = np.geomspace(0.1, 10, 40)
    rR = np.geomspace(0.5, 20, 30)
    a = st.analyse(pos, radii, bc, qR=qR, rR=rR, sigma_r=0.2)
    b = st.analyse(pos, radii, bc, qR=qR, rR=rR, sigma_r=0.2)
    assert np.allclose(a["q"] * 0.01, qR) and np.allclose(a["r"] / 0.01, rR)
    for k in ("S", "S_smooth", "M"):
        assert np.array_equal(a[k], b[k], equal_nan=True)
    assert a["S"].shape == a["S_smooth"].shape == (40,)
    assert np.all(np.diff(a["M"]) >= 0)
    assert np.array_equal(a["M"], st.mass_radius_exact(pos, rR * 0.01, bc))


def test_periodic_curves_are_the_same_bits_with_two_threads():
    # finufft with two threads added its sub-grids in a varying order: S of a default-scene
    # periodic packing differed by up to 9e-16 in 3 of 3 reruns (timing-dependent, so this
    # repeated comparison catches it only when the threads' order changes)
    from fracpack.disks import power_law_disks
    from fracpack.dt import place

    disks = power_law_disks(1.5, 20000, 0.95, ratio=100)
    packing, _ = place.pack(disks.radii, "periodic", np.random.default_rng(1))
    q = st.log_grid(0.1, 3000.0, 300) / packing.radii.max()
    runs = [st.structure_factor(packing.positions, q, "periodic")[0] for _ in range(4)]
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0], other)
