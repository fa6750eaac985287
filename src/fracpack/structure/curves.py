"""One packing to its curves (S(q), smoothed S(q), M(r)); a case's trials to their means.

Grids are given in units of the largest radius R (q*R, r/R). Case curves are trial
means with standard errors of the mean (:func:`average_trials`,
:func:`fracpack.stats.trial_mean`).
"""

from __future__ import annotations

import logging
import math
import time

import numba
import numpy as np

from ..disks import check_bc
from ..errors import ConfigError
from ..resources import check_memory
from ..stats import trial_mean
from .grids import check_grid, check_positions
from .mass_radius import HIST_COPIES, mass_radius
from .periodic import shell_edges, shell_strides, structure_factor_periodic
from .smoothing import lognormal_smooth
from .zero_bc import GRID_BUDGET, polar_angles, structure_factor_zero

log = logging.getLogger(__name__)

#: peak bytes of :func:`analyse` per point and per zero-BC wavevector (measured, with a
#: margin: see :func:`memory_estimate`)
BYTES_PER_POINT = 200
BYTES_PER_VECTOR = 100


def structure_factor(positions, q, bc, **kwargs):
    """S(q) for either boundary condition; see :func:`.zero_bc.structure_factor_zero`
    and :func:`.periodic.structure_factor_periodic` (same arguments and returns)."""
    check_bc(bc)
    if bc == "zero":
        return structure_factor_zero(positions, q, **kwargs)
    return structure_factor_periodic(positions, q, **kwargs)


def memory_estimate(n: int, q, r, bc: str, *, d_max: float, max_vectors: int = 20000,
                    nthreads: int = 1) -> int:
    """Peak bytes of :func:`analyse` for n points on the grids q (padded) and r, box units.

    Per point ``BYTES_PER_POINT`` (copies of the positions, the cell list, the NUFFT's
    sources); zero BC: ``BYTES_PER_VECTOR`` per wavevector of the polar grid and the
    largest fine grid of each of the ``nthreads`` concurrent NUFFT calls; periodic BC: the largest mode grid of one stride; the pair
    counter's histograms (``8 * threads`` blocks of ``HIST_COPIES`` bins per r).
    """
    q = np.asarray(q, dtype=np.float64)
    if bc == "zero":
        wave = BYTES_PER_VECTOR * float(np.sum(polar_angles(q, d_max)))
        wave += 16.0 * GRID_BUDGET * int(nthreads)
    else:
        edges = shell_edges(q)
        stride = shell_strides(edges, int(max_vectors))
        wave = 0.0
        for m in np.unique(stride):
            nmax = math.floor(edges[np.flatnonzero(stride == m)[-1] + 1] / (2 * np.pi * m)) + 1
            # the complex mode grid, and the integer mode arrays of the half plane
            wave = max(wave, 16.0 * (2 * nmax + 2) ** 2 + 64.0 * (nmax + 1) * (2 * nmax + 1))
    hist = 8.0 * numba.get_num_threads() * (np.size(r) + 1) * HIST_COPIES * 8
    return int(n * BYTES_PER_POINT + wave + hist + 64.0 * (q.size + np.size(r)))


def analyse(positions, radii, bc, *, qR, rR, sigma_r, eps=1e-6, max_vectors=20000,
            order=None, nthreads=1) -> dict:
    """S(q), smoothed S(q) and M(r) of one packing on grids given in units of R.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
    radii : ndarray, shape (N,)
        Box units; R = radii.max() sets the grid units.
    bc : {"zero", "periodic"}
    qR : ndarray, shape (nq,)
        q*R values (strictly increasing, > 0, log-spaced for the smoothing pad).
    rR : ndarray, shape (nr,)
        r/R values.
    sigma_r : float
        Log-normal smoothing width.
    eps, max_vectors : float, int
        NUFFT tolerance; periodic BC: vector budget per shell.
    order : int, optional
        Quadrature order of the smoothing (default: :func:`lognormal_smooth`'s).
    nthreads : int
        Zero BC: NUFFT calls run at once (each on one thread). The periodic S(q) runs on
        one thread (a few calls, under a second at N = 20000). finufft itself always
        runs on one thread: with more it adds its sub-grids in a varying order and S
        changes in the last bits; so the curves are the same bits for any ``nthreads``.

    Returns
    -------
    dict
        ``qR``, ``rR`` (the grids as given), ``q`` (1/box), ``S``, ``S_smooth``,
        ``S_count`` (wavevectors per q), ``S_defined`` (bool: S has a value at q; False
        where a periodic shell holds no lattice vector, :data:`UNDEFINED_PERIODIC`, and S
        and S_smooth are NaN there), ``r`` (box units), ``M``, and ``R``.
    """
    check_bc(bc)
    R = float(np.max(radii))
    qR = check_grid("qR", qR, 0.0)
    rR = check_grid("rR", rR, 0.0)
    q = qR / R
    r = rR * R
    # pad the low end of the q grid so the smoothing window (+-4 s in ln x) sees
    # computed values; the top is not padded (the cost grows like q there and S ~ 1,
    # so the held end value is what a padding would give)
    s = math.sqrt(math.log1p(float(sigma_r) ** 2))
    npad = 0
    if q.size >= 2:
        dl = math.log(q[-1] / q[0]) / (q.size - 1)
        npad = int(math.ceil(4 * s / dl))
    k = np.arange(1, npad + 1)
    qf = np.concatenate([q[0] * np.exp(-dl * k[::-1]) if npad else [], q])
    pos = check_positions(positions, bc)
    d_max = float(np.hypot(*(pos.max(axis=0) - pos.min(axis=0))))
    estimate = memory_estimate(pos.shape[0], qf, r, bc, d_max=d_max, max_vectors=max_vectors,
                               nthreads=nthreads)
    check_memory(f"N = {pos.shape[0]} points with nq = {q.size}, nr = {r.size}", estimate,
                 "S(q) wavevectors, M(r) histograms and the points' copies",
                 "lower structure.nq, structure.qR_max or structure.nr, or use fewer threads")
    kw = {"eps": eps}
    if bc == "periodic":
        kw["max_vectors"] = max_vectors
    else:
        kw["nthreads"] = nthreads
    t0 = time.perf_counter()
    Sf, nf = structure_factor(positions, qf, bc, **kw)
    Ssf = lognormal_smooth(qf, Sf, sigma_r, order)
    t1 = time.perf_counter()
    log.info("S(q): %d q values (%d padding), %d wavevectors, %.1f s", q.size, qf.size - q.size,
             int(nf.sum()), t1 - t0)
    M = mass_radius(positions, r, bc)
    log.info("M(r): %d r values up to %.4g box, %.1f s", r.size, r[-1], time.perf_counter() - t1)
    sel = slice(npad, npad + q.size)
    return {"qR": qR, "rR": rR, "q": q, "S": Sf[sel], "S_smooth": Ssf[sel],
            "S_count": nf[sel], "S_defined": nf[sel] > 0, "r": r, "M": M, "R": R}


def defined_q(curves: dict) -> np.ndarray:
    """Where a curves file's S has a value: its ``S_defined``, else (files written before
    the flag) where S is finite."""
    if "S_defined" in curves:
        return np.asarray(curves["S_defined"], dtype=bool)
    return np.isfinite(np.asarray(curves["S"], dtype=np.float64))


def average_trials(trials) -> dict:
    """Trial means, standard errors and stacked per-trial curves of one case.

    Parameters
    ----------
    trials : sequence of dict
        Per-trial curves as written by ``fracpack structure``: ``qR``, ``rR``
        (common grids in units of R), ``q``, ``r``, ``S``, ``S_smooth``, ``M``.

    Returns
    -------
    dict
        ``qR``, ``rR``; ``S_defined`` (where S has a value in every trial); ``q`` and
        ``r`` averaged over trials (equal for trials of equal R); ``S``, ``S_smooth``, ``M`` (means) with ``S_err``,
        ``S_smooth_err``, ``M_err`` (standard errors, see :func:`fracpack.stats.trial_mean`) and
        ``S_trials``, ``S_smooth_trials``, ``M_trials`` of shape (ntrials, n).

    Raises
    ------
    ConfigError
        If the trials' qR or rR grids differ.
    """
    trials = list(trials)
    if not trials:
        raise ConfigError("average_trials needs at least one trial")
    for key in ("qR", "rR"):
        ref = np.asarray(trials[0][key])
        for k, t in enumerate(trials[1:], start=1):
            if np.asarray(t[key]).shape != ref.shape or not np.allclose(t[key], ref, rtol=1e-12):
                raise ConfigError(f"trial {k} has a different {key} grid than trial 0")
    defined = np.logical_and.reduce([defined_q(t) for t in trials])
    out = {"qR": np.asarray(trials[0]["qR"]), "rR": np.asarray(trials[0]["rR"]),
           "S_defined": defined,
           "q": np.mean([t["q"] for t in trials], axis=0),
           "r": np.mean([t["r"] for t in trials], axis=0)}
    for key in ("S", "S_smooth", "M"):
        stack = np.array([t[key] for t in trials], dtype=np.float64)
        out[key], out[key + "_err"] = trial_mean(stack)
        out[key + "_trials"] = stack
    return out
