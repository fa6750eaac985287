"""Table II and the figures of the pore analysis, from pores files and case summaries.

Reads what :mod:`fracpack.pores` wrote (``pores.h5`` per trial,
``pores-summary.h5`` per case); computes no physics beyond formatting. Radii
are in box units, plotted against r/a (a the smallest disk radius).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .structure import trial_mean

#: Table II: (column, summary attribute, scale) -- value shown = attr * scale
TABLE_COLUMNS = (
    ("D", "D", None), ("protocol", "protocol", None), ("N/1e3", "N", 1e-3), ("R/a", "ratio", None),
    ("1-phi", "one_minus_phi", 1.0), ("S_pcov", "S_pcov", 1.0), ("d/a", "d_over_a", 1.0),
    ("N_p(d)/1e3", "Np_d", 1e-3), ("<r>_p/d", "mean_rp_over_d", 1.0), ("S_d", "S_d", 1.0),
    ("D_p", "D_p", 1.0), ("D_c", "D_c", 1.0), ("alpha", "alpha", 1.0),
)


def _fmt(value, err=None, digits=3):
    """'0.123(4)' style: value with its error in the last digits, or plain."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, str):
        return value
    if err is None or not math.isfinite(err) or err <= 0:
        return f"{value:.{digits}g}"
    dec = max(0, -int(math.floor(math.log10(err))) + 0)
    dec = min(dec, 8)
    e = round(err * 10**dec)
    if e >= 10:
        dec = max(0, dec - 1)
        e = round(err * 10**dec)
    return f"{value:.{dec}f}({max(e, 1)})"


def read_alpha(path) -> dict:
    """Case id -> alpha from the structure fits' table, if there is one.

    Accepts a CSV with a ``case`` (or ``id``) column and an ``alpha``
    column (and optionally ``alpha_err``); returns {} when absent.
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        return {}
    df = pd.read_csv(path)
    key = "case" if "case" in df.columns else "id" if "id" in df.columns else None
    if key is None or "alpha" not in df.columns:
        return {}
    err = df["alpha_err"] if "alpha_err" in df.columns else [float("nan")] * len(df)
    return {str(c): (float(a), float(e)) for c, a, e in zip(df[key], df["alpha"], err)}


def pores_table(summaries, alpha=None):
    """Table II rows from case summaries.

    Parameters
    ----------
    summaries : list of (case_id, attrs)
        ``attrs`` of ``pores-summary.h5`` (see :func:`fracpack.pores.summarize`).
    alpha : dict, optional
        case id -> (alpha, alpha_err), e.g. from :func:`read_alpha`.

    Returns
    -------
    numeric : pandas.DataFrame
        One row per case: ``case`` and for every column its value and
        ``<column>_err`` (standard error over trials).
    text : pandas.DataFrame
        The same, formatted 'value(error)'.
    """
    import pandas as pd

    alpha = alpha or {}
    num, txt = [], []
    for cid, at in summaries:
        at = dict(at)
        at["one_minus_phi"] = 1.0 - at["phi"]
        at["one_minus_phi_sem"] = at.get("phi_sem", 0.0)
        at["alpha"], at["alpha_sem"] = alpha.get(cid, (float("nan"), float("nan")))
        if at.get("ratio") is None and at.get("a"):
            at["ratio"] = at["R"] / at["a"]          # measured, e.g. a trimmed packing
        nrow, trow = {"case": cid}, {"case": cid}
        for col, key, scale in TABLE_COLUMNS:
            v = at.get(key)
            if scale is None:
                nrow[col] = v
                trow[col] = (v if isinstance(v, str) else "" if v is None
                             else _fmt(float(v), digits=4))
                continue
            v = float(v) * scale if v is not None else float("nan")
            e = float(at.get(key + "_sem", float("nan"))) * scale
            nrow[col], nrow[col + "_err"] = v, e
            trow[col] = _fmt(v, e)
        num.append(nrow)
        txt.append(trow)
    return pd.DataFrame(num), pd.DataFrame(txt)


def write_pores_table(summaries, csv, md, tex, alpha=None) -> None:
    """Write Table II as CSV (numbers and errors), Markdown and LaTeX (formatted)."""
    from .io import atomic_path

    numeric, text = pores_table(summaries, alpha)
    with atomic_path(csv, suffix=".csv") as tmp:
        numeric.to_csv(tmp, index=False)
    header = "| " + " | ".join(text.columns) + " |\n|" + "---|" * len(text.columns) + "\n"
    body = "".join("| " + " | ".join(str(v) for v in row) + " |\n" for row in text.values)
    with atomic_path(md, suffix=".md") as tmp:
        Path(tmp).write_text(header + body)
    cols = [c.replace("_", r"\_").replace("<r>", r"$\langle r\rangle$").replace("phi", r"$\phi$")
            .replace("alpha", r"$\alpha$") for c in text.columns]
    lines = [r"\begin{tabular}{" + "l" * len(cols) + "}", r"\hline",
             " & ".join(cols) + r" \\", r"\hline"]
    lines += [" & ".join(str(v).replace("_", r"\_") for v in row) + r" \\" for row in text.values]
    lines += [r"\hline", r"\end{tabular}", ""]
    with atomic_path(tex, suffix=".tex") as tmp:
        Path(tmp).write_text("\n".join(lines))


def plot_distributions(summaries, out_paths) -> None:
    """N_p(r) and N(r) + N_p(r) against r/a, case k shifted up by 10**k.

    Parameters
    ----------
    summaries : list of (case_id, datasets, attrs)
        From ``pores-summary.h5``: ``r_over_a``, ``Np``, ``Nc`` (trials x points).
    out_paths : list of paths (e.g. .png and .pdf)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for k, (cid, data, at) in enumerate(summaries):
        x = data["r_over_a"]
        for ax, key in zip(axes, ("Np", "Nc")):
            mean, sem = trial_mean(data[key] * 10.0**k)
            ok = mean > 0
            line, = ax.loglog(x[ok], mean[ok], drawstyle="steps-post", label=f"{cid} (x10^{k})")
            band = ok & np.isfinite(sem)          # no band for one trial
            ax.fill_between(x[band], np.maximum(mean - sem, mean * 1e-3)[band],
                            (mean + sem)[band], color=line.get_color(), alpha=0.3, lw=0,
                            step="post")
            lo = at.get("p_lo" if key == "Np" else "c_lo")
            hi = at.get("p_hi" if key == "Np" else "c_hi")
            if lo and hi and np.isfinite(hi):
                ax.axvspan(lo, hi, color=line.get_color(), alpha=0.06)
    axes[0].set(xlabel="r / a", ylabel=r"$N_p(r)$ (shifted)", title="pore-size distribution")
    axes[1].set(xlabel="r / a", ylabel=r"$N(r) + N_p(r)$ (shifted)", title="combined")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out_paths)


def plot_erosion(dt_window, out_paths, steps: int = 6, eps=None) -> None:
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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    colours = ["#d62728", "#ff7f0e", "#bcbd22", "#2ca02c", "#1f77b4", "#9467bd"][:steps]
    cmap = ListedColormap(["#404040"] + colours + ["white"])
    img = np.minimum(np.asarray(dt_window, dtype=np.int64), steps + 1)
    fig, ax = plt.subplots(figsize=(6, 6))
    h, w = img.shape
    extent = None if eps is None else (0, w * eps, 0, h * eps)
    ax.imshow(img, cmap=cmap, vmin=-0.5, vmax=steps + 1.5, origin="lower",
              interpolation="nearest", extent=extent)
    handles = [Patch(color="#404040", label="mass")] + [
        Patch(color=c, label=f"step {i + 1}") for i, c in enumerate(colours)] + [
        Patch(facecolor="white", edgecolor="k", label=f"step > {steps}")]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    ax.set(title="erosion: pixels removed at each step",
           xlabel="x (box units)" if eps else "x (pixels)",
           ylabel="y (box units)" if eps else "y (pixels)")
    fig.tight_layout()
    _save(fig, out_paths)


def _save(fig, out_paths) -> None:
    import matplotlib.pyplot as plt

    from .io import atomic_path

    for p in out_paths:
        with atomic_path(p, suffix=Path(p).suffix) as tmp:
            fig.savefig(tmp, dpi=150)
    plt.close(fig)
