"""The GSD copy of a packing, for OVITO and HOOMD (written beside packing.h5 by default).

:func:`fracpack.io.layouts.write_packing` writes it in the same set as the HDF5 file
(:func:`fracpack.io.atomic.output_set`): both or neither.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..packing import Packing


def gsd_beside(out) -> Path:
    """The default GSD copy of a packing file: beside it, suffix ``.gsd``."""
    return Path(out).with_suffix(".gsd")


def write_gsd_frame(tmp, packing: Packing) -> None:
    """A GSD copy (one frame) that OVITO and HOOMD open with the diameters set, written to
    ``tmp`` as it is (the caller's temporary name of an output set).

    The box is the unit square centred on the origin, as GSD requires, with
    a zero z extent (2-d).
    """
    import gsd.hoomd

    frame = gsd.hoomd.Frame()
    n = packing.N
    frame.particles.N = n
    pos = np.zeros((n, 3), dtype=np.float32)
    pos[:, :2] = packing.positions - 0.5
    frame.particles.position = pos
    frame.particles.diameter = (2.0 * packing.radii).astype(np.float32)
    frame.particles.types = ["A"]
    frame.particles.typeid = np.zeros(n, dtype=np.uint32)
    frame.configuration.box = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    frame.configuration.dimensions = 2
    with gsd.hoomd.open(name=str(tmp), mode="w") as traj:
        traj.append(frame)
