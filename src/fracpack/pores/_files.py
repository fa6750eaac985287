"""File-level pore work: a packing to its pores and parameters, a case's pores files to a summary.

The one part of :mod:`fracpack.pores` that reads files or packing objects; the
science modules (:mod:`.pixels`, :mod:`.exact`, :mod:`.metrics`) take arrays. It is
meant to move into the stage layer.
"""

from __future__ import annotations

import numpy as np

from ..disks import ConfigError, check_range
from ..stats import trial_mean
from .exact import exact_pores
from .metrics import CURVE_POINTS, PARAMETERS, distributions, pore_parameters, pore_set
from .pixels import find_pores

#: packing attributes copied into the pores file (labels for tables and plots)
COPIED_ATTRS = ("protocol", "bc", "D", "ratio", "N", "m", "seed", "trial")
#: packing attributes copied into a case summary besides: the protocol's options,
#: for its label in Table II (:func:`fracpack.tables.protocol_label`)
LABEL_ATTRS = ("placement", "trim")


def _fit_range(rng, name):
    """A user's D_p or D_c fit range (lo, hi or None) in units of a, checked as numbers.

    Whether it then holds enough radii depends on the pores found, so that is
    not an error but a "no range" result (:func:`pore_parameters`).
    """
    if rng is None:
        return None
    lo, hi = rng
    lo = check_range(f"{name}[0]", lo, 0.0, np.inf)
    if hi is None:
        return lo, None
    hi = check_range(f"{name}[1]", hi, lo, np.inf)
    return lo, hi


def analyse_packing(packing, *, pixels: int = 2048, neighbourhood: int = 8,
                    count: str = "pixels", p_range=None, c_range=None, exact: bool = False):
    """Pores and parameters of a :class:`fracpack.io.Packing`.

    Parameters
    ----------
    packing : fracpack.io.Packing
    pixels, neighbourhood, count
        See :func:`find_pores`; ignored when ``exact``.
    p_range, c_range : (float, float or None), optional
        Fit ranges of D_p and D_c in units of a; None as the upper end takes
        the default of :func:`pore_parameters` for it.
    exact : bool
        Use :func:`exact_pores` (either bc) instead of the pixels.

    Returns
    -------
    pores : PoreSet
    attrs : dict
        The pores-file attributes: PoreSet attrs, parameters, a, R and the
        packing's labels.
    """
    p_range = _fit_range(p_range, "p_range")
    c_range = _fit_range(c_range, "c_range")
    radii = packing.radii
    if exact:
        ex = exact_pores(packing.positions, radii, packing.bc)
        c, r = ex.pores()
        ps = pore_set(c, r, radii, bc=packing.bc, count="exact")
    else:
        ps = find_pores(packing.positions, radii, packing.bc, pixels, neighbourhood, count)
    a, R = float(radii.min()), float(radii.max())
    par = pore_parameters(ps, radii, p_range=p_range, c_range=c_range)
    attrs = {k: packing.attrs[k] for k in COPIED_ATTRS if k in packing.attrs}
    attrs.update(ps.attrs())
    attrs.update(par)
    attrs.update(a=a, R=R, exact=bool(exact))
    return ps, attrs


def summarize(pore_files, packing_files) -> tuple[dict, dict]:
    """Trial means and standard errors of one case's pore parameters.

    Parameters
    ----------
    pore_files, packing_files : sequences of paths, one per trial, same order

    Returns
    -------
    datasets : dict
        ``trial_<param>`` (T,) per-trial values, ``r_over_a`` (CURVE_POINTS,),
        ``Np`` and ``Nc`` (T, CURVE_POINTS) per-trial N_p and N + N_p.
    attrs : dict
        ``<param>`` trial mean and ``<param>_sem`` its standard error, by
        :func:`fracpack.stats.trial_mean` (NaN for one trial; a parameter
        NaN in any trial, e.g. a D_p without a fit range, is NaN), for every
        parameter; ``trials``; the labels of the first trial, and of its
        packing those that name the protocol's options (``LABEL_ATTRS``).
    """
    from ..io import PORES, Attr, read_h5, read_packing

    layout = PORES.with_attrs(*(Attr(k, "number") for k in PARAMETERS))

    if len(pore_files) != len(packing_files) or not pore_files:
        raise ConfigError("summarize needs one packing per pores file, at least one")
    rows, Np, Nc = [], [], []
    first = None
    for pf, kf in zip(pore_files, packing_files):
        data, attrs = read_h5(pf, layout)
        packing = read_packing(kf)
        radii = packing.radii
        if first is None:
            first = attrs
            labels = {k: packing.attrs[k] for k in LABEL_ATTRS if k in packing.attrs}
            eps_over_a = 1.0 / (attrs["pixels"] * attrs["a"]) if attrs["pixels"] else 1.0
            r_over_a = np.geomspace(0.5 * min(1.0, eps_over_a), 2.0 * attrs["R"] / attrs["a"],
                                    CURVE_POINTS)
        rows.append([float(attrs[k]) for k in PARAMETERS])
        n_p, n_c = distributions(data["radii"], attrs["F_p"], radii, r_over_a * attrs["a"])
        Np.append(n_p)
        Nc.append(n_c)
    rows = np.array(rows)
    mean, sem = trial_mean(rows)
    out_attrs = {k: first[k] for k in COPIED_ATTRS + ("pixels", "neighbourhood", "count", "a", "R",
                                                      "p_lo", "p_hi", "c_lo", "c_hi")
                 if k in first}
    out_attrs.update(labels, trials=len(rows))
    for k, m, s in zip(PARAMETERS, mean, sem):
        out_attrs[k] = float(m)
        out_attrs[k + "_sem"] = float(s)
    datasets = {f"trial_{k}": rows[:, i] for i, k in enumerate(PARAMETERS)}
    datasets.update(r_over_a=r_over_a, Np=np.array(Np), Nc=np.array(Nc))
    return datasets, out_attrs
