"""Trial statistics: fracpack's one rule for means, standard errors and spreads over trials.

Curves, exponents, pore parameters, tables and figures all use these.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ConfigError


def trial_spread(values) -> np.ndarray:
    """Standard deviation over trials (ddof = 1): the spread of per-trial values.

    Parameters
    ----------
    values : ndarray, shape (ntrials, ...)

    Returns
    -------
    ndarray, shape ``values.shape[1:]``
        NaN for one trial (a spread is not defined), and wherever a trial is NaN.
    """
    v = _trials(values)
    if v.shape[0] < 2:
        return np.full(v.shape[1:], np.nan)
    return v.std(axis=0, ddof=1)


def trial_mean(values) -> tuple[np.ndarray, np.ndarray]:
    """Mean over trials and its standard error: fracpack's one rule for trials.

    Used for curves, pore parameters and every table and figure: the mean is
    the plain mean (a NaN in any trial makes that entry NaN, so a quantity is
    reported only when every trial has it); the standard error is
    :func:`trial_spread` / sqrt(ntrials), NaN for one trial (not defined;
    tables then show the value without an error and say so).

    Parameters
    ----------
    values : ndarray, shape (ntrials, ...)
        E.g. curves (ntrials, n) or per-trial parameters (ntrials, nparams).

    Returns
    -------
    mean, stderr : ndarray, shape ``values.shape[1:]``
    """
    v = _trials(values)
    return v.mean(axis=0), trial_spread(v) / math.sqrt(v.shape[0])


def _trials(values) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if v.ndim < 1 or v.shape[0] < 1:
        raise ConfigError(f"per-trial values must have shape (ntrials >= 1, ...), got {v.shape}")
    return v
