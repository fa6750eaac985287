"""Table I rows and files, and the figures, from synthetic case curves."""

import numpy as np
import pandas as pd
import pytest

from fracpack import plots, plots_pores, stats, tables
from fracpack.structure.curves import average_trials
from fracpack.errors import ConfigError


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
    data = average_trials(per)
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
        average_trials(bad)


def test_one_trial_rule():
    # the one rule: plain mean, std(ddof=1)/sqrt(T); one trial: NaN error (not 0)
    v = np.array([[1.0, 2.0, np.nan], [3.0, 6.0, 1.0], [5.0, 7.0, 2.0]])
    mean, sem = stats.trial_mean(v)
    assert np.allclose(mean[:2], [3.0, 5.0]) and np.isnan(mean[2])   # NaN in a trial stays
    assert np.allclose(sem[:2], [2.0 / np.sqrt(3), np.sqrt(7.0) / np.sqrt(3)])
    m1, s1 = stats.trial_mean(v[:1, :2])
    assert np.array_equal(m1, [1.0, 2.0]) and np.isnan(s1).all()
    assert np.isnan(stats.trial_spread([4.2]))
    m, s = stats.trial_mean([1.0, 2.0])                # per-trial scalars, shape (T,)
    assert m == 1.5 and s == pytest.approx(0.5)
    with pytest.raises(ConfigError, match="ntrials >= 1"):
        stats.trial_mean(np.empty((0, 3)))


def md_cells(text):
    """The body cells of the Markdown table in ``text``, row by row."""
    lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines[1:]]


def test_exponent_row_and_files(tmp_path):
    data, attrs = synthetic_case()
    row = tables.exponent_row("dt-292", data, attrs)
    assert row["alpha"] == pytest.approx(1.5, abs=0.01)
    assert row["D_f"] == pytest.approx(1.45, abs=0.01)
    assert (row["Rq_min"], row["Rq_max"]) == (5.0, 60.0)
    tables.write_exponents([row], tmp_path / "e.csv", tmp_path / "e.md", tmp_path / "e.tex")
    df = pd.read_csv(tmp_path / "e.csv")
    assert list(df.columns) == list(tables.COLUMNS)
    assert df.loc[0, "alpha"] == float(f"{row['alpha']:.6g}")        # rounded, 6 digits
    md = (tmp_path / "e.md").read_text()
    assert "| dt-292 | 1.5 | DT | periodic | 125000 | 292 | 0.955 |" in md
    assert md.split("\n")[2].endswith("| 10 | 100 |")  # r/R in units of 1e-3
    tex = (tmp_path / "e.tex").read_text()
    assert tex.count(r"\\") == 2 and r"\toprule" in tex and r"\hline" not in tex
    assert tex.splitlines()[4].startswith("dt-292 & 1.5 & DT")     # a case column here too
    attrs.pop("fit_r")
    with pytest.raises(ConfigError, match="fit_r"):
        tables.exponent_row("dt-292", data, attrs)


@pytest.mark.parametrize("value,text", [(20000.0, "20000"), (99.99999999999997, "100"),
                                        (0.9500000000000001, "0.95"), (125000, "125000"),
                                        (1.297326519231637, "1.29733"), (np.nan, ""),
                                        (None, ""), ("no range", "no range")])
def test_csv_values_are_rounded_without_float_noise(value, text):
    assert tables.csv_value(value) == text


@pytest.mark.parametrize("value,err,text", [(1.2974, 0.0064, "1.297(6)"),
                                            (1.2152, 0.0111, "1.215(11)"),
                                            (17064.5, 26.1, "17064(26)"),
                                            (0.6304, 0.0, "0.63"), (0.6304, np.nan, "0.63"),
                                            (np.nan, 0.1, "—")])
def test_value_with_error_in_the_last_digit(value, err, text):
    assert tables.value_error(value, err) == text


def summary_attrs(**kw):
    at = {"protocol": "dt", "bc": "zero", "D": 1.5, "ratio": 100.0, "N": 20000, "trials": 3,
          "a": 1e-3, "R": 0.1, "count": "pixels", "pixels": 8192, "neighbourhood": 8,
          "p_lo": 1.0, "p_hi": 1.08, "c_lo": 1.0, "c_hi": 100.0}
    for k in ("phi", "S_pcov", "F_p", "d_over_a", "Np_d", "mean_rp_over_d", "S_d", "D_p", "D_c"):
        at[k], at[k + "_sem"] = 0.5, 0.01
    at["D_p_fit"] = at["D_c_fit"] = "power law"
    at.update(kw)
    return at


def test_pores_table_no_range_labels_and_notes(tmp_path):
    summaries = [("a", summary_attrs(D_p=np.nan, D_p_sem=np.nan, D_p_fit="short range",
                                     placement="contact")),
                 ("b", summary_attrs(trials=1, phi_sem=np.nan, S_pcov_sem=np.nan,
                                     protocol="dt+cp"))]
    out = [tmp_path / f"p.{e}" for e in ("csv", "md", "tex")]
    tables.write_pore_table(summaries, *out, alpha={"a": (1.31, 0.005)})
    df = pd.read_csv(out[0], keep_default_na=False)
    assert list(df.columns) == list(tables.PORE_COLUMNS)
    assert df.loc[0, "D_p"] == "no range" and df.loc[0, "D_p_sem"] == ""
    assert df.loc[1, "S_pcov_sem"] == "" and df.loc[1, "alpha"] == ""
    md = out[1].read_text()
    a, b = md_cells(md)
    assert a[:4] == ["a", "1.5", "DT, contact", "zero"] and b[2] == "DT+CP"
    heads = [c.strip() for c in md.splitlines()[0].strip("|").split("|")]
    assert a[heads.index("D_p")] == "no range" and a[heads.index("alpha")] == "1.310(5)"
    assert b[heads.index("S_pcov")] == "0.5" and b[heads.index("alpha")] == "—"
    # every empty or unusual cell is explained under the table
    assert "One trial (b)" in md and "no range (a D_p):" in md and "— in alpha (b)" in md
    tex = out[2].read_text()
    assert r"\toprule" in tex and "DT, contact" in tex and "no range" in tex and "---" in tex
    assert tex.count(r"\\") == 3


def test_pores_table_says_which_exponents_are_no_power_law_or_the_disks_D(tmp_path):
    summaries = [("gap", summary_attrs(D_p=np.nan, D_p_sem=np.nan, D_p_fit="not a power law",
                                       trials=1)),
                 ("dt", summary_attrs(D_c=1.50004, D_c_sem=4e-6, D_c_fit="disks' D"))]
    out = [tmp_path / f"p.{e}" for e in ("csv", "md", "tex")]
    tables.write_pore_table(summaries, *out)
    df = pd.read_csv(out[0], keep_default_na=False)
    assert list(df.columns[-2:]) == ["D_p_fit", "D_c_fit"]     # the layout extended
    assert df.loc[0, "D_p"] == "no range" and df.loc[0, "D_p_fit"] == "not a power law"
    assert df.loc[1, "D_c"] == 1.50004 and df.loc[1, "D_c_fit"] == "disks' D"
    md = out[1].read_text()
    heads = [c.strip() for c in md.splitlines()[0].strip("|").split("|")]
    gap, dt = md_cells(md)
    assert gap[heads.index("D_p")] == "no range"
    assert dt[heads.index("D_c")] == "1.500040(4), disks' D"
    assert "no range (gap D_p): in at least one trial the distribution is not a power law" in md
    assert "disks' D (dt): D_c restates the disks' own D" in md
    assert "disks' D" in out[2].read_text()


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


@pytest.mark.slow
def test_figures_are_written(tmp_path):
    cases = [("a", *synthetic_case(seed=1)), ("b", *synthetic_case(alpha=1.7, seed=2))]
    for kind in ("S", "M"):
        out = plots.plot_curves(cases, [tmp_path / f"{kind}.png", tmp_path / f"{kind}.pdf"], kind)
        assert all(p.stat().st_size > 1000 for p in out)
    rng = np.random.default_rng(3)
    out = plots.plot_packing(rng.random((200, 2)), np.full(200, 0.02), "periodic",
                             [tmp_path / "p.png"], window=(0.2, 0.2, 0.5))
    assert out[0].stat().st_size > 1000


@pytest.mark.slow
def test_pore_figures_share_the_one_saver(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(4)
    x = np.geomspace(0.1, 50, 40)
    summaries = [(cid, {"r_over_a": x, "Np": np.outer(1 + 0.1 * rng.random(t), x**-1.5),
                        "Nc": np.outer(1 + 0.1 * rng.random(t), 2 * x**-1.5)},
                  {"p_lo": 1.0, "p_hi": 5.0, "c_lo": 1.0, "c_hi": 30.0, "D_p": 1.5, "D_c": np.nan})
                 for cid, t in (("three trials", 3), ("one trial", 1))]
    out = plots_pores.plot_distributions(summaries, [tmp_path / "d.png", tmp_path / "d.pdf"])
    out += plots_pores.plot_erosion(rng.integers(0, 9, (40, 40)), [tmp_path / "e.png"])
    out += plots.plot_curves([("a", *synthetic_case(seed=1))], [tmp_path / "S.png"], "S")
    assert all(p.stat().st_size > 1000 for p in out)
    for name in ("d.png", "e.png", "S.png"):                  # one resolution for all
        dpi = Image.open(tmp_path / name).info["dpi"]
        assert np.allclose(dpi, plots.DPI, atol=0.5)


def _line(ax, gid):
    found = [ln for ln in ax.lines if ln.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


@pytest.mark.parametrize("kind", ["S", "M"])
def test_fit_range_is_marked_on_each_curve_with_its_power_law(kind):
    # two cases with the same fit range: each range must sit on its own curve
    cases = [("a", *synthetic_case(seed=1)), ("b", *synthetic_case(alpha=1.7, D_f=1.3, seed=2))]
    fig = plots.curves_figure(cases, kind)
    ax = fig.axes[0]
    for k, (cid, data, attrs) in enumerate(cases):
        curve, seg = _line(ax, f"curve:{cid}"), _line(ax, f"fit-range:{cid}")
        cx, cy = curve.get_data()
        sx, sy = seg.get_data()
        lo, hi = attrs["fit_q"] if kind == "S" else attrs["fit_r"]
        x = data["qR"] if kind == "S" else data["rR"]
        inside = x[(x >= lo) & (x <= hi)]
        assert np.array_equal(sx, inside)                   # every grid point of the range
        idx = np.searchsorted(cx, sx)
        assert np.array_equal(cx[idx], sx) and np.array_equal(cy[idx], sy)   # on the curve
        assert seg.get_color() == curve.get_color() and seg.get_linewidth() > 2 * curve.get_linewidth()
        # the fitted power law: a straight line in log-log over the range, of the
        # slope Table I reports and close to the synthetic exponent
        fx, fy = _line(ax, f"fit-line:{cid}").get_data()
        slope = np.diff(np.log(fy)) / np.diff(np.log(fx))
        row = tables.exponent_row(cid, data, attrs)
        want = -row["alpha"] if kind == "S" else row["D_f"]
        assert slope[0] == pytest.approx(want, abs=1e-9)
        true = -(1.5, 1.7)[k] if kind == "S" else (1.45, 1.3)[k]
        assert slope[0] == pytest.approx(true, abs=0.02)
        err = row["alpha_err"] if kind == "S" else row["D_f_err"]
        assert tables.value_error(abs(want), err) in curve.get_label()
        assert fx[0] == pytest.approx(sx[0]) and fx[-1] == pytest.approx(sx[-1])
    plots.pyplot().close(fig)


def test_M_axis_starts_where_M_leaves_its_plateau():
    data, attrs = synthetic_case(seed=3)
    r0 = 3e-3
    for key in ("M", "M_trials"):
        data[key] = np.maximum(1.0, (data["rR"] / r0) ** 1.45)
    fig = plots.curves_figure([("a", data, attrs)], "M")
    x, y = _line(fig.axes[0], "curve:a").get_data()
    first_up = data["rR"][data["rR"] > r0][0]
    assert x[0] < first_up and x[1] == first_up and y[0] == 1.0    # one plateau point
    plots.pyplot().close(fig)


def test_log_band_never_reaches_zero_and_is_the_sem_where_small():
    y = np.array([10.0, 1.0, 0.3, 2.0])
    e = np.array([0.01, 1.0, 0.9, np.nan])
    lo, hi = plots.log_band(y, e)
    assert np.all(lo > 0) and np.all(lo <= y) and np.all(hi >= y)
    assert lo[0] == pytest.approx(y[0] - e[0], rel=1e-5) and hi[0] == y[0] + e[0]
    assert hi[2] / y[2] == pytest.approx(y[2] / lo[2])          # mirror image in log y
    assert lo[3] == hi[3] == y[3]                               # one trial: no band


def test_pore_fit_ranges_sit_on_their_own_curves():
    x = np.geomspace(0.1, 50, 60)
    summaries = [(cid, {"r_over_a": x, "Np": np.outer(np.ones(3), s * x**-D),
                        "Nc": np.outer(np.ones(3), 2 * s * x**-D)},
                  {"p_lo": 1.0, "p_hi": 5.0, "c_lo": 1.0, "c_hi": 30.0, "D_p": D,
                   "D_c": np.nan if cid == "b" else D})
                 for cid, s, D in (("a", 1.0, 1.5), ("b", 3.0, 1.2))]
    fig = plots_pores.distributions_figure(summaries)
    ax_p, ax_c = fig.axes[:2]
    for cid, data, at in summaries:
        curve, seg = _line(ax_p, f"curve:{cid}:Np"), _line(ax_p, f"fit-range:{cid}:Np")
        f = curve.get_ydata()[0] / data["Np"][0][0]        # the case's shift
        sx, sy = seg.get_data()
        assert sx.min() >= 1.0 and sx.max() <= 5.0
        np.testing.assert_allclose(sy, f * data["Np"][0][np.isin(x, sx)])
        assert seg.get_color() == curve.get_color()
        fx, fy = _line(ax_p, f"fit-line:{cid}:Np").get_data()
        assert np.log(fy[1] / fy[0]) / np.log(fx[1] / fx[0]) == pytest.approx(-at["D_p"])
        np.testing.assert_allclose(fy, f * data["Np"][0][np.isin(x, fx)], rtol=1e-9)
    # a NaN exponent: no range drawn, said in the legend
    assert not [ln for ln in ax_c.lines if ln.get_gid() == "fit-range:b:Nc"]
    assert "no range" in _line(ax_c, "curve:b:Nc").get_label()
    plots.pyplot().close(fig)


def test_packing_picture_zooms_into_the_densest_pores_for_large_N():
    rng = np.random.default_rng(5)
    n = plots.ZOOM_N
    pos, rad = rng.random((n, 2)), np.full(n, 0.001)
    pc = np.vstack([rng.random((200, 2)), 0.7 + 0.02 * rng.random((300, 2))])   # a pore cluster
    fig, zoom = plots.packing_figure(pos, rad, "zero", pores=(pc, np.full(500, 1e-4)),
                                     title=plots.case_title("c", {"protocol": "dt", "bc": "zero",
                                                                  "D": 1.5, "ratio": 100.0,
                                                                  "phi": 0.9, "N": n}))
    x0, y0, side = zoom
    assert side == pytest.approx(plots.ZOOM_SIDE, rel=0.02)
    assert x0 <= 0.7 and x0 + side >= 0.72 and y0 <= 0.7 and y0 + side >= 0.72
    assert len(fig.axes) == 2
    title = fig._suptitle.get_text()
    for part in ("c: DT zero", "$D$ = 1.5", "$R/a$ = 100", r"$\varphi$ = 0.900", f"$N$ = {n}"):
        assert part in title
    plots.pyplot().close(fig)
    fig, zoom = plots.packing_figure(pos[:100], rad[:100], "zero")
    assert zoom is None and len(fig.axes) == 1
    plots.pyplot().close(fig)


def test_trimmed_case_shows_the_kept_squares_phi_with_a_note(tmp_path):
    data, attrs = synthetic_case(seed=4)
    attrs.update(phi=1.013, phi_square=0.941, trim=0.92)
    row = tables.exponent_row("t", data, attrs)
    plain = tables.exponent_row("p", *synthetic_case(seed=5))
    assert row["phi"] == 0.941 and plain["phi"] == 0.955
    out = [tmp_path / f"e.{ext}" for ext in ("csv", "md", "tex")]
    tables.write_exponents([plain, row], *out)
    assert pd.read_csv(out[0])["phi"].tolist() == [0.955, 0.941]
    md = out[1].read_text()
    assert "| t | 1.5 | DT, trimmed | periodic |" in md and "| 0.941 |" in md
    assert "counting the disks that overhang it whole: t: 1.013" in md
    assert "overhang it whole" in out[2].read_text()
