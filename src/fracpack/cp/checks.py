"""Checks of a CP run's start and final state, and the pressure of a final state.

The start must be a periodic packing whose largest disk stays below a quarter of the box
up to phi = 1; the final state must hold every disk, finite, with masses pi r^2 and
overlaps below ``cp.max_overlap`` (:mod:`fracpack.cp`, "Choices").
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ConfigError, CPError
from ..geometry import contact_pair_chunks, contact_pairs
from ..packing import Packing, overlap_bounds
from .parse import read_dump
from .render import GAMMA_N, KN


#: the largest radius over the box edge that a CP run allows up to phi = 1: the contact
#: search uses minimum images, which needs a disk's diameter below half the box
MAX_REACH = 0.25


def reach_at_full_density(radii: np.ndarray, copies: int = 1) -> float:
    """The largest radius over the box edge once the box is compressed to phi = 1.

    Parameters
    ----------
    radii : ndarray, shape (n,)
        Radii in any unit (the value is scale-free).
    copies : int
        How many times each radius occurs (the m of docs/methods.md section 1).

    Returns
    -------
    float
        max(r) / sqrt(pi * copies * sum(r^2)): the edge of a box of area fraction 1 is
        sqrt(pi * sum r^2).
    """
    r = np.asarray(radii, dtype=np.float64)
    return float(r.max() / math.sqrt(math.pi * copies * np.dot(r, r)))


def check_start(start: Packing) -> None:
    """Refuse a start packing the CP run cannot use (before LAMMPS starts)."""
    if start.attrs.get("bc") != "periodic":
        raise ConfigError(f"the CP start packing must have bc = 'periodic', got "
                          f"{start.attrs.get('bc')!r}")
    pos = np.asarray(start.positions)
    rad = np.asarray(start.radii)
    if pos.shape != (len(rad), 2) or len(rad) < 2:
        raise ConfigError(f"start packing: positions {pos.shape} and radii {rad.shape} "
                          "must be (N, 2) and (N,), N >= 2")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0)):
        raise ConfigError("start packing: positions and radii must be finite, radii > 0")
    # minimum-image checks need R < box/4 until the end: at phi -> 1 the box edge is
    # sqrt(phi_start) times the start edge
    r_end = reach_at_full_density(rad)
    if r_end >= MAX_REACH:
        raise ConfigError(f"start packing: largest radius {rad.max():.4g} would reach "
                          f"{r_end:.4g} >= {MAX_REACH} of the box when compressed to phi = 1; "
                          "use more disks for this size ratio")


def read_final_state(dump: Path, rad_a: np.ndarray, params, logpath: Path):
    """Read the final dump, check it, rescale to the unit square."""
    try:
        step, box, cols = read_dump(dump)
    except (ValueError, IndexError, KeyError, StopIteration) as err:
        raise CPError(f"the final dump {dump} is incomplete or not a LAMMPS dump of this run "
                      f"({type(err).__name__}: {err}); see its log {logpath}") from None
    n = len(rad_a)
    ids = cols["id"]
    if not np.array_equal(ids, np.arange(1, n + 1)):
        unique = np.unique(ids)
        inside = unique[(unique >= 1) & (unique <= n)]
        raise CPError(f"final state has {len(ids)} disk rows for {n} disks: "
                      f"{n - len(inside)} ids missing (lost atoms), "
                      f"{len(ids) - len(unique)} repeated, {len(unique) - len(inside)} "
                      f"outside 1..{n}; see its log {logpath}")
    arrays = np.stack([cols[k] for k in ("radius", "mass", "x", "y", "vx", "vy")])
    if not np.all(np.isfinite(arrays)) or not np.all(np.isfinite(box)):
        raise CPError(f"final state contains NaN or inf; see its log {logpath}")
    if not np.allclose(cols["radius"], rad_a, rtol=1e-12, atol=0.0):
        raise CPError(f"radii read back differ from the start radii; see its log {logpath}")
    lx, ly = box[0, 1] - box[0, 0], box[1, 1] - box[1, 0]
    if abs(lx / ly - 1.0) > 1e-9:
        raise CPError(f"final box is not square ({lx} x {ly}); see its log {logpath}")
    pos = np.stack([np.mod(cols["x"] - box[0, 0], lx), np.mod(cols["y"] - box[1, 0], lx)], 1)
    vel = np.stack([cols["vx"], cols["vy"]], axis=1)
    unit_pos = np.mod(pos / lx, 1.0)
    unit_rad = rad_a / lx
    # overlaps first, chunk by chunk: a state beyond the bound is refused at its first chunk
    # (bounded memory however many disks pile up), before the pressure sums every contact
    overlap = 0.0
    in_contact = np.zeros(n, dtype=bool)
    for i, j, gap in contact_pair_chunks(unit_pos, unit_rad, "periodic"):
        if not len(gap):
            continue
        # in units of a = 1: the pair bound of cp.max_overlap and cp.max_overlap_load
        excess = -gap * lx - overlap_bounds(rad_a[i], rad_a[j], 1.0, params.max_overlap,
                                            params.max_overlap_load, params.pressure)
        if excess.max() > 0:
            k = int(np.argmax(excess))
            raise CPError(f"final state has an overlap of {-gap[k] * lx:.4g} a between disks of "
                          f"radii {rad_a[i[k]]:.4g} a and {rad_a[j[k]]:.4g} a, above the bound "
                          f"of that pair: cp.max_overlap = {params.max_overlap} a or "
                          f"cp.max_overlap_load = {params.max_overlap_load} times p_a r / kn (r "
                          f"the larger radius, at most half the smaller; an unrelaxed state: "
                          f"lower cp.ke_threshold); {int(np.sum(excess > 0))} pairs beyond it; "
                          f"see its log {logpath}")
        overlap = max(overlap, float(-gap.min() * lx))
        touching = gap < 0
        in_contact[i[touching]] = in_contact[j[touching]] = True
    p_final = granular_pressure(pos, rad_a, lx, vel, cols["mass"])
    ke_disk = 0.5 * cols["mass"] * np.sum(vel**2, axis=1)
    mass_dev = float(np.max(np.abs(cols["mass"] / (np.pi * rad_a**2) - 1.0)))
    if mass_dev > 1e-9:
        raise CPError(f"masses read back are not pi r^2 (relative deviation {mass_dev:.3g}); "
                      f"see its log {logpath}")
    checks = {"step": step, "attrs": {
        "cp_P_final": p_final, "cp_max_overlap_a": overlap, "cp_box_a": float(lx),
        "cp_mass_rel_dev": mass_dev},
        # the stop criterion's values of this state, computed here (check_stop)
        "own": {"P": p_final, "ke_all": float(ke_disk.mean()),
                "ke_contact": float(ke_disk[in_contact].sum() / max(1, in_contact.sum())),
                "phi": float(np.pi * np.sum(rad_a**2) / (lx * lx)), "L": float(lx)}}
    return Packing(positions=unit_pos, radii=unit_rad, attrs={}), checks


#: how far fracpack's pressure of the final state (from its contacts) may lie from p_a
#: beyond ``cp.pressure_tol``, in units of p_a: LAMMPS's barostat pressure takes the damping
#: forces at the half-step velocities, fracpack's at the final ones. Measured over 27 CP
#: packings (N 120-2000, KE < 1e-8 and 1e-6): the two differ by at most 4.0e-4 p_a
PRESSURE_AGREEMENT = 1e-2
#: the relative rounding allowed between the thermo table (%.12g) and fracpack's values
ROUNDING = 1e-9


def check_stop(last, found: dict, params, logpath: Path) -> None:
    """Accept the final state only if it meets the stop criterion by fracpack's own account.

    LAMMPS's last thermo row must be at the final state's step and meet the criterion;
    then the state read back must agree: its pressure from the contacts within
    ``cp.pressure_tol`` (plus :data:`PRESSURE_AGREEMENT`) of p_a, its kinetic energy per
    disk below ``cp.ke_threshold``, its phi and box edge those of the row.

    Parameters
    ----------
    last : ndarray, shape (7,)
        The last thermo row (step, phi, P, KE, KE_contact, n_contact, L).
    found : dict
        :func:`read_final_state`'s checks.

    Raises
    ------
    CPError
        The criterion not met within ``max_steps``, or a final state that is not the one
        LAMMPS reported (a broken or foreign LAMMPS, a dump of another state).
    """
    step = int(found["step"])
    ke_stop = last[3] if params.stop_on == "all" else last[4]
    if not (int(last[0]) == step and ke_stop < params.ke_threshold
            and abs(last[2] / params.pressure - 1.0) < params.pressure_tol):
        raise CPError(
            f"CP did not meet the stop criterion within max_steps = {params.max_steps} "
            f"(step {step}: P/p_a = {last[2] / params.pressure:.4g}, KE per disk "
            f"{ke_stop:.3g}, threshold {params.ke_threshold:g}); see its log {logpath}")
    own = found["own"]
    ke_own = own["ke_all"] if params.stop_on == "all" else own["ke_contact"]
    problems = []
    if not abs(own["P"] / params.pressure - 1.0) < params.pressure_tol + PRESSURE_AGREEMENT:
        problems.append(f"P/p_a = {own['P'] / params.pressure:.5g} from its contacts")
    if not ke_own < params.ke_threshold * (1.0 + ROUNDING):
        problems.append(f"KE per disk {ke_own:.4g}")
    for key, column in (("phi", 1), ("L", 6)):
        if not abs(own[key] / last[column] - 1.0) < ROUNDING:
            problems.append(f"{key} = {own[key]:.10g} where the thermo table says "
                            f"{last[column]:.10g}")
    if problems:
        raise CPError(f"LAMMPS reported the stop criterion met at step {step} (P/p_a = "
                      f"{last[2] / params.pressure:.5g}, KE per disk {ke_stop:.3g}), but "
                      f"fracpack's own check of the final state disagrees: "
                      f"{'; '.join(problems)} (stop at |P/p_a - 1| < {params.pressure_tol:g}, "
                      f"KE < {params.ke_threshold:g}): not accepted; see its log {logpath}")


def granular_pressure(positions, radii, box: float, velocities=None, masses=None) -> float:
    """Pressure of frictionless damped Hookean disks in a periodic square, LAMMPS units.

    P = (2 KE + sum_pairs d_ij F_ij) / (2 A), with F_ij = kn delta - Meff gn v_n
    clipped at zero (``limit_damping``): the 2-d virial pressure LAMMPS reports.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Centres in [0, box)^2.
    radii : ndarray, shape (N,)
    box : float
        Edge of the square.
    velocities : ndarray, shape (N, 2), optional
        Zero if not given.
    masses : ndarray, shape (N,), optional
        Default pi r^2.

    Returns
    -------
    float
        Pressure in kn/a.
    """
    positions = np.asarray(positions, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    masses = np.pi * radii**2 if masses is None else np.asarray(masses, dtype=np.float64)
    vel = np.zeros_like(positions) if velocities is None else np.asarray(velocities, np.float64)
    i, j, gap = contact_pairs(positions / box, radii / box, "periodic")
    over = gap < 0
    i, j, gap = i[over], j[over], gap[over] * box
    delta = positions[i] - positions[j]
    delta -= box * np.round(delta / box)
    dist = np.hypot(delta[:, 0], delta[:, 1])
    vn = np.einsum("ij,ij->i", vel[i] - vel[j], delta) / dist
    meff = masses[i] * masses[j] / (masses[i] + masses[j])
    force = np.maximum(KN * (-gap) - meff * GAMMA_N * vn, 0.0)
    kinetic = 0.5 * np.sum(masses * np.sum(vel**2, axis=1))
    return float((2.0 * kinetic + np.sum(dist * force)) / (2.0 * box * box))
