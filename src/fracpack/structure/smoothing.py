"""Log-normal smoothing of S(q) (docs/methods.md section 5).

S_smooth is S averaged with the log-normal weight of mean 1 and relative width
sigma_r (Gauss-Hermite in ln x, :func:`lognormal_smooth`); the study's widths are 0.2
for random packings and 0.25 for the Apollonian one (:func:`default_sigma_r`).
sigma_r's range (0 < sigma_r < 10) is checked where the settings are built
(:class:`fracpack.settings.StructureSettings`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from .grids import check_grid

SIGMA_R = {"gap": 0.25}
SIGMA_R_RANDOM = 0.2


def default_sigma_r(protocol: str) -> float:
    """The study's smoothing width for a packing of ``protocol`` (its ``protocol`` attribute)."""
    return SIGMA_R.get(protocol, SIGMA_R_RANDOM)


def lognormal_nodes(sigma_r: float, order: int = 24):
    """Gauss-Hermite nodes x_i and weights w_i of the log-normal weight p(x).

    p(x) has mean 1 and relative standard deviation ``sigma_r``
    (s^2 = ln(1 + sigma_r^2), ln x ~ Normal(-s^2/2, s^2)), so that
    integral p(x) f(x) dx ~= sum_i w_i f(x_i).

    Returns
    -------
    x, w : ndarray, shape (order,)
    """
    if int(order) != order or order < 2:
        raise ConfigError(f"order = {order!r} must be an integer >= 2")
    s = math.sqrt(math.log1p(float(sigma_r) ** 2))
    t, w = np.polynomial.hermite.hermgauss(int(order))
    return np.exp(math.sqrt(2.0) * s * t - 0.5 * s * s), w / math.sqrt(math.pi)


def lognormal_smooth(q, S, sigma_r: float, order: int | None = None) -> np.ndarray:
    """S_s(q) = integral p(x) S(q x) dx (docs/methods.md section 5).

    S(q x) between grid points is interpolated linearly in S against ln q. The
    smoothing is then linear in S (it commutes with the mean over trials) and
    unbiased for noisy S: a periodic shell holding a few lattice vectors has
    exponentially distributed |rho_q|^2, whose logarithm is biased low, so
    interpolating ln S would lower S where shells are thin (low q) and the
    fitted alpha with it. On a log-spaced grid the interpolation error of a
    power law is the same factor at every q (about (dlnq alpha)^2 / 8), so the
    exponent is kept exactly. S of a finite packing fluctuates from one grid q
    to the next (on the scale 2 pi / box), so the Gauss-Hermite rule must
    sample the interpolant about as densely as the grid, not just resolve the
    smooth weight: by default its order is (pi s / dlnq)^2 (node spacing in
    ln q about the grid spacing dlnq), between 24 and 250. Beyond the grid the
    end values are held, so the
    first and last points within a factor ~exp(3 s) of the grid ends feel the
    extrapolation (:func:`fracpack.structure.curves.analyse` pads the low end of the grid; at the top of
    the default grid S ~ 1 and holding the end value is what a padding gives).

    Parameters
    ----------
    q : ndarray, shape (nq,)
        Strictly increasing, > 0.
    S : ndarray, shape (nq,) or (..., nq)
        Positive values (NaNs are skipped in the interpolation).
    sigma_r : float
        Relative width of the weight, 0 < sigma_r < 10.
    order : int, optional
        Gauss-Hermite order (default: from the grid spacing, see above).

    Returns
    -------
    ndarray, same shape as ``S``
    """
    q = check_grid("q", q, 0.0)
    S = np.asarray(S, dtype=np.float64)
    if order is None:
        s = math.sqrt(math.log1p(float(sigma_r) ** 2))
        dl = math.log(q[-1] / q[0]) / max(q.size - 1, 1)
        order = int(min(250, max(24, math.ceil((math.pi * s / dl) ** 2)))) if dl > 0 else 24
    x, w = lognormal_nodes(sigma_r, order)
    lq = np.log(q)
    out = np.empty_like(S)
    for idx in np.ndindex(S.shape[:-1]):
        s = S[idx]
        ok = np.isfinite(s) & (s > 0)
        if ok.sum() < 2:
            out[idx] = np.nan
            continue
        sk = s[ok]
        lqk = lq[ok]
        acc = np.zeros(q.size)
        for xi, wi in zip(x, w):
            acc += wi * np.interp(lq + math.log(xi), lqk, sk)
        acc[~np.isfinite(s)] = np.nan
        out[idx] = acc
    return out
