"""The figures of the pore analysis, from case summaries and a distance map.

Reads what :mod:`fracpack.pores` wrote (``pores-summary.h5`` per case);
computes no physics. Radii are in box units, plotted against r/a (a the
smallest disk radius). Table II is :func:`fracpack.tables.write_pore_table`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import (draw_fit, fit_legend, log_band, pyplot, save, separating_shifts,
                    shift_label, shifted, styled)
from .stats import trial_mean


#: per panel: the distribution, its exponent, the fit range's attributes, the exponent in TeX
_PANELS = (("Np", "D_p", "p_lo", "p_hi", "D_p"), ("Nc", "D_c", "c_lo", "c_hi", "D_c"))


def exponent_label(at, name, tex) -> str:
    """The legend text of a case's D_p or D_c: Table II's value(error), "no range" and why,
    or the value marked as the disks' own D (the ``<name>_fit`` status)."""
    from .pores import FIT_CURVED, FIT_DISKS, FIT_SHORT
    from .tables import NO_RANGE, value_error

    D, status = float(at.get(name, np.nan)), at.get(name + "_fit")
    if not np.isfinite(D):
        why = {FIT_SHORT: "range too short", FIT_CURVED: "not a power law"}.get(status)
        return rf"${tex}$: {NO_RANGE}" + (f" ({why})" if why else "")
    text = rf"${tex}$ = {value_error(D, at.get(name + '_sem', np.nan))}"
    return text + (f", {FIT_DISKS}" if status == FIT_DISKS else "")


def distributions_figure(summaries):
    """The figure of :func:`plot_distributions`, not yet saved (axes ``fig.axes[:2]``).

    Each case's curves have the gids ``curve:<case>:Np`` and ``curve:<case>:Nc``;
    fit ranges and power laws those of :func:`fracpack.plots.draw_fit`
    (gid ``<case>:Np``, ``<case>:Nc``). In each panel case k is drawn times
    10**n_k, the n_k of :func:`fracpack.plots.separating_shifts` (staircases).
    """
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.8))
    colours = pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (key, name, lo_key, hi_key, tex) in zip(axes, _PANELS):
        drawn = []
        for cid, data, at in summaries:
            mean, sem = trial_mean(data[key])
            ok = mean > 0
            lo, hi = log_band(mean, sem)
            drawn.append((data["r_over_a"][ok], mean[ok], lo[ok], hi[ok],
                          np.isfinite(sem[ok])))            # no band for one trial
        exps = separating_shifts([(x, lo, hi) for x, _, lo, hi, _ in drawn], steps=True)
        for k, ((cid, _, at), (x, y, lo, hi, band), n) in enumerate(zip(summaries, drawn,
                                                                        exps)):
            f, c = 10.0**n, colours[k % len(colours)]
            line, = ax.loglog(x, f * y, drawstyle="steps-post", lw=1.1, color=c)
            line.set_gid(f"curve:{cid}:{key}")
            ax.fill_between(x[band], f * lo[band], f * hi[band], color=c, alpha=0.25, lw=0,
                            step="post")
            # the fit range, where the fit had one (a NaN exponent: no range)
            D = float(at.get(name, np.nan))
            f_lo, f_hi = at.get(lo_key), at.get(hi_key)
            if np.isfinite(D) and f_lo and f_hi and np.isfinite(f_hi):
                draw_fit(ax, x, f * y, float(f_lo), float(f_hi), c, slope=-D,
                         gid=f"{cid}:{key}", drawstyle="steps-post")
            line.set_label(f"{cid}, {exponent_label(at, name, tex)}{shift_label(n)}")
        ylabel = r"$N_p(r)$" if key == "Np" else r"$N(r) + N_p(r)$"
        ax.set(xlabel="$r/a$", ylabel=shifted(ylabel, exps),
               title="pore-size distribution" if key == "Np" else "disks and pores together")
        fit_legend(ax)
        # under the panel: shifted staircases leave no corner free of curves
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=6.5)
        ax.grid(True, which="major", alpha=0.2)
    fig.tight_layout()
    fig.text(0.5, -0.02, "Pore radii are whole pixels (the erosion step), so the distributions "
             "are staircases; bands: standard error of the trial mean; exponents: Table II's "
             "(no range: the fit range is too short, or the curve is no power law over it).",
             ha="center", fontsize=7)
    return fig


@styled
def plot_distributions(summaries, out_paths) -> list[Path]:
    """N_p(r) and N(r) + N_p(r) against r/a, the cases shifted apart (see
    :func:`distributions_figure`).

    Each curve's fit range is a thick segment on the curve with the power law
    of the case's exponent (D_p, D_c: the trial mean) dashed over it; no range
    where the exponent is NaN ("no range" and why in the legend).

    Parameters
    ----------
    summaries : list of (case_id, datasets, attrs)
        From ``pores-summary.h5``: ``r_over_a``, ``Np``, ``Nc`` (trials x points);
        the fit ranges (``p_lo``, ... in units of a) and exponents ``D_p``, ``D_c``.
    out_paths : list of paths (e.g. .png and .pdf)
    """
    return save(distributions_figure(summaries), out_paths)


#: the colours of erosion steps 1-6 (the study's fig-algor: red, green, blue, cyan, magenta,
#: orange), of the mass and of the pixels removed later
EROSION_COLOURS = ("red", "green", "blue", "cyan", "magenta", "orange")
MASS_COLOUR, LATER_COLOUR = "#404040", "#d0d0d0"


def erosion_classes(dt_window, steps: int):
    """The picture's classes of a distance-map window: 0 mass, 1..steps, steps + 1 later.

    Returns
    -------
    img : ndarray of int, shape (H, W)
    present : ndarray of bool, shape (steps + 2,)
        Which classes the window holds (only these get a legend key).
    """
    img = np.minimum(np.asarray(dt_window, dtype=np.int64), steps + 1)
    return img, np.bincount(img.ravel(), minlength=steps + 2) > 0


def erosion_figure(dt_window, *, steps: int = len(EROSION_COLOURS), eps=None, pores=None,
                   title=None, origin=(0, 0)):
    """The figure of :func:`plot_erosion`, not yet saved (the map has the gid
    ``erosion-map``, the pore centres ``pore-centres``); parameters as there."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    colours = list(EROSION_COLOURS[:steps])
    cmap = ListedColormap([MASS_COLOUR] + colours + [LATER_COLOUR])
    img, present = erosion_classes(dt_window, len(colours))
    fig, ax = pyplot().subplots(figsize=(6.5, 5.6))
    h, w = img.shape
    unit = 1.0 if eps is None else float(eps)
    y0, x0 = origin[0] * unit, origin[1] * unit
    im = ax.imshow(img, cmap=cmap, vmin=-0.5, vmax=len(colours) + 1.5, origin="lower",
                   interpolation="nearest", extent=(x0, x0 + w * unit, y0, y0 + h * unit))
    im.set_gid("erosion-map")
    keys = ([Patch(color=MASS_COLOUR, label="mass")]
            + [Patch(color=c, label=f"step {i + 1}") for i, c in enumerate(colours)]
            + [Patch(color=LATER_COLOUR, label=f"step > {len(colours)}")])
    handles = [k for k, here in zip(keys, present) if here]
    if pores is not None:
        yx, n = np.asarray(pores[0], dtype=np.float64).reshape(-1, 2), np.asarray(pores[1])
        dots, = ax.plot((yx[:, 1] + 0.5) * unit + x0, (yx[:, 0] + 0.5) * unit + y0, ls="none",
                        marker="o", ms=1.6, mfc="k", mec="none")
        dots.set_gid("pore-centres")
        handles.append(Line2D([], [], ls="none", marker="o", ms=3, mfc="k", mec="none",
                              label=f"pore-disk centres ({len(n)});\nradius = the centre's "
                                    "step"))
    ax.set_xlim(x0, x0 + w * unit)
    ax.set_ylim(y0, y0 + h * unit)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set(title=title or "erosion: pixels removed at each step",
           xlabel="$x$ (box units)" if eps else "$x$ (pixels)",
           ylabel="$y$ (box units)" if eps else "$y$ (pixels)")
    fig.tight_layout()
    return fig


@styled
def plot_erosion(dt_window, out_paths, steps: int = len(EROSION_COLOURS), eps=None, *,
                 pores=None, title=None, origin=(0, 0)) -> list[Path]:
    """The erosion picture: pixels removed at steps 1..``steps`` in colours, pore centres.

    The legend keys only the classes the window holds.

    Parameters
    ----------
    dt_window : ndarray, shape (H, W)
        A window of the distance map (= the step at which each pixel goes;
        0 on mass), e.g. :attr:`fracpack.pores.ErosionWindow.map`.
    out_paths : list of paths
    steps : int
        Steps shown in colour (at most ``len(EROSION_COLOURS)``); later ones light grey.
    eps : float, optional
        Pixel edge in box units, for the axis labels.
    pores : (yx (K, 2), radii (K,)), optional
        Pore disks found in the window, in window pixel indices and pixels
        (:class:`fracpack.pores.ErosionWindow`'s ``pore_yx``, ``pore_steps``),
        marked by a dot at their centre pixel: a pore disk's radius is the
        step of its centre, the colour there, so circles would only hide the
        colours.
    title : str, optional
        Default: what the picture shows.
    origin : (int, int)
        (iy, ix) of the window's first pixel in the whole map, for the axes.
    """
    return save(erosion_figure(dt_window, steps=steps, eps=eps, pores=pores, title=title,
                               origin=origin), out_paths)
