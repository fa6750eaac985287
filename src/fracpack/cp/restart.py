"""Restart files of a CP run: which are complete, which run they belong to, resuming.

Every ``restart_every`` steps LAMMPS writes ``restart.<step>`` into the run directory;
the two newest complete ones are kept, and ``run.sha256`` (:func:`fingerprint` of the
input and the start) records which run they belong to. A run started again with the
same input and start resumes from the newest complete, readable one
(:mod:`fracpack.cp`, "Resuming").
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from .parse import is_thermo_row
from .render import DUMP_NAME, LOG_NAME, RESTART_PREFIX, THERMO_NAME

FINGERPRINT_NAME = "run.sha256"
#: LAMMPS writes this string at the start and the end of every complete restart file
RESTART_MAGIC = b"LammpS RestartT"


def fingerprint(input_text: str, data: str) -> str:
    """What identifies a run: the SHA-256 of its fresh input and its data file."""
    return hashlib.sha256((input_text + data).encode()).hexdigest()


def _step_named(workdir) -> list[tuple[int, Path]]:
    """Every file ``restart.<step>`` of a run directory, complete or not, as (step, path)."""
    found = []
    for path in Path(workdir).glob(RESTART_PREFIX + "*"):
        step = path.name[len(RESTART_PREFIX):]
        if step.isdigit():
            found.append((int(step), path))
    return found


def restart_files(workdir) -> list[tuple[int, Path]]:
    """The complete restart files of a run directory, newest first, as (step, path).

    A restart file is complete when it ends with LAMMPS's magic string (it writes it last);
    one cut short by a kill is left out.
    """
    return sorted(((step, path) for step, path in _step_named(workdir)
                   if _is_complete_restart(path)), reverse=True)


def _is_complete_restart(path: Path) -> bool:
    try:
        size = path.stat().st_size
        with open(path, "rb") as f:
            head = f.read(len(RESTART_MAGIC))
            f.seek(max(0, size - len(RESTART_MAGIC) - 1))
            tail = f.read()
    except OSError:
        return False
    return head == RESTART_MAGIC and RESTART_MAGIC in tail


def prune_restarts(workdir: Path, keep: int = 2) -> None:
    """Delete all but the ``keep`` newest complete restart files, and incomplete ones older
    than the newest complete one (a newer incomplete one may be being written)."""
    complete = restart_files(workdir)
    kept = {path for _, path in complete[:keep]}
    complete_paths = {path for _, path in complete}
    newest = complete[0][0] if complete else -1
    for step, path in _step_named(workdir):
        if path not in kept and (step < newest or path in complete_paths):
            path.unlink(missing_ok=True)


def resumable(workdir: Path, fingerprint: str) -> list[tuple[int, Path]]:
    """Complete restart files of an earlier run of the same input and start, newest first."""
    try:
        same = (workdir / FINGERPRINT_NAME).read_text().strip() == fingerprint
    except OSError:
        same = False
    return restart_files(workdir) if same else []


def clear_run(workdir: Path) -> None:
    """Remove what an earlier run left in ``workdir`` (its thermo table, dump, log, restarts)."""
    for name in (THERMO_NAME, DUMP_NAME, LOG_NAME, FINGERPRINT_NAME):
        (workdir / name).unlink(missing_ok=True)
    for path in workdir.glob(RESTART_PREFIX + "*"):
        path.unlink()


def truncate_thermo(path: Path, step: int) -> None:
    """Drop the thermo rows from ``step`` on: the resumed run writes the row of its first step
    again, and the rows after it came from the interrupted run."""
    if not path.exists():
        return
    keep = [line for line in path.read_text().splitlines()
            if not is_thermo_row(line) or float(line.split()[0]) < step]
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(line + "\n" for line in keep))
    tmp.replace(path)


def forget(workdir: Path) -> None:
    """Delete the restart files and the fingerprint of a finished run: nothing to resume."""
    for _, path in restart_files(workdir):
        path.unlink()
    (workdir / FINGERPRINT_NAME).unlink(missing_ok=True)
