"""Pore sets, their distributions and the section 6 pore parameters.

Normalisation and parameters (section 6): ``S_pcov = pi * sum r_p**2``,
``F_p = S_pcov / (1 - phi)``, ``N_p(r) = #{r_p >= r} / F_p``,
``d = 2 (1 - phi) / L_tot`` with ``L_tot = 2 pi sum r_i``,
``<r>_p = sum r_p**3 / sum r_p**2``, ``S_d = sum_{r_p > d} r_p**2 / sum r_p**2``,
D_p and D_c the negative log-log slopes of N_p and N + N_p over r >= a,
reported only where the distribution is a power law over the fit range
(:func:`exponent_fit`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..fit import MIN_POINTS, NoRange, power_law_fit

log = logging.getLogger(__name__)

#: the parameters a pores file and a case summary carry (numbers)
PARAMETERS = ("phi", "S_pcov", "F_p", "d", "d_over_a", "Np_d", "mean_rp_over_d", "S_d",
              "D_p", "D_p_err", "D_c", "D_c_err", "K", "D_p_spread", "D_c_spread",
              "D_c_disks")
#: what a D_p or D_c fit is (:func:`exponent_fit`): a power law over its range; a range too
#: short for a fit; a range where the distribution is not a power law (e.g. a plateau and a
#: cutoff); for D_c, a power law whose slope is that of the disks' N(r) alone
FIT_POWER_LAW, FIT_SHORT, FIT_CURVED, FIT_DISKS = ("power law", "short range",
                                                   "not a power law", "disks' D")
#: the statuses, in the order a case summary takes them from its trials (the first that
#: any trial has: one trial without a range makes the case's exponent NaN)
FIT_STATUSES = (FIT_SHORT, FIT_CURVED, FIT_DISKS, FIT_POWER_LAW)
#: the string attributes of a pores file and a case summary: the statuses of the two fits
FIT_STATUS_KEYS = ("D_p_fit", "D_c_fit")
#: r/a grid of the stored distributions (per-case summaries, figures)
CURVE_POINTS = 120


def _check_disks(positions, radii):
    """Positions (N, 2) and radii (N,) as contiguous float64, finite, radii in (0, 0.5)."""
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] != 2 or radii.shape != (positions.shape[0],):
        raise ConfigError(f"positions must have shape (N, 2) and radii (N,), got "
                          f"{positions.shape} and {radii.shape}")
    if radii.size and (not np.all(np.isfinite(radii)) or radii.min() <= 0 or radii.max() >= 0.5):
        raise ConfigError("radii must be finite and in the range (0, 0.5) box units")
    if positions.size and not np.all(np.isfinite(positions)):
        raise ConfigError("positions must be finite")
    return positions, radii


# ----------------------------------------------------------------------------
# pore sets and their normalisation
# ----------------------------------------------------------------------------

@dataclass
class PoreSet:
    """Pore disks of a packing and their normalisation.

    Attributes
    ----------
    centers : ndarray, shape (K, 2)
        Pore centres in the unit square (box units).
    radii : ndarray, shape (K,)
        Pore radii in box units, before normalisation.
    phi : float
        Packing fraction of the disks, pi * sum r_i**2.
    S_pcov : float
        pi * sum(radii**2), the area the pore disks cover (with overlaps).
    F_p : float
        S_pcov / (1 - phi).
    d : float
        2 (1 - phi) / L_tot, L_tot = 2 pi sum r_i (box units).
    pixels : int
        Raster edge P (0 for the exact continuum pores).
    neighbourhood : int
        8 or 4 (0 for the exact continuum pores).
    bc : str
    reading : str
        "pixels", "islands" or "sequential" (see :func:`.pixels.erosion_pores`),
        "exact" for the continuum pores (written as the pores file's ``count``).
    """

    centers: np.ndarray
    radii: np.ndarray
    phi: float
    S_pcov: float
    F_p: float
    d: float
    pixels: int
    neighbourhood: int
    bc: str
    reading: str = "pixels"

    def attrs(self) -> dict:
        return {"pixels": self.pixels, "F_p": self.F_p, "S_pcov": self.S_pcov,
                "d": self.d, "phi": self.phi, "neighbourhood": self.neighbourhood,
                "bc": self.bc, "count": self.reading, "K": len(self.radii)}


def covered_area(radii) -> float:
    """pi * sum r**2: the area disks of these radii cover, overlaps counted (box units)."""
    return float(np.pi * np.sum(np.asarray(radii, dtype=np.float64) ** 2))


def packing_fraction(disk_radii) -> float:
    """phi of disjoint disks in the unit square, checked to lie in (0, 1)."""
    phi = covered_area(disk_radii)
    if not 0.0 < phi < 1.0:
        raise ConfigError(f"phi = {phi} of the disks is outside the allowed range (0, 1)")
    return phi


def mean_gap(radii) -> float:
    """d = 2 (1 - phi) / L_tot: the mean width of the pore space (box units)."""
    radii = np.asarray(radii, dtype=np.float64)
    return 2.0 * (1.0 - covered_area(radii)) / (2.0 * np.pi * float(np.sum(radii)))


def pore_set(centers, radii, disk_radii, *, pixels=0, neighbourhood=0, bc="periodic",
             reading="exact") -> PoreSet:
    """Wrap pore disks with the normalisation of section 6.

    Parameters
    ----------
    centers : ndarray, shape (K, 2)
    radii : ndarray, shape (K,)
        Pore disks, box units.
    disk_radii : ndarray, shape (N,)
        Radii of the packed disks (they give phi and d).
    """
    disk_radii = np.asarray(disk_radii, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    phi = packing_fraction(disk_radii)
    S_pcov = covered_area(radii)
    return PoreSet(centers=np.asarray(centers, dtype=np.float64).reshape(-1, 2), radii=radii,
                   phi=phi, S_pcov=S_pcov, F_p=S_pcov / (1.0 - phi), d=mean_gap(disk_radii),
                   pixels=int(pixels), neighbourhood=int(neighbourhood), bc=bc, reading=reading)


# ----------------------------------------------------------------------------
# distributions and parameters
# ----------------------------------------------------------------------------

def cumulative_count(values, r) -> np.ndarray:
    """#{values >= r} for each r (shape of r)."""
    v = np.sort(np.asarray(values, dtype=np.float64))
    r = np.asarray(r, dtype=np.float64)
    return (v.size - np.searchsorted(v, r, side="left")).astype(np.float64)


def pore_distribution(pores: PoreSet, r) -> np.ndarray:
    """N_p(r) = #{r_p >= r} / F_p, shape of ``r`` (box units)."""
    return cumulative_count(pores.radii, r) / pores.F_p


def combined_distribution(pores: PoreSet, disk_radii, r) -> np.ndarray:
    """N(r) + N_p(r), shape of ``r`` (box units)."""
    return cumulative_count(disk_radii, r) + pore_distribution(pores, r)


#: most points per fit; fewer distinct radii are all used
FIT_POINTS = 100
#: a D_p or D_c fit needs its points to span at least this factor in r ...
FIT_MIN_SPAN = 4.0
#: ... and to hold at least this many distinct radii; else it has no range
FIT_MIN_RADII = 10
#: the default upper end of the D_p fit: the radius of this many-th largest pore
FIT_TOP_COUNT = 10
#: the local slopes of a fit are those over this many equal parts of its range (in log r) ...
SLOPE_PARTS = 3
#: ... and the fit is a power law when they spread by at most this fraction of its slope
MAX_SLOPE_SPREAD = 1.0
#: D_c restates the disks' own D when it differs from the slope of N(r) alone by less
DISKS_TOLERANCE = 0.005


def _fit_points(values, lo, hi):
    """Where to evaluate a cumulative distribution for a log-log fit over [lo, hi].

    At its own distinct values in the range (the steps of a staircase, e.g.
    pixel radii n/P), thinned to ``FIT_POINTS`` log-spaced ones; empty for a
    range with no finite upper end.
    """
    v = np.unique(values[(values >= lo) & (values <= hi)])
    if v.size > FIT_POINTS:
        keep = np.searchsorted(v, np.geomspace(v[0], v[-1], FIT_POINTS)).clip(0, v.size - 1)
        v = v[np.unique(keep)]
    return v


def slope_spread(r, y, slope) -> float:
    """(max - min) / |slope| of the local log-log slopes of y(r) over ``SLOPE_PARTS`` parts.

    The parts divide [r[0], r[-1]] into equal factors (each closed, so
    neighbours share a boundary point); each local slope is the least-squares
    slope over the points of its part. NaN when a part holds fewer than
    :data:`fracpack.fit.MIN_POINTS` points (the spread cannot be told).

    Parameters
    ----------
    r, y : ndarray, shape (n,)
        Increasing r > 0 and y > 0 (the fit points).
    slope : float
        The slope of the fit over all points.
    """
    edges = np.geomspace(r[0], r[-1], SLOPE_PARTS + 1)
    local = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        part = (r >= lo * (1 - 1e-12)) & (r <= hi * (1 + 1e-12))
        if part.sum() < MIN_POINTS:
            return float("nan")
        local.append(power_law_fit(r[part], y[part]).slope)
    return float((max(local) - min(local)) / abs(slope))


@dataclass(frozen=True)
class PoreExponent:
    """A D_p or D_c fit (:func:`exponent_fit`).

    Attributes
    ----------
    D, err : float
        The exponent (minus the slope) and the standard error of the slope;
        NaN unless ``status`` is :data:`FIT_POWER_LAW` or :data:`FIT_DISKS`.
    status : str
        One of :data:`FIT_STATUSES`.
    spread : float
        :func:`slope_spread` of the fit points (NaN without a fit).
    D_disks : float
        Minus the slope of the disks' N(r) alone over the same points (D_c
        only; NaN otherwise).
    reason : str
        Why a fit has no range ("" where it has one).
    """

    D: float
    err: float
    status: str
    spread: float
    D_disks: float = float("nan")
    reason: str = ""


def exponent_fit(values, distribution, lo, hi, name, *, disks=None) -> PoreExponent:
    """Log-log fit of a cumulative distribution over [lo, hi] (box units), tested.

    Evaluated at the distinct ``values`` in the range (see ``_fit_points``).
    Reported (``status`` :data:`FIT_POWER_LAW`) only when the distribution is
    a power law over the range: the points span a factor ``FIT_MIN_SPAN`` and
    number at least ``FIT_MIN_RADII`` (else :data:`FIT_SHORT`), and the local
    slopes over the range's thirds spread by at most ``MAX_SLOPE_SPREAD``
    times the slope (:func:`slope_spread`; else :data:`FIT_CURVED`: a plateau
    and a cutoff spreads by 2-5, a sampled power law by less than 1). With
    ``disks``, a fit whose slope is within ``DISKS_TOLERANCE`` of the disks'
    own over the same points is :data:`FIT_DISKS` (reported, and said to be
    the disks' D).

    Parameters
    ----------
    values : ndarray, shape (n,)
        The radii the distribution counts (box units).
    distribution : callable
        r (box units) -> the distribution at r, same shape.
    lo, hi : float
        The fit range, box units (hi NaN: no range).
    name : str
        Named in the reason of a range without a fit.
    disks : callable, optional
        r -> the disks' own N(r) (for D_c).
    """
    nan = float("nan")
    r = _fit_points(values, lo, hi)
    y = distribution(r)
    res = power_law_fit(r, y, name=name, min_points=FIT_MIN_RADII, min_span=FIT_MIN_SPAN,
                        no_range="result")
    if isinstance(res, NoRange):
        return PoreExponent(nan, nan, FIT_SHORT, nan, reason=res.reason)
    spread = slope_spread(r, y, res.slope)
    if not spread <= MAX_SLOPE_SPREAD:
        why = ("a third of it holds fewer than 3 radii" if np.isnan(spread) else
               f"its local slopes spread by {spread:.2f} times the slope, more than "
               f"{MAX_SLOPE_SPREAD:g}")
        return PoreExponent(nan, nan, FIT_SHORT if np.isnan(spread) else FIT_CURVED, spread,
                            reason=f"{name} = [{lo:g}, {hi:g}]: not a power law: {why}")
    if disks is None:
        return PoreExponent(-res.slope, res.stderr, FIT_POWER_LAW, spread)
    D_disks = -power_law_fit(r, disks(r)).slope
    status = FIT_DISKS if abs(-res.slope - D_disks) < DISKS_TOLERANCE else FIT_POWER_LAW
    return PoreExponent(-res.slope, res.stderr, status, spread, D_disks)


def case_status(statuses) -> str:
    """The status of a case's exponent from its trials': the first of :data:`FIT_STATUSES`
    that any trial has."""
    have = set(statuses)
    unknown = have - set(FIT_STATUSES)
    if unknown:
        raise ConfigError(f"fit status {sorted(unknown)} is not one of {FIT_STATUSES}")
    return next(s for s in FIT_STATUSES if s in have)


def pore_parameters(pores: PoreSet, disk_radii, *, p_range=None, c_range=None) -> dict:
    """The section 6 parameters of one pore set.

    Parameters
    ----------
    pores : PoreSet
    disk_radii : ndarray, shape (N,)
        Radii of the packed disks (box units); a = min, R = max.
    p_range, c_range : (float, float or None), optional
        Fit ranges of D_p and D_c in units of a (r/a). Defaults, also for an
        upper end None: D_p over [1, r_top/a] with r_top the radius of the
        ``FIT_TOP_COUNT``-th largest pore; D_c over [1, R/a].

    Returns
    -------
    dict
        ``phi, S_pcov, F_p, d`` (box units), ``d_over_a``, ``Np_d`` (N_p(d)),
        ``mean_rp_over_d`` (<r>_p / d), ``S_d``, ``D_p, D_p_err, D_c, D_c_err``
        (errors: standard errors of the slopes), ``K`` (pore disks) and the
        fit ranges asked for (``p_lo, p_hi, c_lo, c_hi`` in units of a). A
        fit is evaluated at the distinct radii in its range (pixel radii are
        a staircase) and is reported only when the distribution is a power
        law there (:func:`exponent_fit`): these span at least a factor
        ``FIT_MIN_SPAN`` (4), number at least ``FIT_MIN_RADII`` (10), and
        the local slopes over the range's thirds spread by at most
        ``MAX_SLOPE_SPREAD`` times the slope; otherwise it has no range and
        its exponent and error are NaN, the one meaning of a NaN D_p or D_c
        (tables print "no range"). The thresholds: a cumulative count falls
        by only 4**D over a factor 4, and below it, on packings whose pores
        stop near 1.5-2 a (DT), a fit from a measures the cutoff, not a
        power law; a plateau and a cutoff over a longer range is not one
        either. ``D_p_fit`` and ``D_c_fit`` say which (:data:`FIT_STATUSES`;
        :data:`FIT_DISKS`: D_c is the disks' own slope ``D_c_disks`` to
        within ``DISKS_TOLERANCE``), ``D_p_spread`` and ``D_c_spread`` are
        the spreads of the local slopes (NaN without a fit).
    """
    disk_radii = np.asarray(disk_radii, dtype=np.float64)
    a, R = float(disk_radii.min()), float(disk_radii.max())
    rp = pores.radii
    d = pores.d
    w = rp**2
    out = {"phi": pores.phi, "S_pcov": pores.S_pcov, "F_p": pores.F_p, "d": d,
           "d_over_a": d / a, "K": int(rp.size),
           "Np_d": float(pore_distribution(pores, d)),
           "mean_rp_over_d": float(np.sum(rp**3) / np.sum(w)) / d if rp.size else float("nan"),
           "S_d": float(np.sum(w[rp > d]) / np.sum(w)) if rp.size else float("nan")}
    top = np.sort(rp)[-FIT_TOP_COUNT] if rp.size >= FIT_TOP_COUNT else float("nan")
    for key, rng, default_hi, fn, disks in (
            ("D_p", p_range, top / a, lambda r: pore_distribution(pores, r), None),
            ("D_c", c_range, R / a, lambda r: combined_distribution(pores, disk_radii, r),
             lambda r: cumulative_count(disk_radii, r))):
        lo, hi = (1.0, None) if rng is None else rng
        lo, hi = float(lo), float(default_hi if hi is None else hi)
        out[f"{key[-1]}_lo"], out[f"{key[-1]}_hi"] = lo, hi
        values = np.concatenate([rp, disk_radii]) if key == "D_c" else rp
        fit = exponent_fit(values, fn, a * lo, a * hi, f"{key} fit range (box units)",
                           disks=disks)
        if fit.reason:
            log.warning("%s is NaN (not reported): %s", key, fit.reason)
        out[key], out[key + "_err"] = fit.D, fit.err
        out[key + "_fit"], out[key + "_spread"] = fit.status, fit.spread
        if key == "D_c":
            out["D_c_disks"] = fit.D_disks
    return out



def distributions(pores_radii, F_p, disk_radii, r):
    """(N_p(r), N(r) + N_p(r)) for raw pore radii and F_p, shape of ``r``."""
    Np = cumulative_count(pores_radii, r) / F_p
    return Np, cumulative_count(disk_radii, r) + Np

