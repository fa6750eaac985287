"""HDF5 layouts of packings, curves and pores, GSD export, atomic writes.

These layouts are the project's outward contract (other tools read them):

packing.h5
    datasets ``positions`` (N, 2) float64 in the unit square and ``radii``
    (N,) float64 in box units; attributes ``protocol``, ``bc``, ``phi``,
    ``D``, ``ratio``, ``N``, ``m``, ``seed``, ``trial``, ``fracpack_version``
    plus the protocol's own parameters. ``phi`` is pi sum r^2, every disk
    counted whole. A trimmed packing adds ``trim``, ``N_untrimmed`` and
    ``phi_square``: the area of the disks inside the unit square (the exact
    circle-square intersection), which ``phi`` exceeds by what overhangs the
    square's edges.
curves.h5
    datasets ``q`` (1/box), ``S``, ``S_smooth``, ``r`` (box units), ``M``, and
    ``S_defined`` (bool, per q: S has a value; False where a periodic q shell holds
    no lattice vector, and S, S_smooth are NaN there; a case file: defined in every
    trial); attributes copied from the packing plus the analysis parameters, and
    ``S_undefined`` (why, only when some q is undefined). Fits refuse a q range
    beyond the defined span and leave undefined q inside it out; figures leave
    them out.
pores.h5
    datasets ``centers`` (K, 2) in the unit square and ``radii`` (K,) in box
    units, before normalisation; attributes ``pixels``, ``F_p``, ``S_pcov``,
    ``d``, ``phi``.

Every file is written to a temporary name in the target directory and renamed
into place, so an interrupted run never leaves a half-written result.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from . import __version__

PACKING_ATTRS = ("protocol", "bc", "phi", "D", "ratio", "N", "m", "seed", "trial",
                 "fracpack_version")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path, suffix=None):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    The result gets the mode an ordinary new file gets (0o666 less the umask: 0644
    under 022), not mkstemp's private 0600, so collaborators can read it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or ".tmp",
                               dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _attr_value(v):
    if v is None:
        return "none"
    if isinstance(v, (np.generic,)):
        return v.item()
    return v


def write_h5(path, datasets: dict, attrs: dict) -> None:
    """Write ``datasets`` and ``attrs`` to an HDF5 file atomically."""
    with atomic_path(path, suffix=".h5") as tmp:
        with h5py.File(tmp, "w") as f:
            for name, data in datasets.items():
                f.create_dataset(name, data=np.asarray(data))
            for k, v in attrs.items():
                f.attrs[k] = _attr_value(v)


def read_h5(path) -> tuple[dict, dict]:
    """Return (datasets, attrs) of an HDF5 file written by :func:`write_h5`."""
    with h5py.File(path, "r") as f:
        data = {k: f[k][()] for k in f.keys()}
        attrs = {k: (v.decode() if isinstance(v, bytes) else
                     v.item() if isinstance(v, np.generic) else v)
                 for k, v in f.attrs.items()}
    return data, attrs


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
        ``protocol``, ``bc``, ``phi``, ... (see the module docstring).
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


def write_packing(path, packing: Packing) -> None:
    """Write a packing in the contract layout; ``phi``, ``N`` and the version are set here."""
    attrs = dict(packing.attrs)
    attrs["phi"] = packing.phi
    attrs["N"] = packing.N
    attrs["fracpack_version"] = __version__
    missing = [k for k in PACKING_ATTRS if k not in attrs]
    if missing:
        raise ValueError(f"packing attributes missing: {missing}")
    write_h5(path, {"positions": np.asarray(packing.positions, dtype=np.float64),
                    "radii": np.asarray(packing.radii, dtype=np.float64)}, attrs)


def read_packing(path) -> Packing:
    data, attrs = read_h5(path)
    return Packing(positions=data["positions"], radii=data["radii"], attrs=attrs)


def gsd_beside(out) -> Path:
    """The default GSD copy of a packing file: beside it, suffix ``.gsd``."""
    return Path(out).with_suffix(".gsd")


def write_gsd(path, packing: Packing) -> None:
    """A GSD copy (one frame) that OVITO and HOOMD open with the diameters set.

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
    with atomic_path(path, suffix=".gsd") as tmp:
        with gsd.hoomd.open(name=str(tmp), mode="w") as traj:
            traj.append(frame)


def write_curves(path, datasets: dict, attrs: dict) -> None:
    """Per-trial or per-case curves (see the module docstring)."""
    write_h5(path, datasets, attrs)


def write_pores(path, centers, radii, attrs: dict) -> None:
    """Pore disks in the contract layout."""
    missing = [k for k in ("pixels", "F_p", "S_pcov", "d", "phi") if k not in attrs]
    if missing:
        raise ValueError(f"pores attributes missing: {missing}")
    write_h5(path, {"centers": np.asarray(centers, dtype=np.float64).reshape(-1, 2),
                    "radii": np.asarray(radii, dtype=np.float64)}, attrs)
