"""What the shared figures show: shifted curves kept apart, exponents with errors, labels."""

import numpy as np
import pytest

from fracpack import plots, plots_pores, tables
from fracpack import plots_paper as pp
from fracpack.structure.curves import average_trials


def case(S_of_qR, M_of_rR, trials=3, seed=0):
    """A case curves file's (data, attrs) with S_smooth = S_of_qR(qR), M = M_of_rR(rR), noisy."""
    rng = np.random.default_rng(seed)
    R = 0.05
    qR = np.geomspace(0.1, 3000, 160)
    rR = np.geomspace(1e-4, 1, 120)
    per = [{"qR": qR, "rR": rR, "q": qR / R, "r": rR * R,
            "S": S_of_qR(qR), "S_smooth": S_of_qR(qR) * np.exp(0.02 * rng.standard_normal(160)),
            "M": M_of_rR(rR) * np.exp(0.02 * rng.standard_normal(120))}
           for _ in range(trials)]
    attrs = {"protocol": "dt", "bc": "periodic", "phi": 0.95, "D": 1.5, "ratio": 100.0,
             "N": 2e4, "R": R, "trials": trials, "fit_q": np.array([5.0, 60.0]),
             "fit_r": np.array([0.01, 0.1])}
    return average_trials(per), attrs


#: two cases whose curves cross when the second is multiplied by 10 (S at qR = 10, M at
#: r/R = 0.01): the figures of the default scene had such pairs (cp-34 and gap-300)
CROSSING = [("steep", *case(lambda q: q**-1.5, lambda r: 1 + 1e4 * r**1.5, seed=1)),
            ("flat", *case(lambda q: 1e-2 * q**-0.5, lambda r: 1 + 1e2 * r**1.0, seed=2))]


def curve(ax, gid):
    found = [ln for ln in ax.lines if ln.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def apart(lower, upper, steps=False):
    """The smallest ratio upper / lower of two drawn log-log curves where both are drawn:
    at the points of either, the curves straight in log-log between points or, ``steps``,
    staircases holding the value of the point on their left."""
    (xl, yl), (xu, yu) = lower.get_data(), upper.get_data()
    at = np.union1d(xl, xu)
    at = at[(at >= max(xl[0], xu[0])) & (at <= min(xl[-1], xu[-1]))]

    def value(x, y):
        if steps:
            return y[np.searchsorted(x, at, side="right") - 1]
        return np.exp(np.interp(np.log(at), np.log(x), np.log(y)))
    return np.min(value(xu, yu) / value(xl, yl))


@pytest.mark.parametrize("kind", ["S", "M"])
def test_shifted_cases_never_cross(kind):
    fig = plots.curves_figure(CROSSING, kind)
    ax = fig.axes[0]
    low, high = curve(ax, "curve:steep"), curve(ax, "curve:flat")
    gap = apart(low, high)
    assert gap > 1                                       # "flat" above "steep" everywhere
    assert gap >= plots.SHIFT_GAP                        # bands included: curves further
    # the shift is the smallest power of 10 that does it: a tenth of it would not
    assert gap / 10 < plots.SHIFT_GAP
    n = round(np.log10(high.get_ydata()[-1] / CROSSING[1][1]["S_smooth" if kind == "S"
                                                                 else "M"][-1]))
    assert high.get_label().endswith(rf"(×$10^{{{n}}}$)") and n >= 2
    assert ax.get_ylabel().endswith("(shifted)")
    plots.pyplot().close(fig)


def test_separating_shifts_leave_apart_curves_alone():
    x = np.geomspace(1, 10, 5)
    y = x**-1.0
    assert plots.separating_shifts([(x, y, y), (x, 100 * y, 100 * y)]) == [0, 0]
    assert plots.separating_shifts([(x, y, y), (x, y, y)]) == [0, 1]      # 10 >= 2 x 1
    assert plots.separating_shifts([(x, y, y), (x, 6 * y, 6 * y)]) == [0, 0]
    assert plots.separating_shifts([(x, y, y), (x * 100, y, y)]) == [0, 0]   # no common x
    # a staircase: between its points it stays at the left value
    assert plots.separating_shifts([(np.array([1.0, 2.0]), np.array([1.0, 1.0]),
                                     np.array([1.0, 1.0])),
                                    (np.array([1.9, 3.0]), np.array([1.5, 1.5]),
                                     np.array([1.5, 1.5]))], steps=True) == [0, 1]


@pytest.mark.parametrize("kind", ["S", "M"])
def test_legend_gives_the_exponent_with_its_error(kind):
    fig = plots.curves_figure(CROSSING[:1], kind)
    row = tables.exponent_row("steep", *CROSSING[0][1:])
    want = (rf"$\alpha$ = {tables.value_error(row['alpha'], row['alpha_err'])}" if kind == "S"
            else rf"$D_f$ = {tables.value_error(row['D_f'], row['D_f_err'])}")
    label = curve(fig.axes[0], "curve:steep").get_label()
    assert want in label and "(" in want.split("=")[1]          # an error in parentheses
    # one case is drawn as it is: no factor in the legend, not "shifted" on the axis
    assert "×" not in label and "shifted" not in fig.axes[0].get_ylabel()
    plots.pyplot().close(fig)


def test_study_figures_say_shifted_only_when_a_curve_is():
    one = [("gap-1575", *case(lambda q: q**-1.5, lambda r: 1 + 1e4 * r**1.5))]
    for cases in (one, CROSSING):
        fig = pp.structure_figure(cases)
        assert all(("shifted by 10" in ax.get_ylabel()) == (len(cases) > 1) for ax in fig.axes)
        plots.pyplot().close(fig)
    x = np.geomspace(0.1, 50, 40)
    summary = ("cp", {"r_over_a": x, "Np": np.outer(np.ones(2), x**-1.5),
                      "Nc": np.outer(np.ones(2), 2 * x**-1.5)}, {"protocol": "cp"})
    for summaries in ([summary], [summary, summary]):
        fig = pp.pores_figure(summaries)
        assert all(("shifted by 10" in ax.get_ylabel()) == (len(summaries) > 1)
                   for ax in fig.axes)
        plots.pyplot().close(fig)


def pore_summary(Np, Nc, x, **at):
    return {"r_over_a": x, "Np": np.outer([0.97, 1.0, 1.03], Np),
            "Nc": np.outer([0.97, 1.0, 1.03], Nc)}, at


def test_pore_distributions_are_shifted_apart_with_table_II_legends():
    x = np.geomspace(0.1, 50, 60)
    fits = {"p_lo": 1.0, "p_hi": 5.0, "c_lo": 1.0, "c_hi": 30.0}
    summaries = [
        ("steep", *pore_summary(x**-2.0, 3 * x**-1.5, x, D_p=2.0, D_p_sem=0.012,
                                D_p_fit="power law", D_c=1.5, D_c_sem=0.0004,
                                D_c_fit="disks' D", **fits)),
        ("flat", *pore_summary(0.05 * x**-0.5, 0.3 * x**-1.0, x, D_p=np.nan, D_p_sem=np.nan,
                               D_p_fit="not a power law", D_c=1.02, D_c_sem=np.nan,
                               D_c_fit="power law", **fits))]
    fig = plots_pores.distributions_figure(summaries)
    for ax, key in zip(fig.axes[:2], ("Np", "Nc")):
        low, high = curve(ax, f"curve:steep:{key}"), curve(ax, f"curve:flat:{key}")
        gap = apart(low, high, steps=True)
        assert gap > 1 and gap >= plots.SHIFT_GAP
        assert ax.get_ylabel().endswith("(shifted)")
    ax_p, ax_c = fig.axes[:2]
    assert r"$D_p$ = 2.000(12)" in curve(ax_p, "curve:steep:Np").get_label()
    assert "no range (not a power law)" in curve(ax_p, "curve:flat:Np").get_label()
    assert not [ln for ln in ax_p.lines if ln.get_gid() == "fit-range:flat:Np"]
    assert r"$D_c$ = 1.5000(4), disks' D" in curve(ax_c, "curve:steep:Nc").get_label()
    assert curve(ax_c, "curve:flat:Nc").get_label().startswith(r"flat, $D_c$ = 1.02")
    plots.pyplot().close(fig)


# --- packing pictures and the erosion picture ---------------------------------------------

def scattered(n, r, seed):
    return np.random.default_rng(seed).random((n, 2)), np.full(n, r)


def test_packing_picture_draws_the_pore_disks_of_radius_a_and_more():
    pos, rad = scattered(300, 0.004, 0)
    rad[:10] = 0.002                                      # a = 0.002
    # 20000 ridge-pixel pores far below a and 50 of radius >= a: more pores than the 8000
    # that main drew at most, so main drew none
    tiny, _ = scattered(20000, 0.0, 1)
    big, _ = scattered(50, 0.0, 2)
    pores = (np.vstack([tiny, big]), np.concatenate([np.full(20000, 2e-4),
                                                     np.geomspace(0.002, 0.01, 50)]))
    fig, _ = plots.packing_figure(pos, rad, "zero", pores=pores)
    drawn = [c for c in fig.axes[0].collections if c.get_gid() == "pores"]
    assert len(drawn) == 1 and len(drawn[0].get_offsets()) == 50
    note = " ".join(t.get_text() for t in fig.texts)
    assert "50 pore disks of radius >= a" in note and "20000 smaller not drawn" in note
    # a window holds only its own pores
    fig2, _ = plots.packing_figure(pos, rad, "zero", pores=pores, window=(0.0, 0.0, 0.5))
    inside = plots._in_square(big, pores[1][20000:], (0.0, 0.0, 0.5)).sum()
    assert len([c for c in fig2.axes[0].collections
                if c.get_gid() == "pores"][0].get_offsets()) == inside
    plots.pyplot().close(fig)
    plots.pyplot().close(fig2)


def test_packing_picture_has_axes_and_a_whole_zoom_square_at_a_corner():
    pos, rad = scattered(plots.ZOOM_N, 0.001, 3)
    fig, zoom = plots.packing_figure(pos, rad, "zero", zoom=(0.95, 0.0, 0.05))
    whole, zoomed = fig.axes
    for ax in (whole, zoomed):                          # axes in box units, with ticks
        assert len(ax.get_xticks()) > 2 and "box units" in ax.get_xlabel()
    lo, hi = zoomed.get_xlim()
    assert (lo, hi) == pytest.approx((0.95, 1.0))
    [mark] = [p for p in whole.patches if p.get_gid() == "zoom-square"]
    # drawn over the frame and not clipped by it: its edges on the box edges stay visible
    assert not mark.get_clip_on() and mark.get_zorder() > whole.spines["right"].get_zorder()
    plots.pyplot().close(fig)


def test_a_gap_window_says_why_pore_space_lines_its_edges(tmp_path, monkeypatch):
    from fracpack import stages
    from fracpack.settings import DTSettings, GapSettings

    stages.pack_gap(GapSettings(ratio=20.0), tmp_path / "g.h5")
    stages.pack_dt(DTSettings(D=1.5, N=200, m=1, bc="zero", phi=0.5, seed=1), tmp_path / "d.h5")
    seen = {}
    draw = plots.plot_packing
    monkeypatch.setattr(plots, "plot_packing",
                        lambda *a, **kw: seen.update(kw) or draw(*a, **kw))
    stages.figure_packing(tmp_path / "g.h5", [tmp_path / "g.png"])
    assert "circles that cross its edges are not kept" in seen["note"]
    assert "keep inside" in seen["note"]
    stages.figure_packing(tmp_path / "d.h5", [tmp_path / "d.png"])
    assert seen["note"] is None
    assert (tmp_path / "g.png").stat().st_size > 1000


def test_erosion_picture_keys_what_it_shows_in_distinct_colours(tmp_path, monkeypatch):
    from matplotlib.colors import to_rgb

    img = np.zeros((30, 30), dtype=int)
    img[5:25, 5:25] = np.arange(1, 6).repeat(4)[None, :]     # steps 1..5, none later
    yx = np.argwhere(img == 5)
    figs = []
    monkeypatch.setattr(plots_pores, "save", lambda fig, paths: figs.append(fig))
    plots_pores.plot_erosion(img, [tmp_path / "e.png"], pores=(yx, np.full(len(yx), 5)))
    fig, = figs
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:6] == ["mass"] + [f"step {k}" for k in range(1, 6)]
    assert not any(lab.startswith("step >") for lab in labels)    # no later pixels here
    # the pore disks: dots at their centres, no circles over the colours
    assert not ax.collections and len(curve(ax, "pore-centres").get_xdata()) == len(yx)
    # consecutive steps far apart in colour (main's steps 3 and 4 were olive and green)
    rgb = [np.array(to_rgb(h.get_facecolor())) for h in ax.get_legend().legend_handles[1:6]]
    assert min(np.linalg.norm(a - b) for a, b in zip(rgb, rgb[1:])) > 0.7
    plots.pyplot().close(fig)
