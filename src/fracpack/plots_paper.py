"""The study's figures, one file each (arXiv:2504.10095), in fracpack's one figure style.

Built on :mod:`fracpack.plots` (:func:`~fracpack.plots.styled`,
:func:`~fracpack.plots.save`, :func:`~fracpack.plots.shift_label`, ...); computes no
physics: it draws case curves files, pore summaries and packings. Each ``*_figure``
returns the figure unsaved (tests look at its artists); artists carry gids
``curve:<case>:<panel>``, ``err:<case>:<panel>`` and ``fit-border:<case>:<panel>``.

The study's composition
-----------------------
* Structure figures (A2, DT_CP_300, DT_CP_1500, DT_CP_2500): (a) smoothed S(q) against qR,
  (b) M(r) against r/R; DT solid black, CP solid blue, DT+CP dashed orange, the
  boundary-trimmed DT solid green (:func:`study_style`); curve k multiplied by 10^k;
  the fit range's borders as vertical dotted lines; the standard error of the trial mean
  (the error after averaging over trials) in red, shifted with its curve, each case's in
  its own shade and dash pattern (:func:`error_style`), named in the legend.
* Supplementary figures (S1, S2): a row per case (DT, CP, CP), columns packing, S(q), M(r).
* Pore figures (pores, pores_comp): (a) the cumulative N_p(r) for r >= a, (b) N(r) + N_p(r);
  CP red, DT black, GAP blue; shifted by 10.
A study case that was not run is named on the figure ("not run: ...") and in its caption.
"""

from __future__ import annotations

import numpy as np

from .plots import (DISK_FACE, PACKING_KEY, ZOOM_N, _draw_disks, disk_collection, draw_zoom,
                    packing_zoom, periodic_images, plateau_end, pyplot, save, shift_label,
                    styled)
from .plots_pores import EROSION_COLOURS
from .plots_pores import erosion_figure as pores_erosion_figure
from .stats import trial_mean
from .structure.curves import defined_q

#: (colour, line style) per protocol label key, as the study draws them
STUDY_STYLES = {"DT": ("black", "-"), "CP": ("tab:blue", "-"), "DT+CP": ("tab:orange", "--"),
                "DT, trimmed": ("tab:green", "-"), "GAP": ("black", "-")}
#: colours of the pore figures, per protocol (the study's fig-pores)
PORE_COLOURS = {"CP": "tab:red", "DT": "black", "GAP": "tab:blue", "DT+CP": "tab:orange"}
#: the error curves are red (the study's colour); case k of a panel gets a shade of red and
#: a dash pattern of its own (never the fit borders' dots), so that the error curves of
#: several cases stay apart: ERROR_SHADES[k], ERROR_DASHES[k]
ERROR_SHADES = ("red", "darkred", "lightcoral", "firebrick", "tomato")
ERROR_DASHES = ("-", (0, (5, 2)), (0, (6, 2, 1, 2)), (0, (1.5, 1.5)), (0, (8, 2, 1, 2, 1, 2)))
SHIFT = 10.0


def error_style(k: int) -> tuple:
    """(colour, dash pattern) of case k's error curve in a panel (cycling past five)."""
    return ERROR_SHADES[k % len(ERROR_SHADES)], ERROR_DASHES[k % len(ERROR_DASHES)]


def protocol_of(attrs) -> str:
    """The protocol key of a file's attributes: "DT", "CP", "DT+CP", "GAP", "DT, trimmed"."""
    from .tables import protocol_label

    label = protocol_label(attrs)
    if "trimmed" in label:
        return "DT, trimmed"
    return label.split(",")[0]


def study_style(attrs) -> tuple[str, str]:
    """(colour, line style) of a case in the study's structure figures."""
    return STUDY_STYLES.get(protocol_of(attrs), ("0.4", "-"))


def style_key(attrs_list) -> str:
    """The words of the drawn protocols' styles, for a caption: "DT black, CP blue"."""
    words = []
    for key in dict.fromkeys(protocol_of(a) for a in attrs_list):
        colour, ls = STUDY_STYLES.get(key, ("0.4", "-"))
        name = "trimmed DT" if key == "DT, trimmed" else key
        words.append(f"{name} {'dashed ' if ls == '--' else ''}{colour.removeprefix('tab:')}")
    return ", ".join(words)


def sequence_colours(n: int) -> list:
    """``n`` colours of a sequential map (one per size ratio in fig-pores_comp)."""
    cmap = pyplot().get_cmap("viridis")
    return [cmap(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def case_label(cid, attrs) -> str:
    """The legend text of a case: id, protocol, N, R/a and trials (what fracpack ran)."""
    parts = [f"{cid} ({protocol_of(attrs)}"]
    if "N" in attrs:
        parts.append(f"$N$ = {float(attrs['N']):.0f}")
    if "ratio" in attrs:
        parts.append(f"$R/a$ = {float(attrs['ratio']):.4g}")
    if "trials" in attrs:
        t = int(attrs["trials"])
        parts.append(f"{t} trial" + ("s" if t != 1 else ""))
    return ", ".join(parts) + ")"


def _shifted_by_ten(label: str, n: int) -> str:
    """An axis label of ``n`` curves, with " (shifted by 10)" when there are several."""
    return label + (" (shifted by 10)" if n > 1 else "")


def _structure_panel(ax, k, cid, data, attrs, kind):
    """One case's curve, its red error curve and its dotted fit borders, shifted by 10^k."""
    colour, ls = study_style(attrs)
    f = SHIFT**k
    if kind == "S":
        x, y, e, fit = data["qR"], data["S_smooth"], data.get("S_smooth_err"), attrs.get("fit_q")
        ok = np.isfinite(y) & (y > 0) & defined_q(data)
    else:
        start = plateau_end(data["M"])
        x, y, e, fit = (data["rR"][start:], data["M"][start:],
                        None if data.get("M_err") is None else data["M_err"][start:],
                        attrs.get("fit_r"))
        ok = np.isfinite(y) & (y > 0)
    line, = ax.loglog(x[ok], f * y[ok], color=colour, ls=ls, lw=1.1,
                      label=case_label(cid, attrs) + shift_label(k, SHIFT))
    line.set_gid(f"curve:{cid}:{kind}")
    good = ok & np.isfinite(e) & (e > 0) if e is not None else np.zeros(0, dtype=bool)
    if good.any():       # one packing (GAP, one trial) has no error to draw
        ec, dash = error_style(k)
        err, = ax.loglog(x[good], f * e[good], color=ec, lw=0.9, ls=dash,
                         label=f"error after averaging over trials, {cid}"
                               + shift_label(k, SHIFT))
        err.set_gid(f"err:{cid}:{kind}")
    if fit is not None:
        for b in np.ravel(fit)[:2]:
            v = ax.axvline(float(b), color=colour, ls=":", lw=0.9)
            v.set_gid(f"fit-border:{cid}:{kind}")
    return line


def legible_log_ticks(ax) -> None:
    """Tick labels of a log axis spanning less than a decade as plain numbers ("1.5", not
    "1.5 x 10^0", whose row overlaps): matplotlib labels the minor ticks of such an axis."""
    from matplotlib.ticker import FuncFormatter

    plain = FuncFormatter(lambda v, _: f"{v:.3g}")
    for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        lo, hi = sorted(lim)
        if axis.get_scale() == "log" and lo > 0 and np.log10(hi / lo) < 1:
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(plain)


def _finish(fig, title, missing=(), legend_axes=()):
    """The study figures' common end: the title, a note of the cases not run, the layout;
    with ``legend_axes``, one legend of their entries (by label, in order) under the
    panels, the note of the cases not run as its title (the structure and pore figures:
    inside a panel, a legend covered curves)."""
    for ax in fig.axes:
        legible_log_ticks(ax)
    if title:
        fig.suptitle(title)
    note = "not run: " + "; ".join(missing) if missing else None
    fig.tight_layout()
    entries = {}
    for ax in legend_axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            entries.setdefault(label, handle)
    if entries:
        # under the panels, across the figure: with a curve (and an error curve) per case
        # running across a panel, a legend inside covers some of them wherever it goes
        leg = fig.legend(list(entries.values()), list(entries), loc="upper center",
                         bbox_to_anchor=(0.5, 0.0), ncol=3, fontsize=6, title=note,
                         title_fontsize=7)
        if note:
            leg.get_title().set_color("tab:red")
    elif note:
        fig.text(0.5, -0.02, note, ha="center", fontsize=7, color="tab:red")
    return fig


def structure_figure(cases, *, missing=(), title=None):
    """(a) S_smooth(q) against qR and (b) M(r) against r/R of the cases (study style).

    Parameters
    ----------
    cases : list of (case id, data, attrs)
        Case curves files (``qR``, ``S_smooth``, ``S_smooth_err``, ``rR``, ``M``, ``M_err``;
        attributes ``fit_q``, ``fit_r``, protocol, N, ratio, trials).
    missing : sequence of str
        The figure's study cases that were not run (written under the panels, over the
        figure's one legend).
    """
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for k, (cid, data, attrs) in enumerate(cases):
        _structure_panel(axes[0], k, cid, data, attrs, "S")
        _structure_panel(axes[1], k, cid, data, attrs, "M")
    axes[0].set(xlabel="$qR$", ylabel=_shifted_by_ten(r"$S_{\rm s}(q)$", len(cases)),
                title="(a)")
    axes[1].set(xlabel="$r/R$", ylabel=_shifted_by_ten("$M(r)$", len(cases)), title="(b)")
    for ax in axes:
        if not cases:
            _none_drawn(ax)
            continue
        # a legend entry for the fit borders only where some are drawn; each error curve
        # has its own (one trial, GAP's one packing: no error curve)
        if _drawn(ax, "fit-border:"):
            ax.plot([], [], color="0.3", ls=":", lw=0.9, label="fit range borders")
        ax.grid(True, which="major", alpha=0.2)
    return _finish(fig, title, missing, legend_axes=axes if cases else ())


def _drawn(ax, prefix: str) -> bool:
    """Whether ``ax`` holds an artist whose gid starts with ``prefix``."""
    return any(str(a.get_gid()).startswith(prefix) for a in ax.get_children())


def _none_drawn(ax) -> None:
    """A panel none of whose cases was run: no empty axes, the words "not run"."""
    ax.set_axis_off()
    ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes,
            color="tab:red")


def supplement_figure(rows, *, title=None):
    """Rows of (case id, curves (data, attrs) or None, packing (positions, radii, bc) or
    None); columns: the packing (trial 0), S(q), M(r). A row without curves: "not run"."""
    plt = pyplot()
    n = max(len(rows), 1)
    fig, axes = plt.subplots(n, 3, figsize=(12, 3.6 * n), squeeze=False)
    for k, ax in enumerate(axes.flat):       # panels (a), (b), ... row by row, as the study
        ax.set_title(f"({chr(ord('a') + k)})", fontsize=8, loc="left")
    for row, ((cid, curves, packing), (ap, aS, aM)) in enumerate(zip(rows, axes)):
        if packing is not None:
            pos, rad, bc = packing
            pos, rad = (periodic_images(pos, rad) if bc == "periodic"
                        else (np.asarray(pos), np.asarray(rad)))
            _draw_disks(ap, pos, rad, (0.0, 0.0, 1.0), None)
        else:
            ap.set_axis_off()
        if curves is None:       # one note for the row, in its middle panel
            for ax in (ap, aS, aM):
                ax.set_axis_off()
            aS.text(0.5, 0.5, f"{cid}: not run", ha="center", va="center",
                    transform=aS.transAxes, color="tab:red")
            continue
        data, attrs = curves
        # the case in the packing panel's own title, its letter in front: a centred title
        # beside the left-hand letter ran into it where the label is long
        ap.set_title(f"({chr(ord('a') + 3 * row)}) {case_label(cid, attrs)}", fontsize=7,
                     loc="left")
        for ax, kind in ((aS, "S"), (aM, "M")):
            _structure_panel(ax, 0, cid, data, attrs, kind)
            ax.grid(True, which="major", alpha=0.2)
        aS.set(xlabel="$qR$", ylabel=r"$S_{\rm s}(q)$")
        aM.set(xlabel="$r/R$", ylabel="$M(r)$")
    return _finish(fig, title)


def pores_figure(summaries, *, colours=None, missing=(), title=None):
    """(a) the cumulative N_p(r) for r >= a, (b) N(r) + N_p(r), against r/a, case k
    multiplied by 10^k; colour by protocol (:data:`PORE_COLOURS`) or ``colours`` (a list)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for k, (cid, data, attrs) in enumerate(summaries):
        c = colours[k] if colours else PORE_COLOURS.get(protocol_of(attrs), "0.4")
        x = np.asarray(data["r_over_a"], dtype=np.float64)
        for ax, key in zip(axes, ("Np", "Nc")):
            mean, _ = trial_mean(np.atleast_2d(data[key]))
            ok = (x >= 1.0) & (mean > 0)
            line, = ax.loglog(x[ok], SHIFT**k * mean[ok], drawstyle="steps-post", color=c,
                              lw=1.1, label=case_label(cid, attrs) + shift_label(k, SHIFT))
            line.set_gid(f"curve:{cid}:{key}")
    axes[0].set(xlabel="$r/a$", ylabel=_shifted_by_ten(r"$N_p(r)$, $r \geq a$", len(summaries)),
                title="(a)")
    axes[1].set(xlabel="$r/a$", ylabel=_shifted_by_ten(r"$N(r) + N_p(r)$", len(summaries)),
                title="(b)")
    for ax in axes:
        if not summaries:
            _none_drawn(ax)
            continue
        ax.grid(True, which="major", alpha=0.2)
    return _finish(fig, title, missing, legend_axes=axes if summaries else ())


def methods_figure(panels, *, title=None):
    """Packings side by side: panels of (label, positions, radii, bc, pores or None) or
    (label, None, ...) for one not run; disks dark with light borders on the pore space,
    pore disks of radius >= a purple (:func:`fracpack.plots._draw_disks`). Where a packing
    has at least :data:`~fracpack.plots.ZOOM_N` disks, a second row zooms into the square
    where its pores are densest (:func:`~fracpack.plots.packing_zoom`; marked red above),
    where the borders of the disks can be told apart."""
    plt = pyplot()
    n = max(len(panels), 1)
    zoomed = any(p[1] is not None and len(p[2]) >= ZOOM_N for p in panels)
    rows = 2 if zoomed else 1
    fig, axes = plt.subplots(rows, n, figsize=(4.2 * n, 4.4 * rows), squeeze=False)
    notes = []
    for k, (label, pos, rad, bc, pores) in enumerate(panels):
        letter = chr(ord("a") + k)
        ax, az = axes[0, k], (axes[1, k] if zoomed else None)
        ax.set_title(f"({letter}) {label}", fontsize=7)
        if pos is None:
            ax.set_axis_off()
            ax.text(0.5, 0.5, "not run", ha="center", va="center", color="tab:red",
                    transform=ax.transAxes)
            if az is not None:
                az.set_axis_off()
            continue
        pos, rad = np.asarray(pos, dtype=np.float64), np.asarray(rad, dtype=np.float64)
        if pores is not None:
            pores = (np.asarray(pores[0], dtype=np.float64).reshape(-1, 2),
                     np.asarray(pores[1], dtype=np.float64))
        n_disks = rad.size
        zoom = packing_zoom(pos, bc, pores) if az is not None and n_disks >= ZOOM_N else None
        if bc == "periodic":
            pos, rad = periodic_images(pos, rad)
            if pores is not None:
                pores = periodic_images(*pores)
        note = _draw_disks(ax, pos, rad, (0.0, 0.0, 1.0), pores)
        if note:
            notes.append(f"({letter}) whole box: {note}")
        if zoom is None:
            if az is not None:
                az.set_axis_off()
                az.text(0.5, 0.5, f"no zoom: {n_disks} disks,\ntheir borders resolved above",
                        ha="center", va="center", transform=az.transAxes, fontsize=7)
            continue
        note = draw_zoom(ax, az, pos, rad, zoom, pores)
        az.set_title(f"({letter}) zoom: the {zoom[2]:.2g} x {zoom[2]:.2g} square marked red "
                     "above,\nwhere the pore disks are densest", fontsize=7)
        if note:
            notes.append(f"({letter}) zoom: {note}")
    if title:
        fig.suptitle(title)
    lines = [PACKING_KEY + (" Purple: pore disks of radius >= a." if notes else "")] + notes
    fig.text(0.5, 0.005, "\n".join(lines), ha="center", va="bottom", fontsize=7)
    # the note's lines of 7 pt take about 0.14 inch each
    fig.tight_layout(rect=(0, (0.08 + 0.14 * len(lines)) / fig.get_figheight(), 1, 0.98),
                     h_pad=2.0)
    return fig


def trim_figure(positions, radii, trim: float, *, title=None):
    """The boundary-trimmed construction: the disks whose centres lie outside the centred
    square of edge ``trim`` in red, the others dark, the square outlined."""
    from matplotlib.patches import Rectangle

    pos, rad = np.asarray(positions, dtype=np.float64), np.asarray(radii, dtype=np.float64)
    lo, hi = 0.5 - trim / 2, 0.5 + trim / 2
    kept = np.all((pos >= lo) & (pos < hi), axis=1)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 5.6))
    for sel, colour, gid in ((kept, DISK_FACE, "kept"), (~kept, "tab:red", "removed")):
        disk_collection(ax, pos[sel], rad[sel], 1.0, facecolor=colour).set_gid(f"disks:{gid}")
    sq = Rectangle((lo, lo), trim, trim, fill=False, edgecolor="tab:blue", lw=1.2)
    sq.set_gid("inner-square")
    ax.add_patch(sq)
    ax.set(xlim=(0, 1), ylim=(0, 1), aspect="equal", xticks=[], yticks=[])
    ax.set_title(title or f"boundary trimming: {int((~kept).sum())} disks removed (red), "
                          f"inner square of edge {trim:g}", fontsize=8)
    fig.tight_layout()
    return fig, int(kept.sum())


def erosion_figure(dt_window, *, eps=1.0, origin=(0, 0), title=None):
    """The erosion illustrated: the mass increments of steps 1-6 in the study's colours
    (:data:`EROSION_COLOURS`), the mass dark, later steps light grey
    (:func:`fracpack.plots_pores.erosion_figure` without pores)."""
    return pores_erosion_figure(dt_window, eps=eps, origin=origin,
                                title=title or "erosion: the mass added at each step")


@styled
def draw(maker, paths, *args, **kwargs):
    """Make a figure with ``maker`` (one of the ``*_figure`` functions) in fracpack's style
    and save it to ``paths``; a maker returning (fig, extra) gives extra back."""
    out = maker(*args, **kwargs)
    fig, extra = out if isinstance(out, tuple) else (out, None)
    save(fig, paths)
    return extra
