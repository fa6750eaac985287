import numpy as np
import pytest

from fracpack.disks import power_law_disks, resolve_counts, trial_rng
from fracpack.errors import ConfigError

# (D, N, m, N0, R/a) as published in the study (docs/methods.md section 1)
STUDY_SETS = [
    (1.5, 125000, 25, 5000, 292), (1.5, 125000, 2, 62500, 1575), (1.5, 125000, 1, 125000, 2500),
    (1.7, 124400, 8, 15550, 292), (1.7, 250000, 1, 250000, 1497), (1.7, 483000, 1, 483000, 2205),
    (1.9, 145200, 3, 48400, 292), (1.9, 250000, 1, 250000, 693), (1.9, 900000, 1, 900000, 1361),
]


@pytest.mark.parametrize("D,N,m,N0,ratio", STUDY_SETS)
def test_study_disk_sets_from_ratio_and_from_m(D, N, m, N0, ratio):
    assert resolve_counts(D, N, ratio=ratio)[:2] == (m, N0)
    m2, N02, derived = resolve_counts(D, N, m=m)
    assert (m2, N02) == (m, N0)
    assert abs(derived - ratio) < 0.5 + 1e-9 * ratio  # the study rounds R/a


def test_radii_follow_the_power_law_and_phi():
    ds = power_law_disks(1.5, 125000, 0.955, ratio=1575)
    r = ds.radii
    assert np.all(np.diff(r) <= 0)
    assert np.pi * np.sum(r**2) == pytest.approx(0.955, rel=1e-12)
    assert r[0] / r[-1] == pytest.approx(62500 ** (1 / 1.5), rel=1e-12)
    # N(r) = number of disks with radius >= r follows m * i = m * (R/r)^D exactly
    i = np.array([1, 10, 100, 1000, 62500])
    rr = ds.R * i ** (-1 / 1.5)
    counts = np.array([np.sum(r >= x * (1 - 1e-12)) for x in rr])
    np.testing.assert_array_equal(counts, 2 * i)
    # the study's check: 91% of the disks have r < 5a
    assert np.mean(r < 5 * ds.a) == pytest.approx(0.91, abs=0.005)


@pytest.mark.parametrize("kwargs,field", [
    (dict(D=2.0, N=100, phi=0.5, m=1), "D"),
    (dict(D=0.0, N=100, phi=0.5, m=1), "D"),
    (dict(D=1.5, N=100, phi=0.5, m=3), "multiple of m"),
    (dict(D=1.5, N=0, phi=0.5, m=1), "N"),
    (dict(D=1.5, N=2000, phi=0.5, m=2, ratio=50), "ratio"),
    (dict(D=1.5, N=2000, phi=0.5, ratio=0.5), "ratio"),
    (dict(D=1.5, N=100, phi=0.5), "ratio"),
])
def test_bad_inputs_name_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        power_law_disks(**kwargs)


def test_trial_streams_are_reproducible_and_independent():
    a = trial_rng(7, 3).random(5)
    np.testing.assert_array_equal(a, trial_rng(7, 3).random(5))
    assert not np.array_equal(a, trial_rng(7, 2).random(5))
    assert not np.array_equal(a, trial_rng(8, 3).random(5))
    with pytest.raises(ConfigError, match="trial"):
        trial_rng(7, -1)
