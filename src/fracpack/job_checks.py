"""What a case's jobs would refuse, checked when the config is read (:mod:`fracpack.scene`).

Each check repeats, before any job runs, a refusal that a job makes only once its inputs
exist, with the job's own rule and message: the CP start's box (``cp.checks.check_start``,
after the DT job) and the pore raster (``PoreSettings.check_packing``, after the packing).
"""

from __future__ import annotations

import math

import numpy as np

from .cp.checks import MAX_REACH, reach_at_full_density
from .disks import resolve_counts
from .errors import ConfigError


def check_cp_reach(d, where: str) -> None:
    """Refuse a CP disk set whose largest disk would outgrow the box (cp.checks.check_start,
    which would refuse the start only after its DT packing): the quantile radii k^(-1/D),
    k = 1..N0, m times each, decide it; a random reading's draw lies near them.

    Parameters
    ----------
    d : fracpack.settings.DTSettings
        The DT settings of the case's start (D, N, m, ratio).
    where : str
        How the message names the case (``config: case ID``).
    """
    m, n0, _ = resolve_counts(d.D, d.N, d.m, d.ratio)
    reach = reach_at_full_density(np.arange(1, n0 + 1, dtype=np.float64) ** (-1.0 / d.D), m)
    if reach >= MAX_REACH:
        # the reach falls as 1/sqrt(m)
        need = math.floor(m * (reach / MAX_REACH) ** 2) + 1
        raise ConfigError(
            f"{where}: N = {d.N} (m = {m}, N0 = {n0}) is too few disks for CP "
            f"at R/a {d.ratio or n0 ** (1.0 / d.D):.4g}: the largest disk would reach "
            f"{reach:.3g} of the box edge at phi = 1, and LAMMPS's contact search needs less "
            f"than {MAX_REACH}; use m >= {need}, i.e. N = {need * n0} (N_min: {need * n0})")


def check_pore_raster(scene, case, a: float, where: str) -> None:
    """Refuse a pore raster that the pores job would refuse (PoreSettings.check_packing): the
    smallest disk below one pixel. DT knows its box-unit a before packing (a random reading
    draws no radius below it); CP compresses the box, so its a is known only as a bound,
    a / sqrt(phi_start) at phi = 1, and a case is refused only where even that is below.

    Parameters
    ----------
    scene : fracpack.scene.Scene
        The scene (its pore settings and readings).
    case : fracpack.scene.Case
        A DT, CP or DT+CP case with ``pores: true``.
    a : float
        The smallest radius of its quantile disk set at the DT phi, box units.
    where : str
        How the message names the case.
    """
    if case.protocol != "dt":
        a /= math.sqrt(case.dt.phi)
    for reading in scene.pore_readings():
        try:
            scene.pores.for_reading(reading).check_packing(a)
        except ConfigError as err:
            bound = "" if case.protocol == "dt" else " (even at phi = 1, the most CP can reach)"
            raise ConfigError(f"{where}: {err}{bound}") from None
