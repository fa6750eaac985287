"""What a LAMMPS run of CP writes, read back: the thermo table and the final dump."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def is_thermo_row(line: str) -> bool:
    """A data row of the thermo table (not blank, not its title or a header)."""
    return bool(line.strip()) and not line.startswith("#") and not line.startswith("step")


def read_thermo(path) -> np.ndarray:
    """The thermo table as an array of shape (T, 7); empty (0, 7) if no row was written.

    A last line without its newline is one a killed run was writing: it is left out.
    """
    rows = []
    path = Path(path)
    if path.exists():
        text = path.read_text()
        lines = text.splitlines()
        if lines and not text.endswith("\n"):
            lines.pop()
        for line in lines:
            if is_thermo_row(line):
                rows.append([float(v) for v in line.split()])
    return np.array(rows, dtype=np.float64).reshape(-1, 7)


def read_dump(path):
    """Parse the final ``write_dump`` (columns id radius mass x y vx vy), sorted by id.

    Returns
    -------
    step : int
    box : ndarray, shape (3, 2)
        lo, hi per dimension.
    cols : dict of ndarray
    """
    text = Path(path).read_text().splitlines()
    step = int(text[text.index("ITEM: TIMESTEP") + 1])
    n = int(text[text.index("ITEM: NUMBER OF ATOMS") + 1])
    ib = next(i for i, s in enumerate(text) if s.startswith("ITEM: BOX BOUNDS"))
    box = np.array([[float(v) for v in text[ib + 1 + k].split()[:2]] for k in range(3)])
    ia = next(i for i, s in enumerate(text) if s.startswith("ITEM: ATOMS"))
    names = text[ia].split()[2:]
    data = np.array([line.split() for line in text[ia + 1: ia + 1 + n]], dtype=np.float64)
    data = data.reshape(-1, len(names))
    if len(data) != n:
        raise ValueError(f"{len(data)} atom rows where the header says {n}")
    data = data[np.argsort(data[:, names.index("id")], kind="stable")]
    return step, box, {k: data[:, j] for j, k in enumerate(names)}
