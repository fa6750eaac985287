"""The radii reading (``disks: {radii: quantiles | random}``): the random draws follow the
continuous law, the quantiles are unchanged, bad values are refused by field and choices."""

import numpy as np
import pytest
from scipy import stats

from fracpack import stages
from fracpack.cli import main
from fracpack.disks import RADII_READINGS, power_law_disks, radii_rng, trial_rng
from fracpack.errors import ConfigError
from fracpack.io.layouts import read_packing
from fracpack.scene import read_scene
from fracpack.settings import DiskSettings, DTSettings

FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
DT_CASE = {"id": "z", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero", "phi": 0.8,
           "seed": 3, "fit": FIT}


def _law_cdf(D, ratio):
    """The CDF of r/a under the density ~ r^(-D-1) on [1, ratio] (docs/methods.md section 1)."""
    return lambda x: (1.0 - np.asarray(x, float) ** -D) / (1.0 - ratio**-D)


@pytest.mark.parametrize("D,N,m", [(1.5, 40000, 4), (1.9, 40000, 2)])
def test_random_radii_follow_the_continuous_law(D, N, m):
    s = power_law_disks(D, N, 0.9, m=m, reading="random", rng=radii_rng(11, 0))
    r = s.radii
    assert s.reading == "random" and s.N == N and len(r) == N
    assert np.all(np.diff(r) <= 0) and np.pi * np.sum(r**2) == pytest.approx(0.9, rel=1e-12)
    # in units of the smallest draw (above a by about a / (N D), far below the KS resolution)
    x = r / r.min()
    assert x.max() <= s.ratio * (1 + 1e-9)
    ks = stats.kstest(x, _law_cdf(D, s.ratio))
    assert ks.pvalue > 0.05 and ks.statistic < 1.36 / np.sqrt(N)
    # the test has power: the law of another D is refused by a wide margin
    assert stats.kstest(x, _law_cdf(D + 0.1, s.ratio)).pvalue < 1e-6


def test_random_radii_are_not_the_quantiles_and_each_trial_draws_its_own():
    q = power_law_disks(1.5, 20000, 0.9, m=4)
    a = power_law_disks(1.5, 20000, 0.9, m=4, reading="random", rng=radii_rng(11, 0))
    again = power_law_disks(1.5, 20000, 0.9, m=4, reading="random", rng=radii_rng(11, 0))
    other = power_law_disks(1.5, 20000, 0.9, m=4, reading="random", rng=radii_rng(11, 1))
    np.testing.assert_array_equal(a.radii, again.radii)          # same seed, same bits
    assert not np.array_equal(a.radii, other.radii)
    assert not np.allclose(a.radii, q.radii, rtol=1e-3)
    # the quantiles repeat each radius m times, the draws (almost surely) never
    assert len(np.unique(q.radii)) == 5000 and len(np.unique(a.radii)) == 20000
    # the radii stream is not the placement's
    assert not np.array_equal(radii_rng(11, 0).random(4), trial_rng(11, 0).random(4))


def test_quantiles_are_unchanged_by_the_option():
    D, N, m, phi = 1.5, 12000, 3, 0.85
    default = power_law_disks(D, N, phi, m=m)
    explicit = power_law_disks(D, N, phi, m=m, reading="quantiles")
    assert default.reading == explicit.reading == "quantiles"
    assert default.radii.tobytes() == explicit.radii.tobytes()
    # docs/methods.md section 1: r_i = i^(-1/D), i = 1..N0, m times each, scaled to phi
    want = np.repeat(np.arange(1, N // m + 1, dtype=np.float64) ** (-1 / D), m)
    want *= np.sqrt(phi / (np.pi * np.sum(want**2)))
    assert default.radii.tobytes() == want.tobytes()


def test_the_reading_and_its_stream_go_together():
    with pytest.raises(ConfigError, match=r"reading = 'uniform' is not allowed; choose one of "
                                          r"\('quantiles', 'random'\)"):
        power_law_disks(1.5, 100, 0.5, m=1, reading="uniform")
    with pytest.raises(ValueError, match="needs an rng"):
        power_law_disks(1.5, 100, 0.5, m=1, reading="random")
    with pytest.raises(ValueError, match="needs an rng"):
        power_law_disks(1.5, 100, 0.5, m=1, rng=radii_rng(0, 0))


@pytest.mark.parametrize("block,message", [
    ({"radii": "uniform"}, "disks.radii = 'uniform' is not allowed; choose one of "
                           "('quantiles', 'random')"),
    ({"radii": True}, "disks.radii = True is not allowed"),
    ({"radius": "random"}, "top level: disks: unknown keys ['radius']; allowed: ['radii']"),
    ("random", "disks must be a mapping"),
])
def test_bad_disks_blocks_are_refused_naming_the_field(block, message):
    gap = {"id": "g", "protocol": "gap", "ratio": 20, "fit": FIT}
    for cases in ([DT_CASE], [gap]):       # a GAP-only scene checks it too
        with pytest.raises(ConfigError) as err:
            read_scene({"cases": cases, "disks": block})
        assert message in str(err.value)
    assert DiskSettings().radii == "quantiles" and RADII_READINGS == ("quantiles", "random")


def test_the_scene_gives_every_dt_made_case_the_reading():
    cp = dict(DT_CASE, id="c", protocol="cp", bc="periodic", phi=0.66, N=1200, m=2)
    trim = {"id": "t", "protocol": "trim", "source": "z", "fit": FIT}
    plain = read_scene({"cases": [DT_CASE, cp, trim]})
    drawn = read_scene({"cases": [DT_CASE, cp, trim], "disks": {"radii": "random"}})
    for cid in ("z", "c"):
        # the default adds no option: the jobs of existing results keep their command line
        assert "--radii" not in plain.cases[cid].dt_argv(0)
        assert drawn.cases[cid].dt_argv(2) == plain.cases[cid].dt_argv(2) + " --radii random"
    assert drawn.cases["t"].disks.radii == "random"    # trim trims its source's packings


def test_the_dt_stage_packs_the_reading(tmp_path):
    dt = DTSettings(D=1.5, N=600, m=1, bc="zero", phi=0.75, seed=3, trial=1)
    stages.pack_dt(dt, tmp_path / "q.h5")
    stages.pack_dt(dt, tmp_path / "q2.h5", disks=DiskSettings(radii="quantiles"))
    stages.pack_dt(dt, tmp_path / "r.h5", disks=DiskSettings(radii="random"))
    q, q2, r = (read_packing(tmp_path / f"{n}.h5") for n in ("q", "q2", "r"))
    assert q.positions.tobytes() == q2.positions.tobytes()
    assert (q.attrs["radii_reading"], r.attrs["radii_reading"]) == ("quantiles", "random")
    want = power_law_disks(1.5, 600, 0.75, m=1, reading="random", rng=radii_rng(3, 1)).radii
    np.testing.assert_array_equal(np.sort(r.radii), np.sort(want))
    quantiles = power_law_disks(1.5, 600, 0.75, m=1).radii
    np.testing.assert_array_equal(np.sort(q.radii), np.sort(quantiles))


def test_the_command_line_takes_the_reading_and_refuses_others(tmp_path, capsys):
    base = ["pack", "dt", "--D", "1.5", "--N", "400", "--m", "1", "--bc", "zero", "--phi", "0.7",
            "--no-gsd"]
    assert main(base + ["--radii", "random", "--out", str(tmp_path / "r.h5")]) == 0
    assert read_packing(tmp_path / "r.h5").attrs["radii_reading"] == "random"
    with pytest.raises(SystemExit) as err:
        main(base + ["--radii", "sorted", "--out", str(tmp_path / "bad.h5")])
    assert err.value.code == 2
    assert "disks.radii = 'sorted' is not allowed" in capsys.readouterr().err
    assert not (tmp_path / "bad.h5").exists()
