"""The two radii readings: the continuous law's draws and fracpack's quantiles."""

import numpy as np
import pytest

from fracpack import radii_readings as rr
from fracpack.disks import power_law_disks


def test_random_radii_follow_the_law():
    rng = np.random.default_rng(0)
    r = rr.random_radii(1.5, 200000, 100.0, 0.9, rng)
    assert np.all(np.diff(r) <= 0) and np.pi * np.sum(r**2) == pytest.approx(0.9)
    a = r.min()
    assert r.max() / a <= 100.0 * (1 + 1e-9)
    # the survival function N(>r)/N = ((r/a)^-D - ratio^-D) / (1 - ratio^-D)
    x = 10.0
    want = (x**-1.5 - 100.0**-1.5) / (1 - 100.0**-1.5)
    assert np.mean(r > x * a) == pytest.approx(want, rel=0.05)


def test_quantiles_and_d_over_a():
    s = power_law_disks(1.5, 1000, 0.9, m=1)
    assert np.array_equal(rr.quantile_radii(1.5, 1000, s.ratio, 0.9), s.radii)
    r = np.array([2.0, 1.0, 1.0])
    assert rr.d_over_a(r, 0.5) == pytest.approx(2 * 0.5 / (2 * np.pi * 4.0) / 1.0)
    c = rr.compare_d_over_a(1.5, 5000, 5000 ** (1 / 1.5), 0.95, draws=3)
    assert c["draws"] == 3
    assert c["random_over_quantiles"] == pytest.approx(c["d_over_a_random"] / c["d_over_a_quantiles"])


def test_study_rows():
    import pandas as pd

    t1 = pd.DataFrame([{"id": "dt-292", "N": "9980"}])
    t2 = pd.DataFrame([{"id": "dt-292", "D": "1.5", "protocol": "DT", "ratio": "292",
                        "one_minus_phi": "0.045", "d_over_a": "0.79", "N_thousands": "10"},
                       {"id": "gap-1575", "D": "1.46", "protocol": "GAP", "ratio": "1575",
                        "one_minus_phi": "0.057", "d_over_a": "2.1", "N_thousands": "52"}])
    df = rr.study_d_over_a(t1, t2, draws=2)
    assert list(df["id"]) == ["dt-292"] and df["N"].iloc[0] == 9980
