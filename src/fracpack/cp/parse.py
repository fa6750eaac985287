"""What a LAMMPS run of CP writes, read back: the thermo table and the final dump."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def is_thermo_row(line: str) -> bool:
    """A data row of the thermo table (not blank, not its title or a header)."""
    return bool(line.strip()) and not line.startswith("#") and not line.startswith("step")


#: the columns of a thermo row: step phi P KE KE_contact n_contact L
THERMO_COLUMNS = 7


def thermo_lines(path) -> list[str]:
    """The complete lines of a thermo table (none if it does not exist): a last line without
    its newline is one a killed run was writing, and is left out.

    Raises
    ------
    ValueError
        The file is not text (random bytes).
    """
    path = Path(path)
    if not path.exists():
        return []
    try:
        text = path.read_bytes().decode("ascii")
    except UnicodeDecodeError as err:
        raise ValueError(f"{path} is not a thermo table (byte {err.start} is not text)") from None
    lines = text.splitlines()
    if lines and not text.endswith("\n"):
        lines.pop()
    return lines


def read_thermo(path) -> np.ndarray:
    """The thermo table as an array of shape (T, 7); empty (0, 7) if no row was written.

    A last line without its newline is left out (:func:`thermo_lines`).

    Raises
    ------
    ValueError
        A damaged table: a line that is not a row of 7 numbers; the message names it.
    """
    rows = []
    for k, line in enumerate(thermo_lines(path), start=1):
        if not is_thermo_row(line):
            continue
        try:
            row = [float(v) for v in line.split()]
        except ValueError:
            row = []
        if len(row) != THERMO_COLUMNS:
            raise ValueError(f"{path}, line {k} ({line[:60]!r}) is not a row of "
                             f"{THERMO_COLUMNS} numbers")
        rows.append(row)
    return np.array(rows, dtype=np.float64).reshape(-1, THERMO_COLUMNS)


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
