"""Pore sets, their distributions and the section 6 pore parameters.

Normalisation and parameters (section 6): ``S_pcov = pi * sum r_p**2``,
``F_p = S_pcov / (1 - phi)``, ``N_p(r) = #{r_p >= r} / F_p``,
``d = 2 (1 - phi) / L_tot`` with ``L_tot = 2 pi sum r_i``,
``<r>_p = sum r_p**3 / sum r_p**2``, ``S_d = sum_{r_p > d} r_p**2 / sum r_p**2``,
D_p and D_c the negative log-log slopes of N_p and N + N_p over r >= a.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..disks import ConfigError

#: the parameters a pores file and a case summary carry
PARAMETERS = ("phi", "S_pcov", "F_p", "d", "d_over_a", "Np_d", "mean_rp_over_d", "S_d",
              "D_p", "D_p_err", "D_c", "D_c_err", "K")
#: r/a grid of the stored distributions (per-case summaries, figures)
CURVE_POINTS = 120


def _check_disks(positions, radii):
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
# pores of a packing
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
    count : str
        "pixels" or "islands" (see :func:`erosion_pores`), "exact" for
        the continuum pores.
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
    count: str = "pixels"

    def attrs(self) -> dict:
        return {"pixels": self.pixels, "F_p": self.F_p, "S_pcov": self.S_pcov,
                "d": self.d, "phi": self.phi, "neighbourhood": self.neighbourhood,
                "bc": self.bc, "count": self.count, "K": len(self.radii)}


def mean_gap(radii) -> float:
    """d = 2 (1 - phi) / L_tot: the mean width of the pore space (box units)."""
    radii = np.asarray(radii, dtype=np.float64)
    phi = float(np.pi * np.sum(radii**2))
    return 2.0 * (1.0 - phi) / (2.0 * np.pi * float(np.sum(radii)))


def pore_set(centers, radii, disk_radii, *, pixels=0, neighbourhood=0, bc="periodic",
             count="exact") -> PoreSet:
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
    phi = float(np.pi * np.sum(disk_radii**2))
    if not 0.0 < phi < 1.0:
        raise ConfigError(f"phi = {phi} of the disks is outside the allowed range (0, 1)")
    S_pcov = float(np.pi * np.sum(radii**2))
    return PoreSet(centers=np.asarray(centers, dtype=np.float64).reshape(-1, 2), radii=radii,
                   phi=phi, S_pcov=S_pcov, F_p=S_pcov / (1.0 - phi), d=mean_gap(disk_radii),
                   pixels=int(pixels), neighbourhood=int(neighbourhood), bc=bc, count=count)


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


def loglog_slope(x, y):
    """Least-squares slope of log y on log x and its standard error.

    Points with y <= 0 are dropped; fewer than 3 points give (nan, nan).
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 3:
        return float("nan"), float("nan")
    lx, ly = np.log(x[ok]), np.log(y[ok])
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef = np.linalg.lstsq(A, ly, rcond=None)[0]
    n = lx.size
    resid = ly - A @ coef
    s2 = float(resid @ resid) / (n - 2)
    se = math.sqrt(s2 / float(np.sum((lx - lx.mean()) ** 2)))
    return float(coef[0]), se


#: most points per fit; fewer distinct radii are all used
FIT_POINTS = 100
#: a fit range must span at least this factor in r, else the exponent is NaN
FIT_MIN_SPAN = 2.0


def _fit_points(values, lo, hi):
    """Where to evaluate a cumulative distribution for a log-log fit over [lo, hi].

    At its own distinct values (the steps of a staircase, e.g. pixel radii
    n/P), thinned to ``FIT_POINTS`` log-spaced ones; empty when the range
    spans less than ``FIT_MIN_SPAN``.
    """
    if not (np.isfinite(hi) and lo > 0 and hi >= FIT_MIN_SPAN * lo):
        return np.empty(0)
    v = np.unique(values[(values >= lo) & (values <= hi)])
    if v.size > FIT_POINTS:
        keep = np.searchsorted(v, np.geomspace(v[0], v[-1], FIT_POINTS)).clip(0, v.size - 1)
        v = v[np.unique(keep)]
    return v
#: the default upper end of the D_p fit: the radius of this many-th largest pore
FIT_TOP_COUNT = 10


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
        fit ranges used (``p_lo, p_hi, c_lo, c_hi`` in units of a). A fit
        is evaluated at the distinct radii in its range (pixel radii are a
        staircase) and is NaN when the range spans less than a factor
        ``FIT_MIN_SPAN`` or holds fewer than 3 distinct radii.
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
        r = _fit_points(np.concatenate([rp, disk_radii]) if key == "D_c" else rp, a * lo, a * hi)
        slope, err = loglog_slope(r, fn(r)) if r.size else (float("nan"), float("nan"))
        out[key], out[key + "_err"] = -slope, err
    return out



def distributions(pores_radii, F_p, disk_radii, r):
    """(N_p(r), N(r) + N_p(r)) for raw pore radii and F_p, shape of ``r``."""
    Np = cumulative_count(pores_radii, r) / F_p
    return Np, cumulative_count(disk_radii, r) + Np

