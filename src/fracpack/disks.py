"""Power-law polydisperse disk sets (docs/methods.md section 1).

Conventions
-----------
The box is the unit square; radii are in box units. ``N0`` distinct radii
``r_i = R * i**(-1/D)`` (i = 1..N0) are each repeated ``m`` times, so that the
cumulative distribution is N(r_i) = m*i ~ r**-D, the size ratio is
R/a = N0**(1/D) and N = m*N0. All radii are then scaled by one factor so that
the packing fraction pi * sum(r**2) equals ``phi``. Radii are returned in
descending order, the order in which random addition places them.

That is the ``quantiles`` reading of "N(r) ~ r^-D from a to R" (the default). The
``random`` reading (:data:`RADII_READINGS`) draws the N radii independently from the
continuous law on [a, R = (R/a) a], density ~ r^(-D-1), with the same R/a; its largest
and smallest radii are draws, not R and a exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .packing import BOUNDARY_CONDITIONS

#: relative tolerance between a configured size ratio and N0**(1/D)
RATIO_RTOL = 0.01
#: largest size ratio R/a of a disk set: a = R/1e8 still has 8 digits of float64 position
#: resolution left in the unit box (above it N0**(1/D) soon overflows: D = 1e-4, N0 = 600)
RATIO_MAX = 1e8
#: most disks of a DT disk set: 16 GB at DT's 1600 B a disk; a periodic case's set is built
#: at parse time (0.6 CPU s at this N; N 1e12 was a 7.28 TiB MemoryError, 1e8 a 24 s dry run)
MAX_DISKS = 10_000_000
#: how the radii follow the power law: the N0 quantiles m times each (deterministic), or N
#: independent draws from the continuous law (module docstring)
RADII_READINGS = ("quantiles", "random")


def check_range(name: str, value, low, high, *, low_open=True, high_open=True):
    """Raise :class:`ConfigError` unless ``low < value < high`` (or <= where closed)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {value!r}") from None
    ok_low = v > low if low_open else v >= low
    ok_high = v < high if high_open else v <= high
    if not (np.isfinite(v) and ok_low and ok_high):
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        raise ConfigError(f"{name} = {value!r} is outside the allowed range {lo}{low}, {high}{hi}")
    return v


def check_bc(bc: str) -> str:
    if bc not in BOUNDARY_CONDITIONS:
        raise ConfigError(f"bc = {bc!r} is not allowed; choose one of {BOUNDARY_CONDITIONS}")
    return bc


def is_number(value) -> bool:
    """An int or a float (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def is_integral(value) -> bool:
    """An int, or a float with an integer value (``N: 6e2``, ``seed: 3.0``): the one rule for
    integer fields (without a float conversion, which overflows at 400 digits)."""
    return (isinstance(value, int) and not isinstance(value, bool)
            or isinstance(value, float) and value.is_integer())


def _check_int(name: str, value, low: int, high=np.inf) -> int:
    if not is_integral(value):
        raise ConfigError(f"{name} = {value!r} must be an integer >= {low}")
    v = int(value)
    if not low <= v <= high:
        top = f"{high}]" if np.isfinite(high) else "inf)"
        raise ConfigError(f"{name} = {value!r} is outside the allowed range [{low}, {top}")
    return v


@dataclass(frozen=True)
class DiskSet:
    """A power-law disk set.

    Attributes
    ----------
    D : float
        Exponent of the cumulative distribution N(r) ~ r**-D.
    N, m, N0 : int
        Number of disks, repeats per distinct radius, distinct radii.
    ratio : float
        Size ratio R/a = N0**(1/D).
    phi : float
        Packing fraction pi * sum(radii**2) in the unit square.
    radii : ndarray, shape (N,)
        Radii in box units, descending.
    reading : str
        How the radii follow the law, one of :data:`RADII_READINGS`.
    """

    D: float
    N: int
    m: int
    N0: int
    ratio: float
    phi: float
    radii: np.ndarray
    reading: str = "quantiles"

    @property
    def R(self) -> float:
        return float(self.radii[0])

    @property
    def a(self) -> float:
        return float(self.radii[-1])

    def attrs(self) -> dict:
        return {"D": self.D, "N": self.N, "m": self.m, "N0": self.N0,
                "ratio": self.ratio, "radii_reading": self.reading}


def resolve_counts(D: float, N: int, m: int | None = None, ratio: float | None = None):
    """Derive (m, N0, ratio) from D, N and one of m or R/a.

    Raises
    ------
    ConfigError
        If a field is out of range or (N, m, ratio) are inconsistent.
    """
    D = check_range("D", D, 0.0, 2.0)
    N = _check_int("N", N, 1)
    if m is None and ratio is None:
        raise ConfigError("give m or ratio (R/a)")
    if m is not None:
        m = _check_int("m", m, 1)
        if N % m:
            raise ConfigError(f"N = {N} must be a multiple of m = {m}")
    if ratio is not None:
        ratio = check_range("ratio", ratio, 1.0, RATIO_MAX, high_open=False)
        m_from_ratio = max(1, round(N / ratio**D))
        if m is None:
            m = m_from_ratio
            if N % m:
                fits = [n for n in (N // m * m, N // m * m + m) if n >= 1 and _fits(D, n, ratio)]
                raise ConfigError(
                    f"ratio = {ratio} with N = {N} and D = {D} needs m = {m}, "
                    f"but N is not a multiple of it; give N = "
                    f"{' or '.join(map(str, fits)) or f'a multiple of {m}'} (multiples of "
                    f"m = {m} that keep it), or give m instead of ratio")
    N0 = N // m
    if np.log(N0) / D > np.log(RATIO_MAX):
        raise ConfigError(
            f"D = {D} with N0 = N/m = {N0} gives R/a = N0**(1/D) = 10**{np.log10(N0) / D:.4g}, "
            f"above the largest size ratio {RATIO_MAX:.0e}: raise D or lower N0 = N/m")
    derived = N0 ** (1.0 / D)
    if ratio is not None and abs(derived / ratio - 1.0) > RATIO_RTOL:
        raise ConfigError(
            f"ratio = {ratio} is inconsistent with N = {N}, m = {m}, D = {D}: "
            f"N0**(1/D) = {derived:.6g} (allowed relative difference {RATIO_RTOL})")
    return m, N0, derived


def _fits(D: float, N: int, ratio: float) -> bool:
    """Whether N disks resolve with this ratio (for the message that names the N that do)."""
    try:
        resolve_counts(D, N, ratio=ratio)
    except ConfigError:
        return False
    return True


def power_law_disks(D: float, N: int, phi: float, m: int | None = None,
                    ratio: float | None = None, *, reading: str = "quantiles",
                    rng: np.random.Generator | None = None) -> DiskSet:
    """The disk set of docs/methods.md section 1, scaled to packing fraction ``phi``.

    Parameters
    ----------
    D : float
        Exponent, 0 < D < 2.
    N : int
        Number of disks.
    phi : float
        Target packing fraction in the unit square, 0 < phi < 1 (checked where it is set:
        :class:`fracpack.settings.DTSettings`).
    m : int, optional
        Repeats of each distinct radius (N must be a multiple).
    ratio : float, optional
        Size ratio R/a; used to derive m when m is not given, otherwise
        checked against N0**(1/D).
    reading : {"quantiles", "random"}
        ``quantiles``: the N0 quantiles, m times each; ``random``: N draws from the
        continuous law on [a, N0**(1/D) a] (module docstring), from ``rng``.
    rng : numpy.random.Generator, optional
        The radii's stream (:func:`radii_rng`); required by, and only used by, ``random``.

    Returns
    -------
    DiskSet
    """
    if reading not in RADII_READINGS:
        raise ConfigError(f"reading = {reading!r} is not allowed; choose one of "
                          f"{RADII_READINGS}")
    if (reading == "random") != (rng is not None):
        raise ValueError("the random reading needs an rng, the quantiles take none")
    phi = float(phi)
    m, N0, derived = resolve_counts(D, N, m, ratio)
    D = float(D)
    if reading == "quantiles":
        radii = np.repeat(np.arange(1, N0 + 1, dtype=np.float64) ** (-1.0 / D), m)
    else:
        # inverse CDF of the density ~ r^(-D-1) on [1, derived]:
        # F(r) = (1 - r^-D) / (1 - derived^-D)
        u = rng.random(int(N))
        radii = np.sort((1.0 - u * (1.0 - derived ** (-D))) ** (-1.0 / D))[::-1]
    radii *= np.sqrt(phi / (np.pi * np.sum(radii**2)))
    return DiskSet(D=D, N=int(N), m=m, N0=N0, ratio=float(derived), phi=phi,
                   radii=radii, reading=reading)


#: largest seed and trial number: both are stored as HDF5 attributes (unsigned 64-bit)
SEED_MAX = 2**64 - 1


def trial_seed(seed: int, trial: int) -> np.random.SeedSequence:
    """The seed sequence of trial ``trial`` of a case seeded with ``seed``.

    Equal to ``SeedSequence(seed).spawn(trial + 1)[trial]`` (a spawned child is the
    parent's entropy with the spawn key ``(trial,)``), made without spawning the
    ``trial`` children before it, so any trial number is instant; a trial's stream
    does not depend on how many trials the case has.
    """
    return np.random.SeedSequence(int(seed), spawn_key=(int(trial),))


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """The generator of trial ``trial`` of a case seeded with ``seed`` (:func:`trial_seed`)."""
    seed = _check_int("seed", seed, 0, SEED_MAX)
    trial = _check_int("trial", trial, 0, SEED_MAX)
    return np.random.default_rng(trial_seed(seed, trial))


def radii_rng(seed: int, trial: int) -> np.random.Generator:
    """The stream of the random radii of trial ``trial``: the first child spawned from the
    trial's seed sequence (:func:`trial_seed`), so the placement keeps the trial's own
    stream (:func:`trial_rng`) whichever radii it places."""
    seed = _check_int("seed", seed, 0, SEED_MAX)
    trial = _check_int("trial", trial, 0, SEED_MAX)
    return np.random.default_rng(trial_seed(seed, trial).spawn(1)[0])
