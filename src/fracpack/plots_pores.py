"""The figures of the pore analysis, from case summaries and a distance map.

Reads what :mod:`fracpack.pores` wrote (``pores-summary.h5`` per case);
computes no physics. Radii are in box units, plotted against r/a (a the
smallest disk radius). Table II is :func:`fracpack.tables.write_pore_table`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import draw_fit, fit_legend, log_band, pyplot, save, shift_label, styled
from .stats import trial_mean


#: legend keys of the two panels' exponents
_EXPONENT = {"Np": ("D_p", "p_lo", "p_hi", "D_p"), "Nc": ("D_c", "c_lo", "c_hi", "D_c")}


def distributions_figure(summaries):
    """The figure of :func:`plot_distributions`, not yet saved (axes ``fig.axes[:2]``).

    Each case's curves have the gids ``curve:<case>:Np`` and ``curve:<case>:Nc``;
    fit ranges and power laws those of :func:`fracpack.plots.draw_fit`
    (gid ``<case>:Np``, ``<case>:Nc``).
    """
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.8))
    for k, (cid, data, at) in enumerate(summaries):
        x = data["r_over_a"]
        for ax, key in zip(axes, ("Np", "Nc")):
            mean, sem = trial_mean(data[key] * 10.0**k)
            ok = mean > 0
            line, = ax.loglog(x[ok], mean[ok], drawstyle="steps-post", lw=1.1)
            line.set_gid(f"curve:{cid}:{key}")
            lo, hi = log_band(mean, sem)
            band = ok & np.isfinite(sem)          # no band for one trial
            ax.fill_between(x[band], lo[band], hi[band], color=line.get_color(), alpha=0.25,
                            lw=0, step="post")
            # the fit range, where the fit had one (a NaN exponent: no range)
            name, lo_key, hi_key, tex = _EXPONENT[key]
            D = float(at.get(name, np.nan))
            f_lo, f_hi = at.get(lo_key), at.get(hi_key)
            label = cid
            if np.isfinite(D) and f_lo and f_hi and np.isfinite(f_hi):
                draw_fit(ax, x[ok], mean[ok], float(f_lo), float(f_hi), line.get_color(),
                         slope=-D, gid=f"{cid}:{key}", drawstyle="steps-post")
                label += rf", ${tex}$ = {D:.3f}"
            else:
                label += rf", ${tex}$: no range"
            line.set_label(label + shift_label(k))
    axes[0].set(xlabel="$r/a$", ylabel=r"$N_p(r)$ (shifted)", title="pore-size distribution")
    axes[1].set(xlabel="$r/a$", ylabel=r"$N(r) + N_p(r)$ (shifted)",
                title="disks and pores together")
    for ax in axes:
        fit_legend(ax)
        ax.legend(loc="lower left")
        ax.grid(True, which="major", alpha=0.2)
    fig.text(0.5, -0.01, "Pore radii are whole pixels (the erosion step), so the distributions "
             "are staircases; bands: standard error of the trial mean.", ha="center",
             fontsize=7)
    fig.tight_layout()
    return fig


@styled
def plot_distributions(summaries, out_paths) -> list[Path]:
    """N_p(r) and N(r) + N_p(r) against r/a, case k shifted up by 10**k.

    Each curve's fit range is a thick segment on the curve with the power law
    of the case's exponent (D_p, D_c: the trial mean) dashed over it; no range
    where the exponent is NaN ("no range" in the legend).

    Parameters
    ----------
    summaries : list of (case_id, datasets, attrs)
        From ``pores-summary.h5``: ``r_over_a``, ``Np``, ``Nc`` (trials x points);
        the fit ranges (``p_lo``, ... in units of a) and exponents ``D_p``, ``D_c``.
    out_paths : list of paths (e.g. .png and .pdf)
    """
    return save(distributions_figure(summaries), out_paths)


@styled
def plot_erosion(dt_window, out_paths, steps: int = 6, eps=None, *, pores=None,
                 title=None, origin=(0, 0)) -> list[Path]:
    """The erosion picture: pixels removed at steps 1..``steps`` in colours.

    Parameters
    ----------
    dt_window : ndarray, shape (H, W)
        A window of the distance map (= the step at which each pixel goes;
        0 on mass), e.g. :attr:`fracpack.pores.ErosionWindow.map`.
    out_paths : list of paths
    steps : int
        Steps shown in colour; later ones white.
    eps : float, optional
        Pixel edge in box units, for the axis labels.
    pores : (yx (K, 2), radii (K,)), optional
        Pore disks found in the window, in window pixel indices and pixels
        (:class:`fracpack.pores.ErosionWindow`'s ``pore_yx``, ``pore_steps``),
        drawn as circles.
    title : str, optional
        Default: what the picture shows.
    origin : (int, int)
        (iy, ix) of the window's first pixel in the whole map, for the axes.
    """
    from matplotlib.collections import EllipseCollection
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    colours = ["#d62728", "#ff7f0e", "#bcbd22", "#2ca02c", "#1f77b4", "#9467bd"][:steps]
    cmap = ListedColormap(["#404040"] + colours + ["white"])
    img = np.minimum(np.asarray(dt_window, dtype=np.int64), steps + 1)
    fig, ax = pyplot().subplots(figsize=(6.5, 5.6))
    h, w = img.shape
    unit = 1.0 if eps is None else float(eps)
    y0, x0 = origin[0] * unit, origin[1] * unit
    ax.imshow(img, cmap=cmap, vmin=-0.5, vmax=steps + 1.5, origin="lower",
              interpolation="nearest", extent=(x0, x0 + w * unit, y0, y0 + h * unit))
    handles = [Patch(color="#404040", label="mass")] + [
        Patch(color=c, label=f"step {i + 1}") for i, c in enumerate(colours)] + [
        Patch(facecolor="white", edgecolor="k", label=f"step > {steps}")]
    if pores is not None:
        yx, n = np.asarray(pores[0], dtype=np.float64).reshape(-1, 2), np.asarray(pores[1])
        d = 2.0 * n * unit
        ax.add_collection(EllipseCollection(
            d, d, np.zeros_like(d), units="xy", offsets=(yx[:, ::-1] + 0.5) * unit + (x0, y0),
            offset_transform=ax.transData, facecolor="none", edgecolor="k", linewidth=0.3,
            alpha=0.6))
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", mec="k",
                              label=f"pore disks ({len(n)})"))
    ax.set_xlim(x0, x0 + w * unit)
    ax.set_ylim(y0, y0 + h * unit)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set(title=title or "erosion: pixels removed at each step",
           xlabel="$x$ (box units)" if eps else "$x$ (pixels)",
           ylabel="$y$ (box units)" if eps else "$y$ (pixels)")
    fig.tight_layout()
    return save(fig, out_paths)
