"""The LAMMPS input of a CP run: the template (cp.lammps.in beside this module) filled in.

Also the files a run directory holds, by name, and the contact model the template fixes.
"""

from __future__ import annotations

import math
import re
from importlib import resources

import numpy as np


#: the contact model of docs/methods.md section 3, fixed: kn, gamma_n
KN = 1.0
GAMMA_N = 0.5

INPUT_NAME = "in.lammps"
DATA_NAME = "start.data"
LOG_NAME = "log.lammps"
THERMO_NAME = "thermo.txt"
DUMP_NAME = "final.dump"
#: LAMMPS's standard output and error
SCREEN_NAME = "screen.txt"
#: restart files are RESTART_PREFIX + step, each with its SHA-256 in RESTART_PREFIX + step +
#: CHECKSUM_SUFFIX; FINGERPRINT_NAME says which run they belong to
RESTART_PREFIX = "restart."
CHECKSUM_SUFFIX = ".sha256"
FINGERPRINT_NAME = "run.sha256"
#: the record of a finished run: its fingerprint, resume step, and the checksums of its
#: final dump and thermo table (a rerun takes them instead of running LAMMPS again)
FINISHED_NAME = "finished.json"


def collision_time(m_min: float = math.pi, kn: float = KN) -> float:
    """t_c = pi sqrt(m_min/kn); in LAMMPS units the smallest disk has m_min = pi."""
    return math.pi * math.sqrt(m_min / kn)


def collection_bounds(ratio: float, factor: float) -> list[float]:
    """Upper diameter bounds (a) of the ``multi`` size collections.

    Geometric steps of ``factor`` from 2a; the last bound lies just above the
    largest diameter 2R so every disk falls in a collection.
    """
    bounds = []
    d = 2.0 * factor
    while d < 2.0 * ratio:
        bounds.append(d)
        d *= factor
    bounds.append(2.0 * ratio * (1.0 + 1e-6))
    return bounds


def _fmt(x: float) -> str:
    return f"{float(x):.10g}"


def _read_state(restart_file: str | None) -> str:
    if restart_file is None:
        return (f"read_data       {DATA_NAME}\n"
                "# read_data gives sphere masses (4/3 pi r^3 rho) even in 2-d: set disk masses "
                "pi r^2\nset             type 1 density/disc 1.0")
    return ("# resumed: positions, velocities, masses, box and step from the restart file\n"
            f"read_restart    {restart_file}")


def _template() -> str:
    return resources.files("fracpack.cp").joinpath("cp.lammps.in").read_text()


def render_input(params, ratio: float, *, restart_file: str | None = None) -> str:
    """The LAMMPS input of one run: the template with ``params`` filled in.

    Parameters
    ----------
    params : fracpack.settings.CPParams
    ratio : float
        R/a of the disk set (sets the ``multi`` collections).
    restart_file : str, optional
        Resume from this restart file of the run directory (positions, velocities, box and
        step) and append to the thermo table; default: start from the data file.

    Returns
    -------
    str
        Deterministic text; file names in it are relative to the run directory.
    """
    if params.neighbor == "multi":
        bounds = collection_bounds(ratio, params.collection_ratio)
        collections = f" collection/interval {len(bounds)} " + " ".join(_fmt(b) for b in bounds)
    else:
        collections = ""
    values = {
        "summary": " ".join(f"{k}={v}" for k, v in sorted(params.attrs().items())),
        "read_state": _read_state(restart_file),
        "thermo_mode": "file" if restart_file is None else "append",
        "restart": (f"restart         {params.restart_every} {RESTART_PREFIX}*"
                    if params.restart_every else "# no restart files (cp.restart_every = 0)"),
        "thermo_file": THERMO_NAME,
        "dump_file": DUMP_NAME,
        "skin": _fmt(params.skin),
        "neighbor": params.neighbor,
        "collections": collections,
        "comm_mode": "multi" if params.neighbor == "multi" else "single",
        "timestep": _fmt(params.dt_fraction * collision_time()),
        "pressure": _fmt(params.pressure),
        "pdamp": _fmt(params.pdamp),
        "modulus": _fmt(params.modulus),
        "stop_ke": "ke_all" if params.stop_on == "all" else "ke_contact",
        "ke_threshold": _fmt(params.ke_threshold),
        "pressure_tol": _fmt(params.pressure_tol),
        "thermo_every": str(int(params.check_every)),
        "max_steps": str(int(params.max_steps)),
    }
    text = _template()
    missing = sorted(set(re.findall(r"@(\w+)@", text)) - set(values))
    if missing:
        raise KeyError(f"template placeholders without a value: {missing}")
    return re.sub(r"@(\w+)@", lambda m: values[m.group(1)], text)


def data_text(positions: np.ndarray, radii: np.ndarray, box: float) -> str:
    """A LAMMPS data file (atom_style sphere) of disks in [0, box)^2, LAMMPS units.

    The z extent is +-2R: LAMMPS needs a finite thickness for its bins even in 2-d.
    """
    n = len(radii)
    zext = 2.0 * float(radii.max())
    lines = [
        "fracpack CP start (lj units, a = 1)", "",
        f"{n} atoms", "1 atom types", "",
        f"0 {box:.17g} xlo xhi", f"0 {box:.17g} ylo yhi", f"{-zext:.17g} {zext:.17g} zlo zhi", "",
        "Atoms # sphere", "",
    ]
    body = "\n".join(f"{i + 1} 1 {2.0 * r:.17g} 1 {x:.17g} {y:.17g} 0"
                     for i, (r, x, y) in enumerate(zip(radii, positions[:, 0], positions[:, 1])))
    return "\n".join(lines) + "\n" + body + "\n"
