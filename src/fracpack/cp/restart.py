"""Restart files of a CP run: which are complete and intact, which run they belong to,
resuming, and the record of a finished run.

Every ``restart_every`` steps LAMMPS writes ``restart.<step>`` into the run directory;
fracpack records the SHA-256 of each complete one beside it (``restart.<step>.sha256``)
as soon as it sees it, and keeps the two newest; ``run.sha256`` (:func:`fingerprint` of
the input and the start) records which run they belong to. A run started again with the
same input and start resumes from the newest complete restart file whose content still
has its checksum; a damaged one (or fingerprint, or thermo table) is set aside as
``<name>.unreadable`` with a sentence. A finished run keeps its final state and thermo
table with their checksums in ``finished.json``: a rerun (after Snakemake removed the
outputs of an interrupted workflow) takes them instead of running LAMMPS again
(:mod:`fracpack.cp`, "Resuming").
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

from .parse import is_thermo_row, thermo_lines
from .render import (CHECKSUM_SUFFIX, DUMP_NAME, FINGERPRINT_NAME, FINISHED_NAME,
                     RESTART_PREFIX, THERMO_NAME)
from .workdir import UNREADABLE, run_files, set_aside, write_run_file

log = logging.getLogger("fracpack.cp")

#: LAMMPS writes this string at the start and the end of every complete restart file
RESTART_MAGIC = b"LammpS RestartT"


def fingerprint(input_text: str, data: str) -> str:
    """What identifies a run: the SHA-256 of its fresh input and its data file."""
    return hashlib.sha256((input_text + data).encode()).hexdigest()


def file_sha256(path: Path) -> str:
    """The SHA-256 of a file's content (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _step_named(workdir) -> list[tuple[int, Path]]:
    """Every file ``restart.<step>`` of a run directory, complete or not, as (step, path)."""
    found = []
    for path in Path(workdir).glob(RESTART_PREFIX + "*"):
        step = path.name[len(RESTART_PREFIX):]
        if step.isdigit():
            found.append((int(step), path))
    return found


def _checksum_path(path: Path) -> Path:
    return path.with_name(path.name + CHECKSUM_SUFFIX)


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


def record_checksums(workdir: Path) -> None:
    """Record the SHA-256 of each complete restart file that has none yet (run while
    LAMMPS runs, every fraction of a second: a file LAMMPS finished is hashed before it
    can be damaged)."""
    for _, path in restart_files(workdir):
        check = _checksum_path(path)
        if not check.exists():
            write_run_file(check, file_sha256(path) + "\n")


def _recorded(path: Path) -> str | None:
    """The checksum recorded for a restart file, or None."""
    try:
        return _checksum_path(path).read_bytes().decode().strip()
    except (OSError, UnicodeDecodeError):
        return None


def checked_restarts(workdir: Path) -> list[tuple[int, Path]]:
    """The complete restart files whose content has its recorded checksum, newest first."""
    return [(step, path) for step, path in restart_files(workdir)
            if _recorded(path) == file_sha256(path)]


def set_aside_restart(path: Path) -> Path:
    """Set a restart file aside with its checksum (:func:`fracpack.cp.workdir.set_aside`):
    LAMMPS may write a new file of that step, which must get a checksum of its own."""
    if _checksum_path(path).exists():
        set_aside(_checksum_path(path))
    return set_aside(path)


def _sort_out(workdir: Path) -> list[tuple[int, Path]]:
    """Before a resume: the intact restart files, newest first; the rest is removed (cut
    short by a kill) or set aside (no checksum, or content that differs from it), and a
    checksum without its file is removed."""
    complete = restart_files(workdir)
    paths = {path for _, path in complete}
    for _, path in _step_named(workdir):
        if path not in paths:
            path.unlink()
    for check in Path(workdir).glob(RESTART_PREFIX + "*" + CHECKSUM_SUFFIX):
        step = check.name[len(RESTART_PREFIX):-len(CHECKSUM_SUFFIX)]
        if step.isdigit() and not check.with_name(RESTART_PREFIX + step).exists():
            check.unlink()
    found = []
    for step, path in complete:
        recorded = _recorded(path)
        if recorded is None:
            log.info("CP: %s has no checksum (fracpack stopped before recording it); set "
                     "aside as %s, not resumed from", path, set_aside(path))
        elif recorded != file_sha256(path):
            log.warning("CP: %s differs from its checksum (damaged); set aside as %s", path,
                        set_aside_restart(path))
        else:
            found.append((step, path))
    return found


def prune_restarts(workdir: Path, keep: int = 2) -> None:
    """Delete all but the ``keep`` newest complete restart files with a checksum (and the
    newer ones still waiting for theirs), and incomplete ones older than the newest
    complete one (a newer incomplete one may be being written), with their checksums."""
    complete = restart_files(workdir)
    checked = [(step, path) for step, path in complete if _checksum_path(path).exists()]
    kept = {path for _, path in checked[:keep]}
    newest_checked = checked[0][0] if checked else -1
    kept |= {path for step, path in complete if step > newest_checked}
    complete_paths = {path for _, path in complete}
    newest = complete[0][0] if complete else -1
    for step, path in _step_named(workdir):
        if path not in kept and (step < newest or path in complete_paths):
            path.unlink(missing_ok=True)
            _checksum_path(path).unlink(missing_ok=True)


def _read_fingerprint(workdir: Path) -> str | None:
    """The fingerprint of the run in ``workdir``; None if there is none, or a damaged one
    (set aside with a sentence)."""
    path = workdir / FINGERPRINT_NAME
    try:
        text = path.read_bytes().decode("ascii").strip()
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError):
        text = ""
    if len(text) == 64 and all(c in "0123456789abcdef" for c in text):
        return text
    log.warning("CP: %s is damaged (not a SHA-256); set aside as %s, and what it described "
                "is not resumed", path, set_aside(path))
    return None


def resumable(workdir: Path, fingerprint: str) -> list[tuple[int, Path]]:
    """Intact restart files of an earlier run of the same input and start, newest first
    (:func:`_sort_out`); none if the fingerprint differs or is damaged."""
    return _sort_out(workdir) if _read_fingerprint(workdir) == fingerprint else []


def start_record(workdir: Path, fingerprint: str) -> None:
    """Record which run the restart files that will follow belong to."""
    write_run_file(workdir / FINGERPRINT_NAME, fingerprint + "\n")


def clear_run(workdir: Path) -> None:
    """Remove what an earlier run left in ``workdir``: its run files, nothing else (the
    files set aside as damaged stay, to be looked at, until set aside again)."""
    for path in run_files(workdir):
        if not path.name.endswith(UNREADABLE):
            path.unlink()


def truncate_thermo(path: Path, step: int) -> None:
    """Drop the thermo rows from ``step`` on (the resumed run writes the row of its first
    step again, and the rows after it came from the interrupted run), and a last line cut
    short by the kill."""
    keep = [line for line in thermo_lines(path)
            if not is_thermo_row(line) or float(line.split()[0]) < step]
    write_run_file(path, "".join(line + "\n" for line in keep))


def record_finished(workdir: Path, fingerprint: str, resumed_from: int) -> None:
    """Keep a finished run: delete its restart files, record its final dump and thermo
    table (checksummed) as the result of ``fingerprint``."""
    for _, path in _step_named(workdir):
        path.unlink()
        _checksum_path(path).unlink(missing_ok=True)
    record = {"fingerprint": fingerprint, "resumed_from_step": int(resumed_from),
              "sha256": {name: file_sha256(workdir / name) for name in (DUMP_NAME, THERMO_NAME)}}
    write_run_file(workdir / FINISHED_NAME, json.dumps(record, indent=1) + "\n")


def finished_run(workdir: Path, fingerprint: str) -> int | None:
    """The resume step of the finished run of ``fingerprint`` in ``workdir``, if its final
    dump and thermo table are there with their recorded checksums; else None (a damaged
    record is set aside with a sentence)."""
    path = workdir / FINISHED_NAME
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_bytes().decode())
        if record["fingerprint"] != fingerprint:
            return None
        intact = all(file_sha256(workdir / name) == record["sha256"][name]
                     for name in (DUMP_NAME, THERMO_NAME))
        step = int(record["resumed_from_step"])
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        intact = False
    if not intact:
        log.warning("CP: the record of a finished run %s, or the files it names, is damaged; "
                    "set aside as %s, running again", path, set_aside(path))
        return None
    return step
