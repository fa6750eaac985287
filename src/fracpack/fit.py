"""Power-law exponents from curves: least-squares slopes in log-log over a range.

Conventions (docs/methods.md sections 5 and 7)
-----------------------------------------
A fit of y ~ x**slope uses the points with x_min <= x <= x_max (closed range)
and finite y > 0; it is ordinary least squares of ln y on ln x, and its error
is the standard error of the slope, sqrt(s^2 / sum (ln x - mean)^2) with s^2
the residual variance on n - 2 degrees of freedom. :func:`power_law_fit` is
the only fitter (pore exponents and the GAP strip's dimension use it too); a
range that allows no fit is an error naming the field when the user gave it,
an explicit :class:`NoRange` when the code derived it. alpha is minus the slope of
S(q), D_f the slope of M(r). Fit ranges of a case are given in units of the
largest radius R: q*R in [Rq_min, Rq_max] and r/R in [r_min/R, r_max/R]. The
spread of the per-trial slopes (:func:`fracpack.stats.trial_spread`, NaN
for one trial) is reported beside the error of the slope of the mean curve.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .stats import trial_spread
from .structure.curves import defined_q

log = logging.getLogger(__name__)

#: fewest distinct points a fit is ever made over (two always lie on a line)
MIN_POINTS = 3


@dataclass(frozen=True)
class PowerLawFit:
    """Result of :func:`power_law_fit`.

    Attributes
    ----------
    slope, stderr : float
        d ln y / d ln x and its standard error.
    intercept : float
        ln y at ln x = 0.
    n : int
        Points used.
    """

    slope: float
    stderr: float
    intercept: float
    n: int


@dataclass(frozen=True)
class NoRange:
    """A fit that was not made because its range does not allow one.

    Returned by :func:`power_law_fit` with ``no_range="result"`` for a range
    the code derived (not the user); tables print it as "no range".

    Attributes
    ----------
    reason : str
        What the range lacked, with the range and the field's name.
    """

    reason: str


def _range(name, lo, hi):
    try:
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be two numbers [min, max], got {lo!r}, {hi!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ConfigError(f"{name} = [{lo}, {hi}] must satisfy 0 < min < max < inf")
    return lo, hi


def power_law_fit(x, y, x_min=None, x_max=None, *, name="fit range", min_points=MIN_POINTS,
                  min_span=1.0, no_range="raise"):
    """Least-squares slope of ln y against ln x over x_min <= x <= x_max.

    The one log-log fitter of fracpack, with one rule for a range that does
    not allow a fit. The fit uses the usable points (x > 0, finite y > 0) in
    the closed range. The range must be two numbers 0 < min < max; it must lie
    within the span of the usable points (else a fit over part of it would be
    reported as the whole); it must hold at least ``min_points`` distinct
    usable x, and these must span at least a factor ``min_span``
    (max x / min x). When any of this fails, the outcome depends on where the
    range came from: from the user (``no_range="raise"``): a ConfigError
    naming ``name``; derived by the code (``no_range="result"``): a
    :class:`NoRange` saying why. Never a NaN, never a fit over two points.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Abscissa and values; points with x <= 0 or non-finite or non-positive
        y are skipped.
    x_min, x_max : float, optional
        Closed fit range in the units of ``x``; both None: the span of the
        usable points (for points the caller chose, e.g. the distinct radii
        of a cumulative count).
    name : str
        Field named in error messages and reasons.
    min_points : int
        Fewest distinct usable x in the range, at least :data:`MIN_POINTS`.
    min_span : float
        Smallest max x / min x of the points in the range, >= 1.
    no_range : {"raise", "result"}

    Returns
    -------
    PowerLawFit, or NoRange (only with ``no_range="result"``)

    Raises
    ------
    ConfigError
        With ``no_range="raise"``, if the range does not allow a fit (above).
    """
    if no_range not in ("raise", "result"):
        raise ValueError(f"no_range = {no_range!r}; choose 'raise' or 'result'")
    if int(min_points) < MIN_POINTS or not min_span >= 1.0:
        raise ValueError(f"min_points = {min_points} must be >= {MIN_POINTS} and "
                         f"min_span = {min_span} >= 1")
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1:
        raise ConfigError(f"x and y must be 1-d of equal length, got {x.shape} and {y.shape}")
    usable = np.isfinite(y) & (y > 0) & (x > 0)
    try:
        sel = _fit_selection(x, usable, x_min, x_max, name, int(min_points), min_span)
    except ConfigError as err:
        if no_range == "raise":
            raise
        return NoRange(str(err))
    # ordinary least squares of ln y on [ln x, 1]; the standard error from the
    # residual variance on n - 2 degrees of freedom
    lx, ly = np.log(x[sel]), np.log(y[sel])
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef = np.linalg.lstsq(A, ly, rcond=None)[0]
    n = lx.size
    resid = ly - A @ coef
    s2 = float(resid @ resid) / (n - 2)
    se = math.sqrt(s2 / float(np.sum((lx - lx.mean()) ** 2)))
    return PowerLawFit(slope=float(coef[0]), stderr=se, intercept=float(coef[1]), n=n)


def _fit_selection(x, usable, x_min, x_max, name, min_points, min_span):
    """Mask of the points to fit, or a ConfigError saying why the range allows no fit."""
    if not usable.any():
        raise ConfigError(f"{name}: no usable points (x > 0, finite y > 0)")
    x_lo, x_hi = x[usable].min(), x[usable].max()
    if x_min is None and x_max is None:
        lo, hi = x_lo, x_hi
    else:
        lo, hi = _range(name, x_min, x_max)
        # the grid ends are computed values: allow their rounding
        if lo < x_lo * (1 - 1e-9) or hi > x_hi * (1 + 1e-9):
            raise ConfigError(f"{name} = [{lo:g}, {hi:g}] is outside the usable data span "
                              f"[{x_lo:g}, {x_hi:g}]; extend the grid or narrow the range")
    sel = (x >= lo) & (x <= hi) & usable
    distinct = np.unique(x[sel])
    if distinct.size < min_points:
        raise ConfigError(f"{name} = [{lo:g}, {hi:g}] holds {distinct.size} usable points; "
                          f"at least {min_points} are needed")
    span = distinct[-1] / distinct[0]
    if span < min_span:
        raise ConfigError(f"{name} = [{lo:g}, {hi:g}]: its points span a factor {span:.3g}, "
                          f"less than {min_span:g}")
    return sel


def trial_slopes(x, ys, x_min, x_max, *, name="fit range") -> np.ndarray:
    """Slopes of each row of ``ys`` (shape (ntrials, n)) over the range; shape (ntrials,)."""
    ys = np.atleast_2d(np.asarray(ys, dtype=np.float64))
    return np.array([power_law_fit(x, row, x_min, x_max, name=name).slope for row in ys])


@dataclass(frozen=True)
class CaseExponents:
    """alpha from S_smooth(q) ~ q**-alpha and D_f from M(r) ~ r**D_f.

    Attributes
    ----------
    alpha, alpha_err, alpha_spread : float
        Exponent from the trial-mean curve, its standard error, and the
        standard deviation of the per-trial exponents (NaN for one trial).
    D_f, D_f_err, D_f_spread : float
        Likewise for M(r).
    qR_range, rR_range : tuple of float
        Fit ranges in units of R (q*R and r/R).
    n_q, n_r : int
        Grid points inside the ranges.
    """

    alpha: float
    alpha_err: float
    alpha_spread: float
    D_f: float
    D_f_err: float
    D_f_spread: float
    qR_range: tuple
    rR_range: tuple
    n_q: int
    n_r: int


def check_defined(qR, defined, fit_q, reason: str) -> int:
    """Refuse a fit range of S(q) that reaches beyond the q values where S is defined.

    A range must start and end within the defined span (from the first q where S has a
    value to the last); undefined q inside it (periodic shells between the first few
    lattice shells) are left out of the fit, and their count is returned for the
    caller to report.

    Parameters
    ----------
    qR : ndarray, shape (nq,)
        The grid, q*R.
    defined : ndarray of bool, shape (nq,)
        Where S has a value (``S_defined`` of a curves file).
    fit_q : (lo, hi)
        The fit range in q*R.
    reason : str
        Why S is undefined (the curves' ``S_undefined`` attribute).

    Returns
    -------
    int
        Undefined q values inside the range (left out of the fit).

    Raises
    ------
    ConfigError
        Naming the range, the defined span and why S is undefined beyond it.
    """
    qR = np.asarray(qR, dtype=np.float64)
    defined = np.asarray(defined, dtype=bool)
    lo, hi = _range("fit.q", *fit_q)
    if not defined.any():
        raise ConfigError(f"fit.q = [{lo:g}, {hi:g}]: S is undefined at every q ({reason})")
    first, last = qR[defined].min(), qR[defined].max()
    if lo < first * (1 - 1e-9) or hi > last * (1 + 1e-9):
        raise ConfigError(f"fit.q = [{lo:g}, {hi:g}] reaches q where S is undefined ({reason}): "
                          f"S is defined from q*R = {first:.4g} to {last:.4g}")
    return int(np.sum(~defined & (qR >= lo) & (qR <= hi)))


def case_exponents(q, S_mean, S_trials, r, M_mean, M_trials, R, fit_q, fit_r, *,
                   S_defined=None, undefined_reason="S undefined") -> CaseExponents:
    """Exponents of one case from its averaged and per-trial curves.

    Parameters
    ----------
    q : ndarray, shape (nq,)
        1/box.
    S_mean : ndarray, shape (nq,)
        Trial mean of the smoothed S(q).
    S_trials : ndarray, shape (ntrials, nq)
        Per-trial smoothed S(q).
    r : ndarray, shape (nr,)
        Box units.
    M_mean, M_trials : ndarray, shapes (nr,) and (ntrials, nr)
    R : float
        Largest radius, box units.
    fit_q : (Rq_min, Rq_max)
        q range in units of 1/R.
    fit_r : (r_min/R, r_max/R)
        r range in units of R.
    S_defined : ndarray of bool, shape (nq,), optional
        Where S has a value; a q range reaching beyond the defined span is refused
        and undefined q inside it are left out with a warning (:func:`check_defined`,
        with ``undefined_reason``).

    Returns
    -------
    CaseExponents
    """
    R = float(R)
    if not (np.isfinite(R) and R > 0):
        raise ConfigError(f"R = {R!r} must be > 0")
    qlo, qhi = _range("fit.q", *fit_q)
    rlo, rhi = _range("fit.r", *fit_r)
    qR = np.asarray(q, dtype=np.float64) * R
    rR = np.asarray(r, dtype=np.float64) / R
    if S_defined is not None:
        skipped = check_defined(qR, S_defined, (qlo, qhi), undefined_reason)
        if skipped:
            log.warning("fit.q = [%g, %g]: %d q values where S is undefined are left out of "
                        "the fit (%s)", qlo, qhi, skipped, undefined_reason)
    fs = power_law_fit(qR, S_mean, qlo, qhi, name="fit.q")
    fm = power_law_fit(rR, M_mean, rlo, rhi, name="fit.r")
    sa = trial_slopes(qR, S_trials, qlo, qhi, name="fit.q")
    sm = trial_slopes(rR, M_trials, rlo, rhi, name="fit.r")
    return CaseExponents(alpha=-fs.slope, alpha_err=fs.stderr,
                         alpha_spread=float(trial_spread(sa)),
                         D_f=fm.slope, D_f_err=fm.stderr, D_f_spread=float(trial_spread(sm)),
                         qR_range=(qlo, qhi), rR_range=(rlo, rhi), n_q=fs.n, n_r=fm.n)


def curves_exponents(data: dict, attrs: dict) -> CaseExponents:
    """Exponents of one case from its curves file (``fracpack average``'s output).

    Parameters
    ----------
    data : dict
        The file's datasets: ``q``, ``S_smooth``, ``S_smooth_trials``, ``r``, ``M``,
        ``M_trials`` and, where written, ``S_defined``.
    attrs : dict
        Its attributes: ``R``, the fit ranges ``fit_q`` and ``fit_r``, and
        ``S_undefined`` (why S has no value at some q) where written.

    Raises
    ------
    ConfigError
        If the file has no fit ranges, or a range holds too few grid points
        (:func:`case_exponents`).
    """
    for key in ("fit_q", "fit_r"):
        if key not in attrs:
            raise ConfigError(f"curves file has no {key} attribute "
                              f"(set fit: {{q: [..], r: [..]}} for the case)")
    return case_exponents(data["q"], data["S_smooth"], data["S_smooth_trials"], data["r"],
                          data["M"], data["M_trials"], float(attrs["R"]),
                          tuple(np.ravel(attrs["fit_q"])), tuple(np.ravel(attrs["fit_r"])),
                          S_defined=defined_q(data),
                          undefined_reason=str(attrs.get("S_undefined", "S is NaN")))
