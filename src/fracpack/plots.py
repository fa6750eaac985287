"""Figures of the structure analysis: S(q) and M(r) of several cases, and packings.

Curves are drawn against q*R and r/R (R the largest radius). Several cases
share one panel, case k multiplied by 10**k so that they do not overlap (the
factor is in the legend); the band is the trial mean +- its standard error
and the dotted vertical lines of the case's colour mark its fit range.
Every figure is written as PNG and PDF. The style (:data:`STYLE`) and the
saver (:func:`save`) here are those of every figure of fracpack.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from .io import atomic_path
from .structure import defined_q


#: the one look of fracpack's figures (matplotlib rcParams, applied by :func:`styled`)
STYLE = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 7,
         "legend.frameon": False}
#: resolution of the raster formats (PNG); PDF is vector
DPI = 200


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (files only)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def styled(func):
    """Draw ``func``'s figure in :data:`STYLE` (fonts are fixed when artists are made)."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with pyplot().rc_context(STYLE):
            return func(*args, **kwargs)
    return wrapper


def save(fig, paths) -> list[Path]:
    """Write ``fig`` to every path (format from the suffix), atomically, then close it.

    The one saver of fracpack's figures: :data:`DPI`, tight bounding box.
    """
    out = []
    try:
        for p in paths:
            p = Path(p)
            with atomic_path(p, suffix=p.suffix) as tmp:
                fig.savefig(tmp, format=p.suffix.lstrip("."), dpi=DPI, bbox_inches="tight")
            out.append(p)
    finally:
        pyplot().close(fig)
    return out


def shift_label(k: int, shift: float = 10.0) -> str:
    """Legend suffix of case k drawn multiplied by shift**k ("" for k = 0)."""
    return rf" (×${shift:g}^{{{k}}}$)" if k else ""


def _label(case_id, attrs):
    parts = [case_id]
    if "phi" in attrs:
        parts.append(f"φ={float(attrs['phi']):.3f}")
    return ", ".join(parts)


@styled
def plot_curves(cases, paths, kind: str, *, shift: float = 10.0) -> list[Path]:
    """S_smooth(q) against qR (kind="S") or M(r) against r/R (kind="M").

    Parameters
    ----------
    cases : list of (case_id, data, attrs)
        Contents of case curve files (``qR``, ``rR``, ``S_smooth``,
        ``S_smooth_err``, ``M``, ``M_err``; attributes ``fit_q``/``fit_r``).
    paths : list of str or Path
        Output files (e.g. ``.png`` and ``.pdf``).
    kind : {"S", "M"}
    shift : float
        Factor between consecutive cases.
    """
    if kind not in ("S", "M"):
        raise ValueError(f"kind = {kind!r}; choose 'S' or 'M'")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (cid, data, attrs) in enumerate(cases):
        c = colours[k % len(colours)]
        f = shift**k
        if kind == "S":
            x, y, e, fit = data["qR"], data["S_smooth"], data["S_smooth_err"], attrs.get("fit_q")
        else:
            x, y, e, fit = data["rR"], data["M"], data["M_err"], attrs.get("fit_r")
        # undefined S (periodic shells without a lattice vector) is left out by its flag
        ok = np.isfinite(y) & (y > 0) & (defined_q(data) if kind == "S" else True)
        lab = _label(cid, attrs) + shift_label(k, shift)
        ax.loglog(x[ok], f * y[ok], color=c, lw=1.2, label=lab)
        e = np.where(np.isfinite(e), e, 0.0)
        lo = np.clip(y - e, y * 1e-3, None)
        ax.fill_between(x[ok], f * lo[ok], f * (y + e)[ok], color=c, alpha=0.3, lw=0)
        if fit is not None:
            for v in np.ravel(fit):
                ax.axvline(float(v), color=c, ls=":", lw=1)
    if kind == "S":
        ax.set_xlabel("$qR$")
        ax.set_ylabel(r"$S_{\rm s}(q)$ (shifted)")
    else:
        ax.set_xlabel("$r/R$")
        ax.set_ylabel("$M(r)$ (shifted)")
    ax.legend()
    ax.grid(True, which="major", alpha=0.2)
    return save(fig, paths)


@styled
def plot_packing(positions, radii, bc, paths, *, window=None, pores=None,
                 title=None) -> list[Path]:
    """Disks drawn to scale in the unit square (pores are the white background).

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
    radii : ndarray, shape (N,)
    bc : {"zero", "periodic"}
        Periodic disks crossing an edge are drawn on both sides.
    paths : list of str or Path
    window : (x0, y0, side), optional
        Square region to show (box units); default the whole box.
    pores : (centres (K, 2), radii (K,)), optional
        Pore disks to draw as outlines.
    """
    from matplotlib.collections import EllipseCollection

    plt = pyplot()
    pos = np.asarray(positions, dtype=np.float64)
    rad = np.asarray(radii, dtype=np.float64)
    if bc == "periodic":
        shifts = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)]
        reps = []
        for sx, sy in shifts:
            p = pos + (sx, sy)
            keep = ((p[:, 0] + rad > 0) & (p[:, 0] - rad < 1)
                    & (p[:, 1] + rad > 0) & (p[:, 1] - rad < 1))
            reps.append((p[keep], rad[keep]))
        pos = np.concatenate([p for p, _ in reps])
        rad = np.concatenate([r for _, r in reps])
    x0, y0, side = window if window is not None else (0.0, 0.0, 1.0)
    sel = ((pos[:, 0] + rad > x0) & (pos[:, 0] - rad < x0 + side)
           & (pos[:, 1] + rad > y0) & (pos[:, 1] - rad < y0 + side))
    fig, ax = plt.subplots(figsize=(6, 6))
    d = 2 * rad[sel]
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=pos[sel],
                                        offset_transform=ax.transData, facecolor="0.25",
                                        edgecolor="none"))
    if pores is not None:
        pc, pr = np.asarray(pores[0]).reshape(-1, 2), np.asarray(pores[1])
        dp = 2 * pr
        ax.add_collection(EllipseCollection(dp, dp, np.zeros_like(dp), units="xy", offsets=pc,
                                            offset_transform=ax.transData, facecolor="none",
                                            edgecolor="tab:red", linewidth=0.3))
    ax.set_xlim(x0, x0 + side)
    ax.set_ylim(y0, y0 + side)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)
    return save(fig, paths)
