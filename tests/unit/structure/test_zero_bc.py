"""Zero-BC S(q) (fracpack.structure.zero_bc) against exact sums and analytic cases."""

import numpy as np
import pytest
from scipy.special import j0 as scipy_j0

from fracpack.structure.periodic import structure_factor_periodic
from fracpack.structure.references import structure_factor_debye, structure_factor_direct
from fracpack.structure.zero_bc import _arc_partition, _rho_sq_rings, structure_factor_zero

from sample_points import clustered, uniform


@pytest.mark.parametrize("points", [uniform(600), clustered(600)], ids=["uniform", "clustered"])
def test_zero_bc_nufft_matches_debye(points):
    q = np.geomspace(0.5, 4000, 40)
    ref = structure_factor_debye(points, q)
    S9, nang = structure_factor_zero(points, q, eps=1e-9)
    assert np.max(np.abs(S9 / ref - 1)) < 1e-7
    S6, _ = structure_factor_zero(points, q, eps=1e-6)
    assert np.max(np.abs(S6 / ref - 1)) < 1e-4
    # angles grow with q as the exact quadrature requires
    d_box = np.hypot(*np.ptp(points, axis=0))
    assert nang[-1] > 4000 * d_box / 2


def test_zero_bc_chunking_does_not_change_result():
    pos = clustered(400)
    q = np.geomspace(1, 1000, 20)
    a, _ = structure_factor_zero(pos, q, eps=1e-10)
    b, _ = structure_factor_zero(pos, q, eps=1e-10, grid_budget=2**15)
    assert np.max(np.abs(a / b - 1)) < 1e-8


def test_two_points():
    pos = np.array([[0.2, 0.3], [0.5, 0.7]])
    q = np.geomspace(0.1, 2000, 50)
    S, _ = structure_factor_zero(pos, q, eps=1e-12)
    assert np.allclose(S, 1 + scipy_j0(q * 0.5), atol=1e-9)


def test_forward_scattering_is_N():
    pos = uniform(500)
    S, _ = structure_factor_zero(pos, np.array([0.0, 1e-6, 1.0]), eps=1e-10)
    assert S[0] == pytest.approx(500, rel=1e-9)
    assert S[1] == pytest.approx(500, rel=1e-6)


def test_large_q_tends_to_one():
    pos = uniform(2000, seed=3)
    # mean spacing 1/sqrt(N): q * spacing ~ 50-100 >> 2 pi
    q = np.geomspace(2e3, 4e3, 8)
    S, _ = structure_factor_zero(pos, q, eps=1e-6)
    assert abs(S.mean() - 1) < 0.03
    Sp, _ = structure_factor_periodic(pos, q, eps=1e-6, max_vectors=4000)
    assert abs(np.nanmean(Sp) - 1) < 0.03


def test_finite_square_lattice_bragg_ring():
    L, b = 16, 1 / 20
    g = (np.arange(L) + 0.5) * b
    pos = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    q0 = 2 * np.pi / b
    q = np.linspace(0.6 * q0, 1.3 * q0, 141)
    S, _ = structure_factor_zero(pos, q, eps=1e-9)
    assert abs(q[np.argmax(S)] / q0 - 1) < 0.01
    # the next ring (1, 1) at sqrt(2) q0 is a peak too
    q2 = np.linspace(1.3 * q0, 1.6 * q0, 61)
    S2, _ = structure_factor_zero(pos, q2, eps=1e-9)
    assert abs(q2[np.argmax(S2)] / (np.sqrt(2) * q0) - 1) < 0.01
    assert S.max() > 10 * np.median(S)


def test_ring_arcs_cover_every_wavevector():
    # rings whose arc edges fall on wavevector angles: with a = 32 arcs, comparing
    # arctan2 angles against computed edges misses one vector of the M = 144 ring
    for a, M in [(32, 144), (32, 784), (32, 880), (8, 12), (1, 5), (64, 29168)]:
        th = (np.arange(M) + 0.5) * np.pi / M
        order, bounds = _arc_partition(np.arctan2(np.sin(th), np.cos(th)), a)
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
    vals = _rho_sq_rings(pos, rings, 1e-12, 2**12, 1)
    for (qx, qy), v in zip(rings, vals):
        ref = structure_factor_direct(pos - centre, np.stack([qx, qy], 1))
        assert np.allclose(v, ref, rtol=1e-8, atol=1e-10)
