"""The paper figures' artists: panels, curves, error curves, fit borders, labels."""

import numpy as np
import pytest

from fracpack import plots_paper as pp
from fracpack.structure.curves import average_trials


def case(protocol="dt", trials=3, seed=0, trimmed=False, N=10000.0):
    rng = np.random.default_rng(seed)
    R = 0.05
    qR = np.geomspace(0.1, 3000, 120)
    rR = np.geomspace(1e-4, 1, 90)
    per = [{"qR": qR, "rR": rR, "q": qR / R, "r": rR * R,
            "S": qR**-1.5 * np.exp(0.05 * rng.standard_normal(qR.size)),
            "S_smooth": qR**-1.5 * np.exp(0.02 * rng.standard_normal(qR.size)),
            "M": 1 + 1e4 * rR**1.5 * np.exp(0.02 * rng.standard_normal(rR.size))}
           for _ in range(trials)]
    attrs = {"protocol": protocol, "bc": "periodic", "D": 1.5, "ratio": 292.0, "N": N,
             "trials": trials, "fit_q": np.array([5.0, 60.0]), "fit_r": np.array([0.01, 0.1])}
    if trimmed:
        attrs["trimmed"] = True
    return average_trials(per), attrs


def gids(ax, prefix):
    return [a.get_gid() for a in ax.get_children() if str(a.get_gid()).startswith(prefix)]


def test_structure_figure_composition():
    cases = [("dt-292", *case("dt")), ("dtcp-292", *case("dt+cp", seed=1)),
             ("cp-292", *case("cp", seed=2)), ("dt-1575-trim", *case("dt", 2, 3, True))]
    fig = pp.structure_figure(cases, missing=["x: not run"])
    assert len(fig.axes) == 2
    for ax, kind in zip(fig.axes, "SM"):
        curves = [l for l in ax.get_lines() if str(l.get_gid()).startswith("curve:")]
        assert [l.get_gid() for l in curves] == [f"curve:{c[0]}:{kind}" for c in cases]
        # the study's styles: DT black solid, DT+CP dashed orange, CP blue, trimmed green
        assert curves[0].get_color() == "black" and curves[0].get_linestyle() == "-"
        assert curves[1].get_color() == "tab:orange" and curves[1].get_linestyle() == "--"
        assert curves[2].get_color() == "tab:blue" and curves[3].get_color() == "tab:green"
        # shifted by 10 per case: the ratio of consecutive curves at one x is 10 x (y ratio)
        y0, y1 = curves[0].get_ydata()[5], curves[1].get_ydata()[5]
        assert 3 < y1 / y0 < 30
        errs = [l for l in ax.get_lines() if str(l.get_gid()).startswith("err:")]
        assert len(errs) == 4 and all(l.get_color() == "red" for l in errs)
        borders = [l for l in ax.get_lines() if str(l.get_gid()).startswith("fit-border:")]
        assert len(borders) == 8 and all(l.get_linestyle() == ":" for l in borders)
        assert "N$ = 10000" in curves[0].get_label() and "3 trials" in curves[0].get_label()
    assert fig.axes[0].get_xlabel() == "$qR$" and fig.axes[1].get_xlabel() == "$r/R$"
    assert any("not run: x" in t.get_text() for t in fig.texts)


def test_supplement_figure_rows_and_not_run():
    pos = np.random.default_rng(0).random((50, 2))
    rows = [("dt-d17", case("dt"), (pos, np.full(50, 0.01), "zero")),
            ("cp-d17-292", None, None), ("cp-d17-1497", case("cp", seed=4), None)]
    fig = pp.supplement_figure(rows)
    assert len(fig.axes) == 9
    assert len(fig.axes[0].collections) == 1          # the packing's disks
    assert [t.get_text() for t in fig.axes[4].texts] == ["cp-d17-292: not run"]
    assert gids(fig.axes[7], "curve:") == ["curve:cp-d17-1497:S"]
    assert gids(fig.axes[8], "curve:") == ["curve:cp-d17-1497:M"]


def test_pores_figure_colours_and_cut_at_a():
    r = np.geomspace(0.2, 50, 40)
    data = {"r_over_a": r, "Np": np.vstack([1e4 * r**-1.5] * 2),
            "Nc": np.vstack([2e4 * r**-1.5] * 2)}
    summ = [(cid, data, {"protocol": p, "N": 1000.0, "trials": 2})
            for cid, p in (("cp-1575", "cp"), ("dt-1575", "dt"), ("gap-1575", "gap"))]
    fig = pp.pores_figure(summ)
    assert len(fig.axes) == 2
    lines = [l for l in fig.axes[0].get_lines() if str(l.get_gid()).startswith("curve:")]
    assert [l.get_color() for l in lines] == ["tab:red", "black", "tab:blue"]
    assert all(np.min(l.get_xdata()) >= 1.0 for l in lines)          # r >= a
    assert lines[1].get_ydata()[0] == pytest.approx(10 * lines[0].get_ydata()[0])


def test_trim_and_erosion_figures():
    rng = np.random.default_rng(1)
    pos = rng.random((200, 2))
    fig, kept = pp.trim_figure(pos, np.full(200, 0.005), 0.92)
    ax = fig.axes[0]
    inner = np.all((pos >= 0.04) & (pos < 0.96), axis=1).sum()
    assert kept == inner
    assert {c.get_gid() for c in ax.collections} == {"disks:kept", "disks:removed"}
    assert [p.get_gid() for p in ax.patches] == ["inner-square"]
    fig = pp.erosion_figure(rng.integers(0, 9, (20, 20)))
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels[1:7] == [f"step {k}" for k in range(1, 7)]
    assert pp.EROSION_COLOURS == ("red", "green", "blue", "cyan", "magenta", "orange")


def test_methods_figure_panels():
    rng = np.random.default_rng(2)
    pos = rng.random((30, 2))
    panels = [("dt-1575 (DT)", pos, np.full(30, 0.01), "zero", None),
              ("cp-1575: not run", None, None, None, None),
              ("gap-1575 (GAP)", pos, np.full(30, 0.01), "zero", (pos[:3], np.full(3, 0.002)))]
    fig = pp.methods_figure(panels)
    assert [ax.get_title() for ax in fig.axes] == ["(a) dt-1575 (DT)", "(b) cp-1575: not run",
                                                   "(c) gap-1575 (GAP)"]
    assert len(fig.axes[0].collections) == 1 and len(fig.axes[2].collections) == 2  # + pores
    assert [t.get_text() for t in fig.axes[1].texts] == ["not run"]


def test_a_single_curve_is_not_labelled_shifted():
    one = pp.structure_figure([("gap-1575", *case("gap"))])
    two = pp.structure_figure([("dt-292", *case("dt")), ("cp-292", *case("cp", seed=2))])
    assert all("shifted" not in ax.get_ylabel() for ax in one.axes)
    assert all(ax.get_ylabel().endswith("(shifted by 10)") for ax in two.axes)
    r = np.geomspace(0.2, 50, 40)
    data = {"r_over_a": r, "Np": np.vstack([r**-1.5] * 2), "Nc": np.vstack([r**-1.5] * 2)}
    fig = pp.pores_figure([("dt-1575", data, {"protocol": "dt"})])
    assert all("shifted" not in ax.get_ylabel() for ax in fig.axes)


def test_supplement_panels_are_lettered_row_by_row():
    rows = [("dt-d17", case("dt"), None), ("cp-d17-292", None, None)]
    fig = pp.supplement_figure(rows)
    assert [ax.get_title(loc="left") for ax in fig.axes] == [f"({c})" for c in "abcdef"]
    # a row not run: one note, in its middle panel
    assert [t.get_text() for ax in fig.axes[3:] for t in ax.texts] == ["cp-d17-292: not run"]


def test_legend_names_only_what_is_drawn_and_empty_figures_say_not_run():
    data, attrs = case("gap", trials=1)
    data = dict(data, S_smooth_err=np.full_like(data["S_smooth"], np.nan),
                M_err=np.full_like(data["M"], np.nan))       # one packing: no error
    attrs.pop("fit_r")
    fig = pp.structure_figure([("gap-1575", data, attrs)])
    for ax, kind in zip(fig.axes, "SM"):
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert not gids(ax, "err:")                       # one trial: no error curve
        assert "error after averaging over trials" not in labels
        assert ("fit range borders" in labels) == (kind == "S")
    three = pp.structure_figure([("dt-292", *case("dt"))])
    labels = [t.get_text() for t in three.axes[0].get_legend().get_texts()]
    assert "error after averaging over trials" in labels and "fit range borders" in labels
    empty = pp.structure_figure([], missing=["dt-2500"])
    assert all(not ax.axison and [t.get_text() for t in ax.texts] == ["not run"]
               for ax in empty.axes)
    assert all(not ax.axison for ax in pp.pores_figure([], missing=["x"]).axes)
