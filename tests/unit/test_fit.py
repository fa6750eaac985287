"""Tests of fracpack.fit on synthetic power laws."""

import numpy as np
import pytest

from fracpack import fit, stats
from fracpack.errors import ConfigError


def test_exact_power_law():
    x = np.geomspace(1, 1e3, 50)
    f = fit.power_law_fit(x, 2.5 * x**-1.37, 3, 300)
    assert f.slope == pytest.approx(-1.37, abs=1e-12)
    assert f.intercept == pytest.approx(np.log(2.5), abs=1e-10)
    assert f.stderr < 1e-12
    assert f.n == np.sum((x >= 3) & (x <= 300))


def test_noisy_power_laws_within_stated_error():
    rng = np.random.default_rng(42)
    x = np.geomspace(1, 100, 40)
    slopes, errs = [], []
    for _ in range(400):
        y = x**1.6 * np.exp(0.05 * rng.standard_normal(x.size))
        f = fit.power_law_fit(x, y, 1, 100)
        slopes.append(f.slope)
        errs.append(f.stderr)
    slopes, errs = np.array(slopes), np.array(errs)
    z = (slopes - 1.6) / errs
    # t-distributed with 38 dof: |z| < 2 about 95 % of the time
    assert 0.90 < np.mean(np.abs(z) < 2) < 0.99
    # the stated error is the scatter of the slopes
    assert np.std(slopes) == pytest.approx(np.mean(errs), rel=0.15)
    assert abs(np.mean(slopes) - 1.6) < 3 * np.std(slopes) / np.sqrt(400)


def test_range_selects_points():
    x = np.geomspace(1, 1e4, 200)
    y = np.where(x < 100, x**-2.0, 1e-4 * (x / 100) ** -0.5)
    assert fit.power_law_fit(x, y, 1, 99).slope == pytest.approx(-2.0, abs=1e-10)
    assert fit.power_law_fit(x, y, 101, 1e4).slope == pytest.approx(-0.5, abs=1e-10)
    # skips non-finite and non-positive values
    y2 = y.copy()
    y2[5] = np.nan
    y2[7] = 0.0
    assert fit.power_law_fit(x, y2, 1, 99).slope == pytest.approx(-2.0, abs=1e-10)


def test_bad_ranges():
    x = np.geomspace(1, 10, 10)
    with pytest.raises(ConfigError, match="fit.q"):
        fit.power_law_fit(x, x, 5, 5.5, name="fit.q")
    with pytest.raises(ConfigError, match="min < max"):
        fit.power_law_fit(x, x, 5, 2)
    with pytest.raises(ConfigError, match="min < max"):
        fit.power_law_fit(x, x, -1, 2)


def test_range_beyond_the_usable_points_is_refused():
    x = np.geomspace(1e-4, 1.0, 300)
    y = x**1.7
    # a range past the grid would be fitted over its covered part only
    with pytest.raises(ConfigError, match=r"fit.r = \[0.136, 1.976\] is outside"):
        fit.power_law_fit(x, y, 0.136, 1.976, name="fit.r")
    # NaN at the low end (empty lattice shells) shrinks the usable span
    y[x < 0.01] = np.nan
    with pytest.raises(ConfigError, match="usable data span"):
        fit.power_law_fit(x, y, 0.005, 0.5)
    # the grid ends themselves are allowed
    assert fit.power_law_fit(x, x**1.7, 1e-4, 1.0).slope == pytest.approx(1.7, abs=1e-12)


def test_one_rule_for_a_range_without_a_fit():
    x = np.geomspace(1, 10, 10)
    y = x**-1.5
    # too few points: an error naming the field (a user's range) ...
    with pytest.raises(ConfigError, match=r"fit.q = \[5, 6.5\] holds 1 usable points"):
        fit.power_law_fit(x, y, 5, 6.5, name="fit.q")
    # ... or an explicit "no range" result naming it (a derived range), never a NaN
    res = fit.power_law_fit(x, y, 5, 6.5, name="D_p range", no_range="result")
    assert isinstance(res, fit.NoRange) and "D_p range" in res.reason and "1 usable" in res.reason
    # the same for a span under min_span and for a range that is not one
    res = fit.power_law_fit(x, y, 2, 5, min_span=4, no_range="result")
    assert isinstance(res, fit.NoRange) and "span a factor" in res.reason
    with pytest.raises(ConfigError, match="less than 4"):
        fit.power_law_fit(x, y, 2, 5, min_span=4)
    assert isinstance(fit.power_law_fit(x, y, 3, np.nan, no_range="result"), fit.NoRange)
    # distinct points count, not repeated ones; two points are never fitted
    xs = np.repeat([1.0, 2.0, 4.0], 5)
    assert isinstance(fit.power_law_fit(xs, xs**2, min_points=4, no_range="result"), fit.NoRange)
    with pytest.raises(ValueError, match="min_points"):
        fit.power_law_fit(x, y, 1, 10, min_points=2)
    # a range that allows a fit gives the same slope either way
    a = fit.power_law_fit(x, y, 2, 9, min_span=3)
    b = fit.power_law_fit(x, y, 2, 9, min_span=3, no_range="result")
    assert a == b and a.slope == pytest.approx(-1.5, abs=1e-12)


def test_fit_over_the_points_given():
    # no range given: every usable point, compared with numpy's own least squares
    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(1, 50, 30))
    y = 3 * x**0.8 * np.exp(0.1 * rng.standard_normal(x.size))
    y[4] = 0.0                                       # not usable: skipped
    f = fit.power_law_fit(x, y)
    ok = y > 0
    slope, intercept = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)
    assert f.n == ok.sum()
    assert f.slope == pytest.approx(slope, abs=1e-10)
    assert f.intercept == pytest.approx(intercept, abs=1e-10)


def test_trial_slopes_and_spread():
    rng = np.random.default_rng(1)
    x = np.geomspace(1, 100, 30)
    true = 1.2 + 0.05 * rng.standard_normal(8)
    ys = x[None, :] ** true[:, None]
    s = fit.trial_slopes(x, ys, 1, 100)
    assert np.allclose(s, true, atol=1e-12)
    assert stats.trial_spread(s) == pytest.approx(np.std(true, ddof=1), rel=1e-10)
    assert np.isnan(stats.trial_spread(s[:1]))


def test_case_exponents_units_of_R():
    rng = np.random.default_rng(2)
    R = 0.05
    q = np.geomspace(0.1, 3000, 300) / R
    r = np.geomspace(1e-4, 1, 300) * R
    S_tr = np.array([(q * R) ** -1.5 * np.exp(0.02 * rng.standard_normal(q.size)) for _ in range(6)])
    M_tr = np.array([(r / R) ** 1.45 * 1e4 * np.exp(0.02 * rng.standard_normal(r.size))
                     for _ in range(6)])
    res = fit.case_exponents(q, S_tr.mean(0), S_tr, r, M_tr.mean(0), M_tr, R,
                             fit_q=(5, 100), fit_r=(0.01, 0.2))
    assert abs(res.alpha - 1.5) < 4 * res.alpha_err
    assert abs(res.D_f - 1.45) < 4 * res.D_f_err
    assert res.alpha_err < 0.01 and res.D_f_err < 0.01
    assert 0 < res.alpha_spread < 0.02
    qR = q * R
    assert res.n_q == np.sum((qR >= 5) & (qR <= 100))
    with pytest.raises(ConfigError, match="fit.r"):
        fit.case_exponents(q, S_tr.mean(0), S_tr, r, M_tr.mean(0), M_tr, R,
                           fit_q=(5, 100), fit_r=(2, 3))
