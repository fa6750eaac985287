"""Table I rows and files, and the figures, from synthetic case curves."""

import numpy as np
import pandas as pd
import pytest

from fracpack import plots, structure, tables
from fracpack.disks import ConfigError


def synthetic_case(alpha=1.5, D_f=1.45, trials=4, seed=0):
    rng = np.random.default_rng(seed)
    R = 0.05
    qR = np.geomspace(0.1, 3000, 200)
    rR = np.geomspace(1e-4, 1, 150)
    per = [{"qR": qR, "rR": rR, "q": qR / R, "r": rR * R,
            "S": qR**-alpha * np.exp(0.05 * rng.standard_normal(qR.size)),
            "S_smooth": qR**-alpha * np.exp(0.01 * rng.standard_normal(qR.size)),
            "M": 1e4 * rR**D_f * np.exp(0.01 * rng.standard_normal(rR.size))}
           for _ in range(trials)]
    data = structure.average_trials(per)
    attrs = {"protocol": "dt", "bc": "periodic", "phi": 0.955, "D": 1.5, "ratio": 292.0,
             "N": 125000.0, "R": R, "trials": trials, "fit_q": np.array([5.0, 60.0]),
             "fit_r": np.array([0.01, 0.1])}
    return data, attrs


def test_average_trials():
    data, _ = synthetic_case()
    assert data["S_trials"].shape == (4, 200)
    assert np.allclose(data["M"], data["M_trials"].mean(0))
    assert np.allclose(data["M_err"], data["M_trials"].std(0, ddof=1) / 2)
    bad = [{"qR": np.ones(3), "rR": np.ones(2), "q": 1, "r": 1, "S": 1, "S_smooth": 1, "M": 1},
           {"qR": np.ones(4), "rR": np.ones(2), "q": 1, "r": 1, "S": 1, "S_smooth": 1, "M": 1}]
    with pytest.raises(ConfigError, match="qR"):
        structure.average_trials(bad)


def test_one_trial_rule():
    # the one rule: plain mean, std(ddof=1)/sqrt(T); one trial: NaN error (not 0)
    v = np.array([[1.0, 2.0, np.nan], [3.0, 6.0, 1.0], [5.0, 7.0, 2.0]])
    mean, sem = structure.trial_mean(v)
    assert np.allclose(mean[:2], [3.0, 5.0]) and np.isnan(mean[2])   # NaN in a trial stays
    assert np.allclose(sem[:2], [2.0 / np.sqrt(3), np.sqrt(7.0) / np.sqrt(3)])
    m1, s1 = structure.trial_mean(v[:1, :2])
    assert np.array_equal(m1, [1.0, 2.0]) and np.isnan(s1).all()
    assert np.isnan(structure.trial_spread([4.2]))
    m, s = structure.trial_mean([1.0, 2.0])                # per-trial scalars, shape (T,)
    assert m == 1.5 and s == pytest.approx(0.5)
    with pytest.raises(ConfigError, match="ntrials >= 1"):
        structure.trial_mean(np.empty((0, 3)))


def test_exponent_row_and_files(tmp_path):
    data, attrs = synthetic_case()
    row = tables.exponent_row("dt-292", data, attrs)
    assert row["alpha"] == pytest.approx(1.5, abs=0.01)
    assert row["D_f"] == pytest.approx(1.45, abs=0.01)
    assert (row["Rq_min"], row["Rq_max"]) == (5.0, 60.0)
    tables.write_exponents([row], tmp_path / "e.csv", tmp_path / "e.md", tmp_path / "e.tex")
    df = pd.read_csv(tmp_path / "e.csv")
    assert list(df.columns) == list(tables.COLUMNS)
    assert df.loc[0, "alpha"] == pytest.approx(row["alpha"])
    md = (tmp_path / "e.md").read_text()
    assert "| dt-292 | 1.5 | DT | periodic | 125000 | 292 | 0.955 |" in md
    assert md.split("\n")[2].endswith("| 10 | 100 |")  # r/R in units of 1e-3
    tex = (tmp_path / "e.tex").read_text()
    assert r"\pm" in tex and tex.count(r"\\") == 2
    attrs.pop("fit_r")
    with pytest.raises(ConfigError, match="fit_r"):
        tables.exponent_row("dt-292", data, attrs)


@pytest.mark.parametrize("extra,label", [
    ({}, "DT"),
    ({"placement": "uniform"}, "DT"),
    ({"placement": "contact"}, "DT, contact"),
    ({"placement": "contact", "trim": 0.92}, "DT, contact, trimmed"),
    ({"protocol": "dt+cp"}, "DT+CP"),
])
def test_protocol_label_names_the_options(tmp_path, extra, label):
    data, attrs = synthetic_case()
    attrs.update(extra)
    tables.write_exponents([tables.exponent_row("x", data, attrs)], tmp_path / "e.csv",
                           tmp_path / "e.md", tmp_path / "e.tex")
    assert f"| x | 1.5 | {label} | periodic |" in (tmp_path / "e.md").read_text()


def test_figures_are_written(tmp_path):
    cases = [("a", *synthetic_case(seed=1)), ("b", *synthetic_case(alpha=1.7, seed=2))]
    for kind in ("S", "M"):
        out = plots.plot_curves(cases, [tmp_path / f"{kind}.png", tmp_path / f"{kind}.pdf"], kind)
        assert all(p.stat().st_size > 1000 for p in out)
    rng = np.random.default_rng(3)
    out = plots.plot_packing(rng.random((200, 2)), np.full(200, 0.02), "periodic",
                             [tmp_path / "p.png"], window=(0.2, 0.2, 0.5))
    assert out[0].stat().st_size > 1000
