"""The arrays every part of the structure analysis takes: point sets and q / r grids.

Positions are disk centres in the unit square, shape (N, 2), box units; grids are
1-d, finite, above a bound and (mostly) strictly increasing. These checks assert the
arrays' shapes and properties; the config's ranges are checked where the settings
are built (:mod:`fracpack.settings`), not here.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError


def check_positions(positions, bc):
    """``positions`` as a C-contiguous float64 (N, 2) array; [0, 1)^2 for periodic BC."""
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
        raise ConfigError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ConfigError("positions must be finite")
    if bc == "periodic" and (pos.min() < 0.0 or pos.max() >= 1.0):
        raise ConfigError("positions must lie in [0, 1)^2 for bc = 'periodic'")
    return pos


def check_grid(name, values, low, *, strict_increasing=True, low_open=True):
    """``values`` as a 1-d float64 array, finite, above ``low``, strictly increasing."""
    v = np.ascontiguousarray(values, dtype=np.float64).ravel()
    if v.size == 0:
        raise ConfigError(f"{name} must hold at least one value")
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"{name} must be finite")
    bad = v <= low if low_open else v < low
    if np.any(bad):
        rel = ">" if low_open else ">="
        raise ConfigError(f"{name} values must be {rel} {low}; got min {v.min()!r}")
    if strict_increasing and np.any(np.diff(v) <= 0):
        raise ConfigError(f"{name} must be strictly increasing")
    return v


def log_grid(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` log-spaced values from ``lo`` to ``hi`` inclusive, shape (n,).

    0 < lo < hi and n >= 2 (checked by :class:`fracpack.settings.StructureSettings`).
    """
    return np.geomspace(float(lo), float(hi), int(n))
