"""Pore parameters and distributions (fracpack.pores.metrics) of power-law pore lists."""

import numpy as np
import pytest

from fracpack import pores

#: disks of the power law N(r) = (r / R)^-1.5 (quantiles), R = 0.02 and R/a = 20
DISKS = 0.02 * np.arange(1, round(20**1.5) + 1) ** (-1 / 1.5)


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
    disk_r = DISKS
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
    # (each radius as often as makes the cumulative count a power law, 50 at the top)
    def staircase(n):
        steps = a * 30 ** (np.arange(n) / (n - 1))
        cum = np.round(50 * 30 ** (Dp * (n - 1 - np.arange(n)) / (n - 1))).astype(int)
        return np.repeat(steps, cum - np.append(cum[1:], 0))
    par = params(staircase(pores.FIT_MIN_RADII - 1))
    assert np.isnan(par["D_p"]) and par["D_p_fit"] == pores.FIT_SHORT
    par = params(staircase(pores.FIT_MIN_RADII))
    assert par["D_p_fit"] == pores.FIT_POWER_LAW and abs(par["D_p"] - Dp) < 0.05
    # D_c over [a, R] (R/a = 20): the disks make the range long enough whatever the pores do
    assert params(short)["D_c_fit"] != pores.FIT_SHORT
    # fewer than FIT_TOP_COUNT pores: the default upper end does not exist
    assert np.isnan(params(wide[:5])["D_p"])


# --- is the fit a power law? --------------------------------------------------------------


def fit_of(rp, disk_r=DISKS, **kw):
    return pores.pore_parameters(pores.pore_set(np.zeros((rp.size, 2)), rp, disk_r), disk_r,
                                 **kw)


def test_a_plateau_and_a_cutoff_is_no_range_and_a_power_law_is_a_value():
    a = DISKS.min()
    rng = np.random.default_rng(0)
    # N_p(r) nearly flat from a to 20 a (one pore per radius step), then the bulk of the
    # pores between 20 a and 25 a: a plateau and a cutoff over a span of 25 (> FIT_MIN_SPAN)
    plateau = np.concatenate([a * np.geomspace(1, 20, 30), a * rng.uniform(20, 25, 200)])
    par = fit_of(plateau)
    assert par["p_hi"] > 4 * pores.FIT_MIN_SPAN                 # not a short range
    assert np.isnan(par["D_p"]) and np.isnan(par["D_p_err"])
    assert par["D_p_fit"] == pores.FIT_CURVED
    assert par["D_p_spread"] > pores.MAX_SLOPE_SPREAD
    # an exact power law #{r_p >= r} = k at r_k = r0 k^(-1/Dp) over the same kind of span
    Dp = 1.3
    exact = a * 25 * np.arange(1, 5001) ** (-1 / Dp)
    par = fit_of(exact)
    assert par["D_p_fit"] == pores.FIT_POWER_LAW
    assert par["D_p"] == pytest.approx(Dp, abs=1e-3) and par["D_p_spread"] < 0.01
    # a range too short for any fit says so, apart from a curved one
    assert fit_of(exact[exact < 3 * a])["D_p_fit"] == pores.FIT_SHORT


def test_slope_spread_of_local_slopes():
    r = np.geomspace(1.0, 64.0, 61)
    assert pores.slope_spread(r, r**-1.5, -1.5) == pytest.approx(0.0, abs=1e-12)
    # slope -1 on [1, 4], -2 on [4, 64]: the thirds [1, 4], [4, 16], [16, 64] give -1, -2, -2
    y = np.where(r <= 4, r**-1.0, 4.0 * r**-2.0)
    assert pores.slope_spread(r, y, -1.5) == pytest.approx(1.0 / 1.5, rel=1e-9)
    assert np.isnan(pores.slope_spread(r[[0, 1, 30, 59, 60]], y[[0, 1, 30, 59, 60]], -1.5))


def test_D_c_that_restates_the_disks_D_says_so():
    import dataclasses

    a = DISKS.min()
    # ten pores between a and 2 a, normalised by a large F_p (as the pixel reading's ridge
    # pixels make it): N_p(a) = 0.01 << N(a) = 89, so N + N_p over [a, R] has the slope
    # of the disks' N(r)
    few = pores.pore_set(np.zeros((10, 2)), a * np.geomspace(1, 2, 10), DISKS)
    par = pores.pore_parameters(dataclasses.replace(few, F_p=1e3), DISKS)
    assert par["D_c_fit"] == pores.FIT_DISKS and np.isfinite(par["D_c"])
    assert par["D_c_disks"] == pytest.approx(1.5, abs=0.01)
    assert abs(par["D_c"] - par["D_c_disks"]) < 0.005
    # as many pores as disks, a steeper power law: D_c is the pores' and the disks' together
    many = a * 20 * np.arange(1, 3001) ** (-1 / 2.5)
    par = fit_of(many[many >= a])
    assert par["D_c_fit"] == pores.FIT_POWER_LAW
    assert par["D_c"] - par["D_c_disks"] > 0.05


def test_a_case_takes_the_first_status_any_trial_has():
    P, C, S, K = (pores.FIT_POWER_LAW, pores.FIT_CURVED, pores.FIT_SHORT, pores.FIT_DISKS)
    assert pores.case_status([P, P, P]) == P
    assert pores.case_status([P, K, P]) == K
    assert pores.case_status([K, C, P]) == C
    assert pores.case_status([C, S, P]) == S
    with pytest.raises(Exception, match="not one of"):
        pores.case_status([P, "maybe"])
