"""The figures of the pore analysis, from case summaries and a distance map.

Reads what :mod:`fracpack.pores` wrote (``pores-summary.h5`` per case);
computes no physics. Radii are in box units, plotted against r/a (a the
smallest disk radius). Table II is :func:`fracpack.tables.write_pores`
(``write_pores_table`` and ``read_alpha`` here are the same functions, kept
for their callers).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import pyplot, save, shift_label, styled
from .structure import trial_mean
from .tables import read_alpha, write_pores as write_pores_table  # noqa: F401 (callers)


@styled
def plot_distributions(summaries, out_paths) -> list[Path]:
    """N_p(r) and N(r) + N_p(r) against r/a, case k shifted up by 10**k.

    Parameters
    ----------
    summaries : list of (case_id, datasets, attrs)
        From ``pores-summary.h5``: ``r_over_a``, ``Np``, ``Nc`` (trials x points);
        the fit ranges (``p_lo``, ... in units of a) are shaded where ``D_p``
        (``D_c``) has a value.
    out_paths : list of paths (e.g. .png and .pdf)
    """
    fig, axes = pyplot().subplots(1, 2, figsize=(10, 4.5))
    for k, (cid, data, at) in enumerate(summaries):
        x = data["r_over_a"]
        for ax, key in zip(axes, ("Np", "Nc")):
            mean, sem = trial_mean(data[key] * 10.0**k)
            ok = mean > 0
            line, = ax.loglog(x[ok], mean[ok], drawstyle="steps-post", label=cid + shift_label(k))
            band = ok & np.isfinite(sem)          # no band for one trial
            ax.fill_between(x[band], np.maximum(mean - sem, mean * 1e-3)[band],
                            (mean + sem)[band], color=line.get_color(), alpha=0.3, lw=0,
                            step="post")
            # the fit range, where the fit had one (a NaN exponent: no range)
            lo = at.get("p_lo" if key == "Np" else "c_lo")
            hi = at.get("p_hi" if key == "Np" else "c_hi")
            fitted = np.isfinite(at.get("D_p" if key == "Np" else "D_c", np.nan))
            if fitted and lo and hi and np.isfinite(hi):
                ax.axvspan(lo, hi, color=line.get_color(), alpha=0.06)
    axes[0].set(xlabel="r / a", ylabel=r"$N_p(r)$ (shifted)", title="pore-size distribution")
    axes[1].set(xlabel="r / a", ylabel=r"$N(r) + N_p(r)$ (shifted)", title="combined")
    for ax in axes:
        ax.legend()
    fig.tight_layout()
    return save(fig, out_paths)


@styled
def plot_erosion(dt_window, out_paths, steps: int = 6, eps=None) -> list[Path]:
    """The erosion picture: pixels removed at steps 1..``steps`` in colours.

    Parameters
    ----------
    dt_window : ndarray, shape (H, W)
        A window of the distance map (= the step at which each pixel goes;
        0 on mass), e.g. ``distance_transform(rasterize(...))[y0:y1, x0:x1]``.
    out_paths : list of paths
    steps : int
        Steps shown in colour; later ones white.
    eps : float, optional
        Pixel edge in box units, for the axis labels.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    colours = ["#d62728", "#ff7f0e", "#bcbd22", "#2ca02c", "#1f77b4", "#9467bd"][:steps]
    cmap = ListedColormap(["#404040"] + colours + ["white"])
    img = np.minimum(np.asarray(dt_window, dtype=np.int64), steps + 1)
    fig, ax = pyplot().subplots(figsize=(6, 6))
    h, w = img.shape
    extent = None if eps is None else (0, w * eps, 0, h * eps)
    ax.imshow(img, cmap=cmap, vmin=-0.5, vmax=steps + 1.5, origin="lower",
              interpolation="nearest", extent=extent)
    handles = [Patch(color="#404040", label="mass")] + [
        Patch(color=c, label=f"step {i + 1}") for i, c in enumerate(colours)] + [
        Patch(facecolor="white", edgecolor="k", label=f"step > {steps}")]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set(title="erosion: pixels removed at each step",
           xlabel="x (box units)" if eps else "x (pixels)",
           ylabel="y (box units)" if eps else "y (pixels)")
    fig.tight_layout()
    return save(fig, out_paths)
