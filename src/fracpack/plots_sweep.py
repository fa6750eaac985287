"""The figure of a sweep: alpha and D_f against one axis, from the sweep's table.

Top row alpha, bottom row D_f; one column per value of the panel axes (BC, placement
rule, protocol), one marker series per value of the series axes (D, protocol, ...).
Error bars are the tables' errors (``alpha_err``, ``D_f_err``: the standard error of
the slope of the trial-mean curve); a dashed line of the series' colour marks D, the
value both exponents reach for an ideal fractal, and a band of D ± 0.03 (``REACH``) shows
where they come within 0.03 of it. R/a and N are drawn on log axes.
The figure is made from the CSV alone, so it shows exactly what the table says.
"""

from __future__ import annotations

import itertools

import numpy as np

from .plots import pyplot, save, styled

#: axes drawn on a logarithmic x scale
LOG_AXES = ("ratio", "N", "N_min", "m")
#: the exponents of the two rows: (column, label)
ROWS = (("alpha", r"$\alpha$"), ("D_f", r"$D_f$"))
#: half-width of the shaded band about each D: where an exponent "reaches D" (the question
#: of configs/sweep-dt.yaml)
REACH = 0.03


def _axis_name(axis: str) -> str:
    return {"ratio": "$R/a$", "phi": r"$\varphi$"}.get(axis, axis.split(".")[-1])


def _label(axes, values) -> str:
    return ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in zip(axes, values))


def _is_number(value) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _numbers(frame, column):
    import pandas as pd

    return pd.to_numeric(frame[column], errors="coerce").to_numpy(float)


@styled
def plot_sweep(frame, outs, *, x: str, series=(), panels=()) -> None:
    """Draw a sweep table's exponents against its axis ``x``.

    Parameters
    ----------
    frame : pandas.DataFrame
        A sweep table (:func:`fracpack.tables.write_sweep`), columns ``set_<axis>`` (the
        series and panel ones as strings), read by :func:`fracpack.stages.figure_sweep`.
    outs : list of path
        Output files (PNG, PDF).
    x : str
        The axis on the x axis (numeric).
    series, panels : sequence of str
        Axes whose values make the marker series and the panel columns.
    """
    plt = pyplot()
    frame = frame[frame["case"].notna()]
    categories = None          # a non-numeric x axis (labels, sources): one tick per value
    if frame[f"set_{x}"].map(lambda v: _is_number(v)).all():
        frame["_x"] = _numbers(frame, f"set_{x}")
    else:
        categories = list(dict.fromkeys(frame[f"set_{x}"].astype(str)))
        frame["_x"] = frame[f"set_{x}"].astype(str).map(categories.index).astype(float)
    panel_keys = sorted({tuple(r) for r in frame[[f"set_{a}" for a in panels]].to_numpy()}) \
        if panels else [()]
    series_keys = sorted({tuple(r) for r in frame[[f"set_{a}" for a in series]].to_numpy()}) \
        if series else [()]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axs = plt.subplots(2, len(panel_keys), figsize=(3.2 * len(panel_keys) + 0.6, 5.2),
                            squeeze=False, sharex=True, sharey="row")
    markers = itertools.cycle("osD^v<>p")
    for k, (skey, marker) in enumerate(zip(series_keys, markers)):
        colour = colours[k % len(colours)]
        for j, pkey in enumerate(panel_keys):
            sel = np.ones(len(frame), bool)
            for a, v in zip((*series, *panels), (*skey, *pkey)):
                sel &= (frame[f"set_{a}"] == v).to_numpy()
            part = frame[sel]
            if part.empty:
                continue
            xs = part["_x"].to_numpy(float)
            order = np.argsort(xs)
            for i, (col, label) in enumerate(ROWS):
                ax = axs[i, j]
                ax.errorbar(xs[order], _numbers(part, col)[order],
                            yerr=_numbers(part, f"{col}_err")[order], color=colour,
                            marker=marker, ms=4, lw=1, capsize=2,
                            ls="-" if categories is None else "none",
                            label=_label(series, skey) if j == 0 and i == 0 else None)
                if x == "D":
                    ax.axline((xs.min(), xs.min()), slope=1, color="0.5", ls="--", lw=0.7)
                for d in [] if x == "D" else np.unique(_numbers(part, "D")):
                    # a line per D in its series' colour where D is a series axis
                    ax.axhline(d, color=colour if "D" in series else "0.5", ls="--", lw=0.7)
                    ax.axhspan(d - REACH, d + REACH, color=colour if "D" in series else "0.5",
                               alpha=0.08, lw=0)
    for j, pkey in enumerate(panel_keys):
        if panels:
            axs[0, j].set_title(_label(panels, pkey))
        axs[1, j].set_xlabel(_axis_name(x))
        for i in range(2):
            if x in LOG_AXES and categories is None:
                axs[i, j].set_xscale("log")
                # ticks at the sweep's own values, not at every mantissa of the decade
                values = np.unique(frame["_x"].to_numpy(float))
                axs[i, j].set_xticks(values, [f"{v:g}" for v in values])
                axs[i, j].xaxis.set_minor_locator(plt.NullLocator())
        if categories is not None:
            axs[1, j].set_xticks(range(len(categories)), categories, rotation=30, ha="right")
    for i, (_, label) in enumerate(ROWS):
        axs[i, 0].set_ylabel(label)
    if series:
        axs[0, 0].legend(loc="best")
    fig.suptitle(f"sweep {frame['sweep'].iloc[0]}: exponents against {_axis_name(x)} "
                 f"(dashed: D, shaded: D ± {REACH:g})" if len(frame) else "empty sweep")
    save(fig, outs)
