"""The boundary-trimmed construction: the centred square of a zero-BC packing (docs/methods.md
section 2), rescaled to the unit square.
"""

from __future__ import annotations

import logging

import numpy as np

from ..errors import ConfigError
from ..geometry import disk_square_overlap
from ..packing import Packing

log = logging.getLogger("fracpack.dt")

#: fewest disks a trimmed packing may keep without a warning
MIN_TRIMMED = 100


def trim(packing: Packing, edge: float) -> Packing:
    """Boundary-trimmed construction: keep disks whose centres lie in the centred square of ``edge``.

    The kept disks are rescaled by 1/edge onto the unit square, so that the
    box stays the unit square for every analysis; R/a is unchanged. Disks may
    overhang the square: ``phi`` counts them whole, the attribute
    ``phi_square`` only their area inside it
    (:func:`fracpack.geometry.disk_square_overlap`). Zero BC
    only: a periodic packing cut out of its torus and called periodic again
    would put disks from the two sides of the cut next to each other. ``edge`` is in
    (0, 1] (checked where it is set: :class:`fracpack.settings.TrimSettings`).
    """
    edge = float(edge)
    if packing.bc != "zero":
        raise ConfigError(f"trim applies to bc = zero only; this packing has bc = {packing.bc}")
    lo = 0.5 * (1.0 - edge)
    p = packing.positions
    keep = np.all((p >= lo) & (p < lo + edge), axis=1)
    positions, radii = (p[keep] - lo) / edge, packing.radii[keep] / edge
    attrs = dict(packing.attrs)
    # phi (written by fracpack.io.layouts.write_packing) counts the kept disks whole;
    # phi_square is the part of them inside the unit square, the area fraction an
    # analysis of the square sees
    attrs.update(trim=edge, N_untrimmed=packing.N,
                 phi_square=float(disk_square_overlap(positions, radii).sum()))
    out = Packing(positions=positions, radii=radii, attrs=attrs)
    # what the rescaling makes of a square too small for the packing's disks (phi alone
    # can exceed 1 in a valid trim: disks overhanging the square are counted whole)
    if out.N == 0:
        raise ConfigError(f"trim = {edge:g} keeps no disk: no centre of the {packing.N} lies in "
                          f"the centred square of edge {edge:g}")
    R = float(out.radii.max())
    if R >= 0.5:
        need = 2.0 * float(packing.radii[keep].max())
        raise ConfigError(f"trim = {edge:g} keeps {out.N} disks whose largest becomes "
                          f"{R:.3g} box after rescaling (phi = {out.phi:.3g}): no packing of the "
                          f"unit square; trim must be above 2 R = {need:.3g}")
    if out.N < MIN_TRIMMED:
        log.warning("trim = %g keeps only %d of %d disks: S(q), M(r) and pores of so few "
                    "disks are noise", edge, out.N, packing.N)
    return out
