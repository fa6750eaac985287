"""Figures of the structure analysis: S(q) and M(r) of several cases, and packings.

Curves are drawn against q*R and r/R (R the largest radius). Several cases
share one panel, each multiplied by a power of 10 chosen from the data so that
it lies above every earlier case, bands included (:func:`separating_shifts`;
the factor is in the legend, "(shifted)" on the axis only when a case is); the
band is the trial mean +- its standard error (:func:`log_band`); each curve's
fit range is a thick segment on the curve itself with the fitted power law
dashed over it (:func:`draw_fit`), its exponent and error in the legend.
Every figure is written as PNG and PDF. The style (:data:`STYLE`) and the
saver (:func:`save`) here are those of every figure of fracpack.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from .io.atomic import output_set
from .structure.curves import defined_q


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
    """Write ``fig`` to every path (format from the suffix) as one set, then close it.

    The one saver of fracpack's figures: :data:`DPI`, tight bounding box.
    """
    out = [Path(p) for p in paths]
    try:
        with output_set(out) as tmps:
            for p, tmp in zip(out, tmps):
                fig.savefig(tmp, format=p.suffix.lstrip("."), dpi=DPI, bbox_inches="tight")
    finally:
        pyplot().close(fig)
    return out


def shift_label(k: int, shift: float = 10.0) -> str:
    """Legend suffix of a curve drawn multiplied by shift**k ("" for k = 0)."""
    return rf" (×${shift:g}^{{{k}}}$)" if k else ""


def shifted(label: str, exponents) -> str:
    """An axis label, with " (shifted)" when any curve is drawn multiplied (an exponent != 0)."""
    return label + (" (shifted)" if np.any(np.asarray(exponents) != 0) else "")


#: the smallest factor between a shifted curve's band and those of the curves below it
SHIFT_GAP = 2.0


def drawn_at(x, y, at, *, steps=False) -> np.ndarray:
    """A drawn log-log curve (points ``x`` increasing, ``y`` > 0) evaluated at ``at``.

    Between points as drawn: straight in log-log, or the staircase of
    ``drawstyle="steps-post"`` (``steps``); NaN outside [x[0], x[-1]].
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    at = np.asarray(at, dtype=np.float64)
    out = np.full(at.shape, np.nan)
    inside = (at >= x[0]) & (at <= x[-1])
    if steps:
        out[inside] = y[np.searchsorted(x, at[inside], side="right") - 1]
    else:
        out[inside] = np.exp(np.interp(np.log(at[inside]), np.log(x), np.log(y)))
    return out


def separating_shifts(curves, *, base: float = 10.0, gap: float = SHIFT_GAP,
                      steps: bool = False) -> list[int]:
    """Exponents n_k: curve k drawn times base**n_k lies above every earlier curve.

    The one rule of fracpack's shifted figures. n_k is the smallest integer
    >= 0 such that, wherever curve k and an earlier curve j are both drawn
    (at the points of either, between them as drawn: :func:`drawn_at`), the
    lower edge of k's band is at least ``gap`` times the upper edge of j's:
    bands never touch and curves never cross. A curve that shares no x with
    the earlier ones is not shifted.

    Parameters
    ----------
    curves : list of (x, lo, hi)
        Per curve the drawn points x (increasing, > 0) and its band's lower and
        upper edges there (> 0; lo = hi = the curve without a band), shape (n_k,).
    base, gap : float
        Shifts are powers of ``base``; ``gap`` > 1 the least separation factor.
    steps : bool
        The curves are staircases (``steps-post``).

    Returns
    -------
    list of int, one per curve (n_0 = 0)
    """
    exps: list[int] = []
    for k, (xk, lok, _) in enumerate(curves):
        need = 0.0                        # log_base of the factor curve k needs
        for j, (xj, _, hij) in enumerate(curves[:k]):
            at = np.union1d(xk, xj)
            below = drawn_at(xj, hij, at, steps=steps) * base**exps[j]
            above = drawn_at(xk, lok, at, steps=steps)
            both = np.isfinite(below) & np.isfinite(above)
            if both.any():
                need = max(need, float(np.max(np.log(gap * below[both] / above[both])))
                           / np.log(base))
        exps.append(max(0, int(np.ceil(need - 1e-9))))
    return exps


def log_band(y, err):
    """Lower and upper edge of the error band of ``y`` +- ``err`` on log axes.

    The upper edge is y + err; the lower is y / (1 + err/y), the mirror image
    of the upper one in log y. Where err << y this is y - err to first order;
    where err is comparable to y (a tail where some trials are empty) the band
    stays a factor (1 + err/y) below instead of plunging towards zero. A
    non-finite err (one trial) gives no band (both edges y).

    Parameters
    ----------
    y, err : ndarray, shape (n,)
        Values (> 0 where drawn) and their standard errors.

    Returns
    -------
    lo, hi : ndarray, shape (n,)
    """
    y = np.asarray(y, dtype=np.float64)
    e = np.where(np.isfinite(err), np.abs(err), 0.0)
    hi = y + e
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = y * y / hi
    return lo, hi


def fit_mask(x, y, lo, hi) -> np.ndarray:
    """The points of a drawn curve inside the fit range [lo, hi]: its thick segment."""
    x = np.asarray(x, dtype=np.float64)
    return (x >= lo * (1 - 1e-9)) & (x <= hi * (1 + 1e-9)) & np.isfinite(y) & (y > 0)


def draw_fit(ax, x, y, lo, hi, colour, *, slope=None, gid="", drawstyle="default"):
    """Mark a fit range on a drawn log-log curve and draw its power law.

    The curve's points in [lo, hi] are drawn again as a thick translucent
    segment in the curve's colour (so cases with the same range stay apart);
    over it, dashed black, the power law: the least-squares line of
    :func:`fracpack.fit.power_law_fit` on these points, or, with ``slope``
    given (an exponent fitted elsewhere, e.g. per trial), the line of that
    slope through the points' mean in log-log. ``drawstyle`` is the curve's
    (``"steps-post"`` for a staircase). Artists get the gids ``fit-range:<gid>``
    and ``fit-line:<gid>``.

    Returns
    -------
    PowerLawFit or None
        The line drawn: the fit, or with ``slope`` given that slope (its
        ``stderr`` NaN); None when the range holds fewer than 3 usable points.
    """
    from .fit import PowerLawFit, power_law_fit

    sel = fit_mask(x, y, lo, hi)
    if sel.sum() < 3:
        return None
    xs, ys = np.asarray(x)[sel], np.asarray(y)[sel]
    if slope is None:
        res = power_law_fit(xs, ys, no_range="result")
        if not isinstance(res, PowerLawFit):
            return None
        slope, icpt = res.slope, res.intercept
    else:
        icpt = float(np.mean(np.log(ys) - slope * np.log(xs)))
        res = PowerLawFit(slope=float(slope), stderr=float("nan"), intercept=icpt, n=xs.size)
    seg, = ax.plot(xs, ys, color=colour, lw=4.5, alpha=0.45, solid_capstyle="butt",
                   drawstyle=drawstyle)
    seg.set_gid(f"fit-range:{gid}")
    xl = np.array([xs[0], xs[-1]])
    line, = ax.plot(xl, np.exp(icpt) * xl**slope, color="k", ls=(0, (3, 2)), lw=0.9)
    line.set_gid(f"fit-line:{gid}")
    return res


def fit_legend(ax) -> None:
    """Legend keys of :func:`draw_fit`'s two marks (no artists of their own)."""
    ax.plot([], [], color="0.5", lw=4.5, alpha=0.45, label="fit range")
    ax.plot([], [], color="k", ls=(0, (3, 2)), lw=0.9, label="fitted power law")


def plateau_end(M, rel: float = 0.01) -> int:
    """Index of the last point of M(r)'s trivial small-r plateau (M = M[0]).

    The first index where M exceeds M[0] by ``rel``, minus one (0 if M rises
    at once); the axis of M(r) starts there.
    """
    M = np.asarray(M, dtype=np.float64)
    up = np.flatnonzero(np.isfinite(M) & (M > M[0] * (1 + rel)))
    return int(max(up[0] - 1, 0)) if up.size else 0


def case_title(cid, attrs) -> str:
    """The description of a case in mathtext: protocol, BC, D, R/a, phi, N."""
    from .tables import protocol_label

    parts = [f"{cid}: {protocol_label(attrs)} {attrs.get('bc', '')}".rstrip()]
    for key, tex, fmt in (("D", "D", "{:.3g}"), ("ratio", "R/a", "{:.4g}"),
                          ("phi", r"\varphi", "{:.3f}"), ("N", "N", "{:.0f}")):
        if key in attrs and np.isfinite(float(attrs[key])):
            parts.append(f"${tex}$ = {fmt.format(float(attrs[key]))}")
    return ", ".join(parts)


def curves_figure(cases, kind: str):
    """The figure of :func:`plot_curves`, not yet saved (its axes: ``fig.axes[0]``).

    Each case's curve has the gid ``curve:<case id>``; its fit range and power
    law those of :func:`draw_fit`; case k is drawn times 10**n_k with the n_k of
    :func:`separating_shifts` (legend: "×10^n"). A trial's own
    curves file (no ``*_err``, no fit range) is drawn as a plain curve.
    """
    from .tables import value_error

    if kind not in ("S", "M"):
        raise ValueError(f"kind = {kind!r}; choose 'S' or 'M'")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.8, 4.5))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    drawn = []
    for cid, data, attrs in cases:
        if kind == "S":
            x, y, e, start = data["qR"], data["S_smooth"], data.get("S_smooth_err"), 0
        else:
            x, y, e, start = data["rR"], data["M"], data.get("M_err"), plateau_end(data["M"])
        if e is None:               # a trial's own curves: no error band
            e = np.full_like(y, np.nan)
        x, y, e = x[start:], y[start:], e[start:]
        ok = np.isfinite(y) & (y > 0)
        if kind == "S":  # undefined S (periodic shells without a lattice vector), by its flag
            ok &= defined_q(data)[start:]
        lo, hi = log_band(y, e)
        drawn.append((x[ok], y[ok], lo[ok], hi[ok]))
    exps = separating_shifts([(x, lo, hi) for x, _, lo, hi in drawn])
    for k, ((cid, data, attrs), (x, y, lo, hi), n) in enumerate(zip(cases, drawn, exps)):
        c = colours[k % len(colours)]
        f = 10.0**n
        line, = ax.loglog(x, f * y, color=c, lw=1.2)
        line.set_gid(f"curve:{cid}")
        ax.fill_between(x, f * lo, f * hi, color=c, alpha=0.3, lw=0)
        lab = cid
        if "phi" in attrs:          # a trimmed case: the kept square's phi
            lab += rf", $\varphi$ = {float(attrs.get('phi_square', attrs['phi'])):.3f}"
        fit = attrs.get("fit_q" if kind == "S" else "fit_r")
        if fit is not None:
            res = draw_fit(ax, x, f * y, *np.ravel(fit)[:2], c, gid=cid)
            if res is not None:     # Table I's exponent and the standard error of its slope
                lab += (rf", $\alpha$ = {value_error(-res.slope, res.stderr)}" if kind == "S"
                        else rf", $D_f$ = {value_error(res.slope, res.stderr)}")
        line.set_label(lab + shift_label(n))
    if kind == "S":
        ax.set_xlabel("$qR$")
        ax.set_ylabel(shifted(r"$S_{\rm s}(q)$", exps))
    else:
        ax.set_xlabel("$r/R$")
        ax.set_ylabel(shifted("$M(r)$", exps))
    fit_legend(ax)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(True, which="major", alpha=0.2)
    return fig


@styled
def plot_curves(cases, paths, kind: str) -> list[Path]:
    """S_smooth(q) against qR (kind="S") or M(r) against r/R (kind="M").

    Each case's fit range is a thick segment on its own curve, with the fitted
    power law dashed over it and the exponent with its error (the fit of the
    trial-mean curve and the standard error of its slope, Table I's) in the
    legend; M(r) is drawn from the end of its trivial plateau M = 1
    (:func:`plateau_end`); the band is the trial mean's standard error
    (:func:`log_band`); the cases are shifted apart by :func:`separating_shifts`.

    Parameters
    ----------
    cases : list of (case_id, data, attrs)
        Contents of case curve files (``qR``, ``rR``, ``S_smooth``,
        ``S_smooth_err``, ``M``, ``M_err``; attributes ``fit_q``/``fit_r``);
        a trial's curves file (no errors, no fit ranges) gives a bare curve.
    paths : list of str or Path
        Output files (e.g. ``.png`` and ``.pdf``).
    kind : {"S", "M"}
    """
    return save(curves_figure(cases, kind), paths)


#: colour of the pore space (the background) and of the found pore disks in packing pictures
PORE_COLOUR, PORE_EDGE = "#f5b700", "#5e1a8c"
#: packings with at least this many disks get a zoomed panel beside the whole box
ZOOM_N = 5000
#: edge of the zoomed square (box units)
ZOOM_SIDE = 0.05
#: most pore disks drawn in a view (the largest; :func:`drawn_pores`)
MAX_PORES_DRAWN = 100000
#: most pore disks too small to see that a view marks by dots
MAX_PORE_DOTS = 2000
#: raster edge on which the zoomed square is placed where the pores are densest
ZOOM_RASTER = 1024
#: colour of the disks (dark on the pore colour) and of their borders: a light line round
#: each disk, so that touching disks stay apart
DISK_FACE, DISK_EDGE = "0.15", "0.85"
#: a border's width as a fraction of its disk's drawn diameter, and at most (points): a
#: disk too small to see keeps its dark face instead of turning into a light dot
DISK_EDGE_FRACTION, DISK_EDGE_MAX = 0.06, 0.5


def periodic_images(positions, radii):
    """The disks and their periodic copies that reach into the unit square.

    Returns
    -------
    positions : ndarray, shape (M, 2)
    radii : ndarray, shape (M,)
    """
    pos = np.asarray(positions, dtype=np.float64)
    rad = np.asarray(radii, dtype=np.float64)
    reps = []
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            p = pos + (sx, sy)
            keep = ((p[:, 0] + rad > 0) & (p[:, 0] - rad < 1)
                    & (p[:, 1] + rad > 0) & (p[:, 1] - rad < 1))
            reps.append((p[keep], rad[keep]))
    return np.concatenate([p for p, _ in reps]), np.concatenate([r for _, r in reps])


def zoom_window(points, side: float = ZOOM_SIDE, bc: str = "periodic") -> tuple:
    """(x0, y0, side): the square of edge ``side`` holding the most ``points`` (K, 2).

    Placed by :func:`fracpack.pores.densest_window` on a :data:`ZOOM_RASTER`
    raster; periodic: it may cross the seam (x0 + side > 1), drawn with the
    disks' periodic copies.
    """
    from .pores import densest_window

    P = ZOOM_RASTER
    ij = np.clip(np.floor(np.asarray(points, dtype=np.float64) * P).astype(np.int64), 0, P - 1)
    size = max(3, int(round(side * P)))
    (y0, x0), _, _ = densest_window(ij[:, 1], ij[:, 0], P, size, bc)
    return x0 / P, y0 / P, size / P


def _in_square(pos, rad, window):
    x0, y0, side = window
    return ((pos[:, 0] + rad > x0) & (pos[:, 0] - rad < x0 + side)
            & (pos[:, 1] + rad > y0) & (pos[:, 1] - rad < y0 + side))


def drawn_pores(pores, a: float, window):
    """The pore disks a packing picture draws in ``window``: those of radius >= a.

    The pores the fit of N_p(r) counts (r >= a, a the smallest disk radius);
    the smaller ones (with the pixel reading mostly single ridge pixels, far
    below a display pixel) are left out; of more than :data:`MAX_PORES_DRAWN`,
    the largest. Returns (centres (M, 2), radii (M,), what the view shows, for
    the figure's note).
    """
    pc, pr = pores
    inside = _in_square(pc, pr, window)
    big = inside & (pr >= a * (1 - 1e-9))
    pc, pr = pc[big], pr[big]
    note = f"{big.sum()} pore disks of radius >= a in purple"
    if pr.size > MAX_PORES_DRAWN:
        top = np.argsort(pr)[::-1][:MAX_PORES_DRAWN]
        pc, pr = pc[top], pr[top]
        note += f" (the {MAX_PORES_DRAWN} largest drawn)"
    return pc, pr, note + f", {int(inside.sum() - big.sum())} smaller not drawn"


def _points_per_unit(ax, side: float) -> float:
    """Points per box unit of a square view of edge ``side`` in ``ax`` (its shorter side,
    as the equal aspect draws it; from the figure's layout at the time of the call)."""
    box = ax.get_position()
    w, h = ax.figure.get_size_inches()
    return 72.0 * min(box.width * w, box.height * h) / side


def disk_collection(ax, positions, radii, side: float, facecolor=DISK_FACE):
    """The disks as one collection in data units, each with its light border
    (:data:`DISK_EDGE`, width :data:`DISK_EDGE_FRACTION` of its drawn diameter, at most
    :data:`DISK_EDGE_MAX` points); ``side`` the view's edge (box units). Added to ``ax``
    and returned. The one way fracpack draws disks.
    """
    from matplotlib.collections import EllipseCollection

    d = 2 * np.asarray(radii, dtype=np.float64)
    widths = np.minimum(DISK_EDGE_MAX, DISK_EDGE_FRACTION * d * _points_per_unit(ax, side))
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=positions,
                             offset_transform=ax.transData, facecolor=facecolor,
                             edgecolor=DISK_EDGE, linewidths=widths,
                             rasterized=d.size > ZOOM_N)
    ax.add_collection(coll)
    return coll


def _draw_disks(ax, pos, rad, window, pores):
    """Disks dark with light borders on the pore colour in ``window``
    (:func:`disk_collection`); pore disks of radius >= a in purple.

    Returns what the view shows of the pores (:func:`drawn_pores`), for the
    figure's note ("" without pores).
    """
    from matplotlib.collections import EllipseCollection

    sel = _in_square(pos, rad, window)
    ax.set_facecolor(PORE_COLOUR)
    disk_collection(ax, pos[sel], rad[sel], window[2]).set_gid("disks")
    _frame(ax, window)
    if pores is None:
        return ""
    pc, pr, note = drawn_pores(pores, float(rad.min()), window)
    dp = 2 * pr
    # filled, translucent: a lone pore disk stays visible at any scale, and overlapping
    # ones (a ridge of the distance map gives one per pixel) read as one region
    coll = EllipseCollection(dp, dp, np.zeros_like(dp), units="xy", offsets=pc,
                             offset_transform=ax.transData, facecolor=PORE_EDGE, alpha=0.35,
                             edgecolor=PORE_EDGE, linewidth=0.3, rasterized=dp.size > ZOOM_N)
    coll.set_gid("pores")
    ax.add_collection(coll)
    # pore disks too small to see at this scale (under 1/200 of the view) get a dot as
    # well, where they are few enough to stand apart
    tiny = dp < window[2] / 200
    if 0 < tiny.sum() <= MAX_PORE_DOTS:
        dots, = ax.plot(pc[tiny, 0], pc[tiny, 1], ls="none", marker="o", ms=3,
                        mfc=PORE_EDGE, mec="white", mew=0.3)
        dots.set_gid("pore-dots")
        note += f" ({int(tiny.sum())} too small to see marked by a dot)"
    return note


def _frame(ax, window):
    """The view of ``window`` (x0, y0, side), square, with axes in box units."""
    x0, y0, side = window
    ax.set_xlim(x0, x0 + side)
    ax.set_ylim(y0, y0 + side)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    ax.set_xlabel("$x$ (box units)", fontsize=7)
    ax.set_ylabel("$y$ (box units)", fontsize=7)


#: the colour key of a packing picture (:func:`_draw_disks`)
PACKING_KEY = "dark: disks (light borders); yellow: pore space."


def packing_zoom(positions, bc, pores=None) -> tuple:
    """The zoomed square of a packing picture: :func:`zoom_window` of the pore centres
    (else of the disk centres): where the pore space is most divided."""
    return zoom_window(pores[0] if pores is not None and len(pores[1]) else positions, bc=bc)


def draw_zoom(ax, az, pos, rad, zoom, pores) -> str:
    """The square ``zoom`` of a packing drawn in ``az``, framed red and marked red on the
    whole view ``ax`` (gid ``zoom-square``); what it shows of the pores (:func:`_draw_disks`)."""
    from matplotlib.patches import Rectangle

    note = _draw_disks(az, pos, rad, zoom, pores)
    # on top of the frame and unclipped: a square at an edge or corner stays whole
    mark = Rectangle(zoom[:2], zoom[2], zoom[2], fill=False, edgecolor="red", lw=1.2,
                     clip_on=False, zorder=5)
    mark.set_gid("zoom-square")
    ax.add_patch(mark)
    for spine in az.spines.values():
        spine.set_linewidth(1.2)
        spine.set_edgecolor("red")
    return note


def packing_figure(positions, radii, bc, *, window=None, pores=None, title=None, zoom=None,
                   note=None):
    """The figure of :func:`plot_packing`, not yet saved; the zoomed square or None.

    ``zoom``: the zoomed square (x0, y0, side); default :func:`zoom_window` of
    the pore centres (else the disk centres: where the pore space is most
    divided) when N >= :data:`ZOOM_N` and no ``window`` is given; False: none.
    ``note``: a sentence under the figure (e.g. what a GAP window leaves out).
    """
    pos = np.asarray(positions, dtype=np.float64)
    rad = np.asarray(radii, dtype=np.float64)
    n = len(rad)
    if pores is not None:
        pores = (np.asarray(pores[0], dtype=np.float64).reshape(-1, 2),
                 np.asarray(pores[1], dtype=np.float64))
    if zoom is None and window is None and n >= ZOOM_N:
        zoom = packing_zoom(pos, bc, pores)
    if bc == "periodic":
        pos, rad = periodic_images(pos, rad)
        if pores is not None:
            pores = periodic_images(*pores)
    plt = pyplot()
    if zoom:
        fig, (ax, az) = plt.subplots(1, 2, figsize=(11, 5.9))
    else:
        fig, ax = plt.subplots(figsize=(6, 6.3))
    notes = [_draw_disks(ax, pos, rad, window or (0.0, 0.0, 1.0), pores)]
    if zoom:
        notes.append(draw_zoom(ax, az, pos, rad, zoom, pores))
        az.set_title(f"zoom: the {zoom[2]:.2g} x {zoom[2]:.2g} square (red on the left) where "
                     "the pore disks are densest", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    where = ("whole box: ", "zoom: ") if zoom else ("",)
    lines = [PACKING_KEY] + [w + n + "." for w, n in zip(where, notes) if n]
    lines += [note] if note else []
    fig.text(0.5, 0.005, "\n".join(lines), ha="center", va="bottom", fontsize=7)
    fig.tight_layout(rect=(0, 0.015 + 0.022 * len(lines), 1, 0.96))
    return fig, zoom


@styled
def plot_packing(positions, radii, bc, paths, *, window=None, pores=None,
                 title=None, zoom=None, note=None) -> list[Path]:
    """A packing as the study's Figure 1: disks to scale on the pore space in colour.

    Axes in box units. With N >= :data:`ZOOM_N` a second panel zooms into the
    square where the pore disks are densest (:func:`zoom_window`), marked on
    the whole box. The pore disks of radius >= a in a view are drawn in
    translucent purple (:func:`drawn_pores`).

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
        Pore disks (box units).
    title : str, optional
    zoom : (x0, y0, side) or False, optional
        See :func:`packing_figure`.
    note : str, optional
        A sentence under the figure.
    """
    fig, _ = packing_figure(positions, radii, bc, window=window, pores=pores, title=title,
                            zoom=zoom, note=note)
    return save(fig, paths)
