"""The Packing type every protocol produces, and the physics checks of a packing.

On the ground floor with :mod:`fracpack.errors` and :mod:`fracpack.geometry`: the
protocols (dt, cp, gap) build a :class:`Packing`, the stages write and read it
(:mod:`fracpack.io`), and :func:`check_packing` refuses one no stage can use, on
writing and on reading alike. Also here, once: the boundary conditions and the
protocol ids (a config case's ``protocol`` and the ``protocol`` attribute it stores).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigError
from .geometry import contact_pair_chunks

#: boundary conditions: hard walls of the unit square, or the unit torus
BOUNDARY_CONDITIONS = ("zero", "periodic")

#: a case's protocol id in the config and the workflow -> the ``protocol`` attribute its
#: packings store. Both spellings are contracts (config.yaml says ``protocol: dtcp``,
#: packing.h5 says ``dt+cp``); this is the one mapping between them. A trimmed case keeps
#: the attributes of the DT packing it trims.
STORED_PROTOCOL = {"dt": "dt", "trim": "dt", "cp": "cp", "dtcp": "dt+cp", "gap": "gap"}
#: the stored protocols of soft-disk packings, made by CP in LAMMPS (the labels
#: ``fracpack pack cp --protocol`` takes); they may overlap up to their ``cp_max_overlap``
CP_PROTOCOLS = ("cp", "dt+cp")
#: the largest overlap r_i + r_j - d_ij of a packing of hard disks (DT, trim, GAP), in units
#: of its smallest radius a: rounding only. Soft-disk packings (CP) are held to the bound
#: they were made with, their attribute ``cp_max_overlap``.
HARD_OVERLAP = 1e-6
#: the loosest values of the attributes that set a soft packing's overlap bound: the upper
#: limits of ``cp.max_overlap`` (a), ``cp.max_overlap_load`` and ``cp.pressure`` (kn/a) in
#: :class:`fracpack.settings.CPParams`, so the loosest bound any CP run can be made with. A
#: file's recorded value may only tighten its limit (a NaN or a 1e9 does not loosen it):
#: tolerances come from fracpack, not from the file they check.
SOFT_BOUND_LIMITS = {"cp_max_overlap": 1.0, "cp_max_overlap_load": 1e6, "cp_pressure": 1e-2}


@dataclass
class Packing:
    """Disks in the unit square: what every protocol produces.

    Attributes
    ----------
    positions : ndarray, shape (N, 2)
        Centres in [0, 1)^2.
    radii : ndarray, shape (N,)
        Radii in box units.
    attrs : dict
        ``protocol``, ``bc``, ``phi``, ... (the packing.h5 layout, :mod:`fracpack.io`).
    """

    positions: np.ndarray
    radii: np.ndarray
    attrs: dict = field(default_factory=dict)

    @property
    def bc(self) -> str:
        return self.attrs["bc"]

    @property
    def N(self) -> int:
        return len(self.radii)

    @property
    def phi(self) -> float:
        return float(np.pi * np.sum(self.radii**2))


#: a soft pair never passes with an overlap above this fraction of its smaller radius
OVERLAP_RADIUS_CAP = 0.5


def overlap_bounds(r_i, r_j, a: float, max_overlap: float, load: float,
                   pressure: float) -> np.ndarray:
    """The largest overlap r_i + r_j - d_ij each soft (CP) pair may have.

    A Hookean contact (kn = 1) carrying the force that the pressure p_a puts on a disk of
    radius r overlaps by about p_a r / kn, and a contact's force is set by the larger disk
    of the pair (a small disk wedged between giants carries theirs), so two giants, or a
    giant and a small disk, overlap far more than two small disks at the same pressure
    (docs/methods.md section 3). A pair passes within ``max_overlap`` smallest radii ``a``
    (the absolute bound, what matters for small disks) or within ``load`` times
    p_a max(r_i, r_j) / kn, but never beyond :data:`OVERLAP_RADIUS_CAP` of its smaller
    radius.

    Parameters
    ----------
    r_i, r_j : ndarray, shape (P,)
        Radii of the pairs' disks, in any unit of length (the result is in the same).
    a : float
        Smallest radius of the packing, same unit.
    max_overlap : float
        Absolute bound, in units of ``a``.
    load : float
        Relative bound, in units of p_a max(r_i, r_j) / kn.
    pressure : float
        p_a in kn/a (LAMMPS units: a = kn = 1).

    Returns
    -------
    ndarray, shape (P,)
    """
    relative = np.minimum(load * pressure * np.maximum(r_i, r_j),
                          OVERLAP_RADIUS_CAP * np.minimum(r_i, r_j))
    return np.maximum(max_overlap * a, relative)


def check_packing(packing: Packing) -> None:
    """Refuse a packing that no stage can use: no disks, positions outside [0, 1), N that
    disagrees with the data, phi > 1, overlaps above the tolerance (:data:`HARD_OVERLAP`,
    or for CP packings the pair bound :func:`overlap_bounds` of the ``cp_max_overlap``,
    ``cp_max_overlap_load`` and ``cp_pressure`` they were made with, each at most its
    :data:`SOFT_BOUND_LIMITS` value).

    The overlap search is :func:`fracpack.geometry.contact_pair_chunks` (about 4 phi N pair
    candidates, linear in N); it stops at the first chunk with a pair beyond its bound, so
    memory stays bounded however many disks share a place.

    Raises
    ------
    ConfigError
        Saying what is wrong.
    """
    pos, radii, a = packing.positions, packing.radii, packing.attrs
    if len(radii) == 0:
        raise ConfigError("has no disks (N = 0)")
    outside = ~np.all((pos >= 0.0) & (pos < 1.0), axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        raise ConfigError(f"positions: {int(outside.sum())} disk centres lie outside the unit "
                          f"box [0, 1)^2 (the first, disk {k}, at {tuple(pos[k])})")
    if packing.bc == "zero" and str(a.get("protocol")) == "dt" and "trim" not in a:
        # a zero-BC DT packing has hard walls: each disk wholly inside (trimmed and GAP
        # keep: centre packings overhang the square by design, and are not held to it)
        wall = np.minimum(pos, 1.0 - pos).min(axis=1) - radii + HARD_OVERLAP * radii.min()
        k = int(np.argmin(wall))
        if wall[k] < 0:
            raise ConfigError(f"positions: disk {k} (radius {radii[k]:.6g}, centre "
                              f"{tuple(pos[k])}) crosses a wall by {-wall[k]:.3g} box; a zero-BC "
                              f"DT packing holds every disk wholly inside the box "
                              f"({int(np.sum(wall < 0))} disks cross)")
    if "N" in a and a["N"] != len(radii):
        raise ConfigError(f"attribute N = {a['N']!r} but there are {len(radii)} disks")
    # a trimmed packing counts its overhanging disks whole in phi (dt-1575 at 0.92: 1.013);
    # what it covers of the box is phi_square
    covered, key = ((float(a["phi_square"]), "phi_square") if "phi_square" in a
                    else (packing.phi, "phi"))
    if covered > 1.0:
        raise ConfigError(f"{key} = {covered:.6g} > 1: the disks cover more than the box")
    rmin = float(radii.min())
    soft = str(a.get("protocol")) in CP_PROTOCOLS
    if soft:
        # files written before the relative bound have no load (0: the absolute bound)
        limits = {key: soft_bound_value(a, key, default) for key, default in
                  (("cp_max_overlap", 1.0), ("cp_max_overlap_load", 0.0), ("cp_pressure", 0.0))}
        why = ("the cp_max_overlap, cp_max_overlap_load and cp_pressure it was made with, "
               "within fracpack's limits")
    else:
        why = "hard disks: rounding only"
    # the first chunk of pairs with an overlap beyond its bound proves the packing wrong: stop
    # there (bounded memory, however many disks pile up)
    for i, j, gap in contact_pair_chunks(pos, radii, packing.bc):
        if not len(gap):
            continue
        if soft:
            bound = overlap_bounds(radii[i], radii[j], rmin, limits["cp_max_overlap"],
                                   limits["cp_max_overlap_load"],
                                   limits["cp_pressure"]) * (1 + 1e-9)
        else:
            bound = np.full(len(gap), HARD_OVERLAP * rmin)
        excess = -gap - bound
        worst = int(np.argmax(excess))
        if excess[worst] > 0:
            raise ConfigError(f"disks {i[worst]} and {j[worst]} overlap by "
                              f"{-gap[worst] / rmin:.3g} a (radii {radii[i[worst]] / rmin:.4g} "
                              f"and {radii[j[worst]] / rmin:.4g} a, a = smallest radius); the "
                              f"tolerance is {bound[worst] / rmin:.3g} a for that pair ({why}); "
                              f"at least {int(np.sum(excess > 0))} pairs overlap beyond theirs")


def soft_bound_value(attrs: dict, key: str, default: float) -> float:
    """A soft packing's recorded ``key`` (cp_max_overlap, cp_max_overlap_load, cp_pressure),
    ``default`` if absent, clipped to [0, :data:`SOFT_BOUND_LIMITS`]: a value that is not a
    number, or beyond the limit, gives the limit."""
    limit = SOFT_BOUND_LIMITS[key]
    try:
        value = float(attrs.get(key, default))
    except (TypeError, ValueError):
        return limit
    return max(0.0, value) if value <= limit else limit
