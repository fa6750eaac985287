"""Periodic S(q) (fracpack.structure.periodic): the shell rule, strides, Bragg shells."""

import numpy as np
import pytest

from fracpack.structure.periodic import shell_edges, shell_strides, shell_vectors, structure_factor_periodic
from fracpack.structure.references import structure_factor_direct

from sample_points import clustered, uniform


def test_periodic_square_lattice_bragg_shells():
    L = 12
    g = (np.arange(L) + 0.25) / L
    pos = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    N = len(pos)
    q = np.geomspace(2 * np.pi, 2 * np.pi * 40, 60)
    S, nvec = structure_factor_periodic(pos, q, eps=1e-10)
    edges = shell_edges(q)
    for k in range(q.size):
        qx, qy = shell_vectors(edges[k], edges[k + 1])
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
    S, nvec = structure_factor_periodic(points, q, eps=1e-9, max_vectors=1500)
    edges = shell_edges(q)
    strides = shell_strides(edges, 1500)
    assert strides.max() >= 8
    for k in range(q.size):
        qx, qy = shell_vectors(edges[k], edges[k + 1], strides[k])
        assert nvec[k] == qx.size
        if qx.size:
            ref = structure_factor_direct(points, np.stack([qx, qy], 1)).mean()
            assert S[k] == pytest.approx(ref, rel=1e-7)


def test_shell_rule():
    q = np.geomspace(10, 1000, 20)
    edges = shell_edges(q)
    assert np.allclose(edges[1:-1], np.sqrt(q[1:] * q[:-1]))
    assert np.allclose(edges[1:] / edges[:-1], q[1] / q[0])
    lo, hi = edges[5], edges[6]
    qx, qy = shell_vectors(lo, hi)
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
    qx, qy = shell_vectors(lo, hi, 4)
    n = np.rint(np.stack([qx, qy], 1) / (2 * np.pi)).astype(int)
    full = np.rint(np.stack(shell_vectors(lo, hi), 1) / (2 * np.pi)).astype(int)
    assert {tuple(v) for v in n} == {tuple(v) for v in full if v[0] % 4 == 0 and v[1] % 4 == 0}
    # strides: all vectors while the shell fits the budget, then about the budget or fewer
    edges = shell_edges(np.geomspace(2 * np.pi, 2 * np.pi * 5000, 100))
    strides = shell_strides(edges, 2000)
    counts = np.array([shell_vectors(edges[k], edges[k + 1], strides[k])[0].size
                       for k in range(100)])
    full_fits = 0.5 * np.pi * np.diff((edges / (2 * np.pi)) ** 2) <= 2000
    assert np.all(strides[full_fits] == 1) and np.all(strides[~full_fits] > 1)
    assert counts.max() <= 1.05 * 2000 and counts[~full_fits].min() >= 2000 / 4 * 0.9
