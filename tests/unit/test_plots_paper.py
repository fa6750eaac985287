"""The paper figures' artists: panels, curves, error curves, fit borders, labels."""

import re

import numpy as np
import pytest
from matplotlib.colors import to_hex

from fracpack import plots_paper as pp
from fracpack.structure.curves import average_trials


@pytest.fixture(autouse=True)
def close_figures():
    yield
    pp.pyplot().close("all")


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


def is_red(colour) -> bool:
    """A shade of red: the red channel well above green and blue."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return r > 0.4 and r > 1.3 * max(g, b)


def dashes(line):
    """The dash pattern a line is drawn with (offset, on-off sequence or None for solid);
    get_linestyle() names every custom pattern "--"."""
    offset, seq = line._unscaled_dash_pattern
    return float(offset), None if seq is None else tuple(float(v) for v in seq)


def legend_texts(fig):
    """The entries of a structure figure's one legend (under its panels)."""
    [legend] = fig.legends
    return [t.get_text() for t in legend.get_texts()]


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
        assert len(errs) == 4 and all(is_red(l.get_color()) for l in errs)
        borders = [l for l in ax.get_lines() if str(l.get_gid()).startswith("fit-border:")]
        assert len(borders) == 8 and all(l.get_linestyle() == ":" for l in borders)
        assert "N$ = 10000" in curves[0].get_label() and "3 trials" in curves[0].get_label()
    assert fig.axes[0].get_xlabel() == "$qR$" and fig.axes[1].get_xlabel() == "$r/R$"
    assert fig.legends[0].get_title().get_text() == "not run: x: not run"


def test_error_curves_of_the_cases_can_be_told_apart():
    """Three solid-drawn protocols (DT, CP, trimmed DT) and a dashed one: each case's red
    error curve has its own (shade, dash pattern), none the fit borders' dots, its own
    legend entry naming the case, and is shifted with its curve (err/curve as in the data)."""
    cases = [("dt-1575", *case("dt")), ("dt-1575-trim", *case("dt", 2, 3, True)),
             ("cp-1575", *case("cp", seed=2)), ("dtcp-292", *case("dt+cp", seed=1))]
    fig = pp.structure_figure(cases)
    dotted = dashes(fig.axes[0].plot([], [], ls=":")[0])
    for ax, (key, ekey) in zip(fig.axes, (("S_smooth", "S_smooth_err"), ("M", "M_err"))):
        errs = {str(l.get_gid()).split(":")[1]: l for l in ax.get_lines()
                if str(l.get_gid()).startswith("err:")}
        curves = {str(l.get_gid()).split(":")[1]: l for l in ax.get_lines()
                  if str(l.get_gid()).startswith("curve:")}
        assert list(errs) == [c[0] for c in cases]
        styles = [(to_hex(l.get_color()), dashes(l)) for l in errs.values()]
        assert len(set(styles)) == len(cases), styles
        assert all(is_red(l.get_color()) and dashes(l) != dotted for l in errs.values())
        labels = legend_texts(fig)
        for cid, _, _ in cases:
            named = [t for t in labels if re.fullmatch(rf"error.*, {re.escape(cid)}( \(.*)?", t)]
            assert len(named) == 1, (cid, labels)
        for cid, data, _ in cases:
            e, c = errs[cid], curves[cid]
            x = e.get_xdata()[3]
            i, j = np.flatnonzero(c.get_xdata() == x)[0], np.flatnonzero(data["qR" if key[0]
                   == "S" else "rR"] == x)[0]
            assert e.get_ydata()[3] / c.get_ydata()[i] == pytest.approx(
                data[ekey][j] / data[key][j], rel=1e-9)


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
    assert all(len(c.get_edgecolor()) and (np.asarray(c.get_linewidths()) > 0).all()
               for c in ax.collections)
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


def luminance(rgba):
    r, g, b = np.asarray(rgba, dtype=float).reshape(-1, 4)[:, :3].T
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def test_methods_figure_draws_disk_borders_and_zooms_where_they_are_resolved():
    """Disks dark with light borders (on main: no edges); a packing of ZOOM_N disks or more
    gets a zoom below it, marked on the whole box, where each border is a visible line but
    thin beside its disk; the pores are drawn in a colour apart from the disks'."""
    from fracpack import plots

    rng = np.random.default_rng(3)
    n = plots.ZOOM_N
    pos, rad = rng.random((n, 2)), np.full(n, 0.001)
    pores = (rng.random((40, 2)), np.full(40, 0.002))
    small = rng.random((30, 2))
    panels = [("dt-1575 (DT)", pos, rad, "zero", pores),
              ("cp-1575 (CP)", small, np.full(30, 0.02), "periodic", None),
              ("gap-1575: not run", None, None, None, None)]
    fig = pp.methods_figure(panels)
    whole = fig.axes[0]

    def borders_light_on_dark(ax):
        [disks] = [c for c in ax.collections if c.get_gid() in ("disks", None)][:1]
        face, edge = disks.get_facecolor(), disks.get_edgecolor()
        assert edge.shape[0] >= 1 and (np.asarray(disks.get_linewidths()) > 0).all()
        assert (luminance(edge) - luminance(face) > 0.5).all()

    borders_light_on_dark(whole)
    borders_light_on_dark(fig.axes[1])
    assert len(fig.axes) == 6                       # the packings, and a row of zooms
    zoom = fig.axes[3]
    assert zoom.get_xlim()[1] - zoom.get_xlim()[0] == pytest.approx(plots.ZOOM_SIDE, rel=0.02)
    assert [p.get_gid() for p in whole.patches] == ["zoom-square"]
    assert not fig.axes[4].axison and not fig.axes[5].axison     # CP small; GAP not run
    borders_light_on_dark(zoom)
    # in the zoom a border is a visible line (>= 0.3 pt, a pixel at 200 dpi) yet at most a
    # tenth of the disk's diameter as drawn (axes width in points over the zoom's edge)
    [disks] = [c for c in zoom.collections if c.get_gid() == "disks"]
    box = zoom.get_position()
    w, h = fig.get_size_inches()
    diameter_pt = 2 * 0.001 * 72 * min(box.width * w, box.height * h) / plots.ZOOM_SIDE
    lw = np.asarray(disks.get_linewidths())
    assert (lw >= 0.3).all() and (lw <= diameter_pt / 10).all()
    [pore] = [c for c in whole.collections if c.get_gid() == "pores"]
    assert np.abs(pore.get_facecolor()[0, :3] - disks.get_facecolor()[0, :3]).max() > 0.3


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
    # each left title starts with its letter; the packing panel of a row run also names
    # its case there (one title, so letter and case cannot overlap)
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert [t.split(" ")[0] for t in titles] == [f"({c})" for c in "abcdef"]
    assert titles[0].startswith("(a) dt-d17") and not fig.axes[0].get_title(loc="center")
    # a row not run: one note, in its middle panel
    assert [t.get_text() for ax in fig.axes[3:] for t in ax.texts] == ["cp-d17-292: not run"]


def test_legend_names_only_what_is_drawn_and_empty_figures_say_not_run():
    data, attrs = case("gap", trials=1)
    data = dict(data, S_smooth_err=np.full_like(data["S_smooth"], np.nan),
                M_err=np.full_like(data["M"], np.nan))       # one packing: no error
    attrs.pop("fit_r")
    fig = pp.structure_figure([("gap-1575", data, attrs)])
    for ax, kind in zip(fig.axes, "SM"):
        assert not gids(ax, "err:")                       # one trial: no error curve
        assert bool(gids(ax, "fit-border:")) == (kind == "S")
    labels = legend_texts(fig)
    assert not any("error" in t for t in labels) and "fit range borders" in labels
    attrs.pop("fit_q")
    assert "fit range borders" not in legend_texts(pp.structure_figure([("g", data, attrs)]))
    three = pp.structure_figure([("dt-292", *case("dt"))])
    labels = legend_texts(three)
    assert labels.count("error after averaging over trials, dt-292") == 1      # once, not
    assert labels.count("fit range borders") == 1                             # per panel
    empty = pp.structure_figure([], missing=["dt-2500"])
    assert all(not ax.axison and [t.get_text() for t in ax.texts] == ["not run"]
               for ax in empty.axes)
    assert all(not ax.axison for ax in pp.pores_figure([], missing=["x"]).axes)


def drawn_boxes(fig, labels):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    return [t.get_window_extent(renderer) for t in labels
            if t.get_visible() and (not hasattr(t, "get_text") or t.get_text())]


def test_tick_labels_of_a_log_axis_under_a_decade_do_not_overlap():
    """N_p(r) for r >= a over less than a decade: matplotlib labels the minor ticks, as
    "1.25 x 10^0", in a row that overlapped; every visible label now stands apart."""
    for hi in (1.6, 2.4, 2.6, 2.75):              # spans whose labels overlapped on main
        r = np.geomspace(1.05, hi, 12)
        data = {"r_over_a": r, "Np": np.vstack([r**-3] * 2), "Nc": np.vstack([r**-3] * 2)}
        fig = pp.pores_figure([("cp-292", data, {"protocol": "cp"}),
                               ("cp-1575", data, {"protocol": "cp"})])
        ax = fig.axes[0]
        boxes = drawn_boxes(fig, ax.get_xticklabels() + ax.get_xticklabels(minor=True))
        frame = ax.get_window_extent()
        boxes = sorted((b for b in boxes if frame.x0 - 1 <= (b.x0 + b.x1) / 2 <= frame.x1 + 1),
                       key=lambda b: b.x0)           # the labels within the axis
        assert len(boxes) >= 3, hi                   # the axis is labelled at all
        assert all(a.x1 <= b.x0 for a, b in zip(boxes, boxes[1:])), (hi, [(b.x0, b.x1)
                                                                         for b in boxes])


def test_structure_and_pore_legends_cover_no_curve():
    """The legend goes under the panels (inside, at "best" or "lower left", it covered an
    error curve, or fig-pores' CP curve): its box is outside both axes, one entry per
    case, and the note of the cases not run is its title."""
    cases = [("dt-1575", *case("dt")), ("dt-1575-trim", *case("dt", 2, 3, True)),
             ("cp-1575", *case("cp", seed=2))]
    r = np.geomspace(0.5, 300, 40)
    data = {"r_over_a": r, "Np": np.vstack([1e4 * r**-1.5] * 2),
            "Nc": np.vstack([2e4 * r**-1.5] * 2)}
    summ = [(cid, data, {"protocol": p}) for cid, p in (("cp-1575", "cp"), ("dt-1575", "dt"))]
    for fig in (pp.structure_figure(cases, missing=["cp-1575-big"]),
                pp.pores_figure(summ, missing=["cp-1575-big"])):
        [box] = drawn_boxes(fig, fig.legends)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent())
            assert ax.get_legend() is None
        assert fig.legends[0].get_title().get_text() == "not run: cp-1575-big"
    assert [t.get_text().split(" ")[0] for t in fig.legends[0].get_texts()] == ["cp-1575",
                                                                                "dt-1575"]


def test_captions_say_what_is_drawn(tmp_path):
    """fig-A2 (GAP, one packing) draws no error curve: its caption said "red: the standard
    error", and "1 trials"; it names the styles of the protocols drawn, not all four."""
    from pathlib import Path

    from fracpack import stages_paper
    from fracpack.io.layouts import write_h5

    study = Path(__file__).resolve().parents[2] / "workflow/data/study"

    def curves_file(cid, protocol, trials, seed):
        data, attrs = case(protocol, trials, seed)
        path = tmp_path / cid / "curves.h5"
        path.parent.mkdir()
        write_h5(path, data, dict(attrs, R=0.05))
        return path

    gap = curves_file("gap-1575", "gap", 1, 0)
    stages_paper.paper_figure("A2", study, [tmp_path / "a2.png"], tmp_path / "a2.rst",
                              curves=[gap])
    text = (tmp_path / "a2.rst").read_text()
    assert "red:" not in text and "no error curve for gap-1575" in text
    assert "1 trial (" in text and "1 trials" not in text and "CP blue" not in text and "GAP black" in text
    files = [curves_file("dt-292", "dt", 3, 1), curves_file("cp-292", "cp", 1, 2)]
    stages_paper.paper_figure("DT_CP_300", study, [tmp_path / "s.png"], tmp_path / "s.rst",
                              curves=files)
    text = (tmp_path / "s.rst").read_text()
    assert "red: the standard error" in text and "no error curve for cp-292" in text
    assert "DT black" in text and "CP blue" in text and "orange" not in text
    # the pore figures name each case's raster and a/eps (a * P, the pixels per a)
    r = np.geomspace(0.5, 30, 20)
    summary = tmp_path / "dt-1575" / "pores-summary.h5"
    summary.parent.mkdir()
    write_h5(summary, {"r_over_a": r, "Np": np.vstack([r**-2] * 2), "Nc": np.vstack([r**-2] * 2)},
             {"phi": 0.98, "protocol": "dt", "bc": "zero", "N": 125000, "trials": 2,
              "pixels": 8192, "a": 1.34e-4})
    stages_paper.paper_figure("pores", study, [tmp_path / "p.png"], tmp_path / "p.rst",
                              summaries=[summary])
    text = (tmp_path / "p.rst").read_text()
    assert "dt-1575 P = 8192, a/eps = 1.1" in text and "P = 16384" in text
    assert "holes" not in text                      # no GAP drawn: no note on its holes
    # with GAP drawn, the caption says that its long N_p(r) tail is the window's edge holes
    gap_summary = tmp_path / "gap-1575" / "pores-summary.h5"      # beside its packing
    write_h5(gap_summary, {"r_over_a": r, "Np": np.vstack([r**-1] * 2),
                           "Nc": np.vstack([r**-2] * 2)},
             {"phi": 0.946, "protocol": "gap", "bc": "zero", "N": 64374, "trials": 1,
              "pixels": 16384, "a": 1.59e-4})
    stages_paper.paper_figure("pores", study, [tmp_path / "p.png"], tmp_path / "p.rst",
                              summaries=[summary, gap_summary])
    text = (tmp_path / "p.rst").read_text()
    assert "gap-1575: the window keeps the circles wholly inside it" in text
    assert "dt-1575: the window" not in text and "dt-1575, gap-1575: the window" not in text


def test_a_structure_caption_says_when_the_shift_cannot_separate(tmp_path):
    """Reduced-N CP beside DT at the study's N: M(r) counts disks, so the curves cross
    although shifted by 10; the caption says so (and not when the N agree)."""
    from pathlib import Path

    from fracpack import stages_paper
    from fracpack.io.layouts import write_h5

    study = Path(__file__).resolve().parents[2] / "workflow/data/study"
    files = []
    for cid, protocol, N in (("dt-292", "dt", 125000.0), ("cp-292", "cp", 2000.0)):
        data, attrs = case(protocol, 2, len(files), N=N)
        files.append(tmp_path / cid / "curves.h5")
        files[-1].parent.mkdir()
        write_h5(files[-1], data, dict(attrs, R=0.05))
    stages_paper.paper_figure("DT_CP_300", study, [tmp_path / "s.png"], tmp_path / "s.rst",
                              curves=files)
    assert "N differ (2000 to 125000" in (tmp_path / "s.rst").read_text()
    stages_paper.paper_figure("DT_CP_300", study, [tmp_path / "t.png"], tmp_path / "t.rst",
                              curves=files[:1])
    assert "N differ" not in (tmp_path / "t.rst").read_text()
