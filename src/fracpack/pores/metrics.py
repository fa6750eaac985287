"""Pore sets, their distributions and the section 6 pore parameters.

Normalisation and parameters (section 6): ``S_pcov = pi * sum r_p**2``,
``F_p = S_pcov / (1 - phi)``, ``N_p(r) = #{r_p >= r} / F_p``,
``d = 2 (1 - phi) / L_tot`` with ``L_tot = 2 pi sum r_i``,
``<r>_p = sum r_p**3 / sum r_p**2``, ``S_d = sum_{r_p > d} r_p**2 / sum r_p**2``,
D_p and D_c the negative log-log slopes of N_p and N + N_p over r >= a.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..fit import NoRange, PowerLawFit, power_law_fit

log = logging.getLogger(__name__)

#: the parameters a pores file and a case summary carry
PARAMETERS = ("phi", "S_pcov", "F_p", "d", "d_over_a", "Np_d", "mean_rp_over_d", "S_d",
              "D_p", "D_p_err", "D_c", "D_c_err", "K")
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


def exponent_fit(values, distribution, lo, hi, name) -> PowerLawFit | NoRange:
    """Log-log fit of a cumulative distribution over [lo, hi] (box units).

    Evaluated at the distinct ``values`` in the range (see ``_fit_points``);
    no range (:class:`fracpack.fit.NoRange`) unless those points span a factor
    ``FIT_MIN_SPAN`` and number at least ``FIT_MIN_RADII``.

    Parameters
    ----------
    values : ndarray, shape (n,)
        The radii the distribution counts (box units).
    distribution : callable
        r (box units) -> the distribution at r, same shape.
    lo, hi : float
        The fit range, box units (hi NaN: no range).
    name : str
        Named in the reason of a NoRange.
    """
    r = _fit_points(values, lo, hi)
    return power_law_fit(r, distribution(r), name=name, min_points=FIT_MIN_RADII,
                         min_span=FIT_MIN_SPAN, no_range="result")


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
        a staircase) and is reported only when these span at least a factor
        ``FIT_MIN_SPAN`` (4) and number at least ``FIT_MIN_RADII`` (10);
        otherwise it has no range and its exponent and error are NaN, the
        one meaning of a NaN D_p or D_c (tables print "no range"). The
        thresholds: a cumulative count falls by only 4**D over a factor 4,
        and below it, on packings whose pores stop near 1.5-2 a (DT), a fit
        from a measures the cutoff, not a power law.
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
    for key, rng, default_hi, fn in (
            ("D_p", p_range, top / a, lambda r: pore_distribution(pores, r)),
            ("D_c", c_range, R / a, lambda r: combined_distribution(pores, disk_radii, r))):
        lo, hi = (1.0, None) if rng is None else rng
        lo, hi = float(lo), float(default_hi if hi is None else hi)
        out[f"{key[-1]}_lo"], out[f"{key[-1]}_hi"] = lo, hi
        values = np.concatenate([rp, disk_radii]) if key == "D_c" else rp
        res = exponent_fit(values, fn, a * lo, a * hi, f"{key} fit range (box units)")
        if isinstance(res, NoRange):
            log.warning("%s is NaN (not reported): its fit range allows no fit: %s", key,
                        res.reason)
            slope, err = float("nan"), float("nan")
        else:
            slope, err = res.slope, res.stderr
        out[key], out[key + "_err"] = -slope, err
    return out



def distributions(pores_radii, F_p, disk_radii, r):
    """(N_p(r), N(r) + N_p(r)) for raw pore radii and F_p, shape of ``r``."""
    Np = cumulative_count(pores_radii, r) / F_p
    return Np, cumulative_count(disk_radii, r) + Np

