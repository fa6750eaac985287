"""The log-normal smoothing (fracpack.structure.smoothing)."""

import numpy as np
import pytest

from fracpack.structure.smoothing import lognormal_nodes, lognormal_smooth


def test_lognormal_weights():
    for sr in (0.2, 0.25):
        x, w = lognormal_nodes(sr)
        assert w.sum() == pytest.approx(1, abs=1e-14)
        assert (w * x).sum() == pytest.approx(1, abs=1e-13)
        assert np.sqrt((w * x * x).sum() - 1) == pytest.approx(sr, rel=1e-12)


def test_smoothing_keeps_power_law_exponent():
    q = np.geomspace(1, 1e4, 200)
    alpha, sr = 1.5, 0.2
    Ss = lognormal_smooth(q, 3.0 * q**-alpha, sr)
    inner = slice(30, -30)
    slope = np.diff(np.log(Ss[inner])) / np.diff(np.log(q[inner]))
    assert np.allclose(slope, -alpha, atol=1e-10)
    s2 = np.log1p(sr**2)
    # E[x^-alpha] for the log-normal weight, up to the linear interpolation between grid
    # points (relative error below (dlnq * alpha)^2 / 8 = 7e-4 here)
    dlnq = np.log(q[1] / q[0])
    assert Ss[100] / (3.0 * q[100] ** -alpha) == pytest.approx(np.exp(s2 * alpha * (alpha + 1) / 2),
                                                              rel=(dlnq * alpha) ** 2 / 8)


@pytest.mark.slow
def test_smoothing_is_linear_and_unbiased_for_noise():
    # exponential noise (a shell of one lattice vector) around a power law: the
    # smoothed mean over many draws equals the smoothed power law
    q = np.geomspace(1, 1e3, 150)
    base = q**-1.5
    noisy = base * np.random.default_rng(3).exponential(size=(4000, q.size))
    mean_of_smoothed = lognormal_smooth(q, noisy, 0.2).mean(axis=0)
    assert np.allclose(mean_of_smoothed, lognormal_smooth(q, noisy.mean(axis=0), 0.2),
                       rtol=1e-12)
    inner = slice(20, -20)
    assert np.allclose(mean_of_smoothed[inner] / lognormal_smooth(q, base, 0.2)[inner], 1,
                       atol=0.02)


def test_smoothing_removes_oscillation():
    q = np.geomspace(1, 1e3, 400)
    S = q**-1.2 * (1 + 0.5 * np.cos(12 * np.log(q)))
    Ss = lognormal_smooth(q, S, 0.2)
    inner = slice(80, -80)
    wig = lambda y: np.std(np.diff(np.log(y[inner])) / np.diff(np.log(q[inner])))
    assert wig(Ss) < 0.15 * wig(S)  # Gaussian damping exp(-(12 s)^2 / 2) = 0.06
