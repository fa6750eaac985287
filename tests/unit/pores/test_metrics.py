"""Pore parameters and distributions (fracpack.pores.metrics) of power-law pore lists."""

import numpy as np
import pytest

from fracpack import pores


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
