"""The work directory of a CP run: fracpack's own, and one run's at a time.

A work directory holds the files a CP run writes (:func:`is_run_file`) and the marker
:data:`MARKER_NAME`, which says the directory is fracpack's and is the lock of the run that
uses it. A run takes a directory that does not exist (it makes it), an empty one, or one
with the marker; any other is refused before any work, so ``--workdir .`` among other
files cannot lose them. Only fracpack's own file names are ever removed there, and a
symbolic link under one of them is removed (not followed) before the run writes, so its
target is never overwritten. While a run holds the lock (``flock``, released by the kernel
however the run ends) a second run on the same directory is refused with a sentence that
names the first.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import stat
import sys
from pathlib import Path

from ..errors import UnsafeOutput, WriteFailed
from .render import (CHECKSUM_SUFFIX, DATA_NAME, DUMP_NAME, FINGERPRINT_NAME, FINISHED_NAME,
                     INPUT_NAME, LOG_NAME, RESTART_PREFIX, SCREEN_NAME, THERMO_NAME)

#: the marker and lock of a CP work directory; holds the pid and command line of its run
MARKER_NAME = "fracpack-cp.lock"
#: what a set-aside (damaged) file is renamed to: its name plus this
UNREADABLE = ".unreadable"
#: the temporary name of a file being replaced: its name plus this
TEMPORARY = ".tmp"

_RUN_FILE = re.compile(
    "(" + "|".join(re.escape(n) for n in (INPUT_NAME, DATA_NAME, LOG_NAME, THERMO_NAME,
                                          DUMP_NAME, SCREEN_NAME, FINGERPRINT_NAME,
                                          FINISHED_NAME))
    + "|" + re.escape(RESTART_PREFIX) + r"\d+(" + re.escape(CHECKSUM_SUFFIX) + ")?)"
    + "(" + re.escape(UNREADABLE) + "|" + re.escape(TEMPORARY) + ")?")


def is_run_file(name: str) -> bool:
    """A name a CP run writes in its work directory (the marker aside)."""
    return _RUN_FILE.fullmatch(name) is not None


def run_files(workdir: Path) -> list[Path]:
    """The entries of ``workdir`` with a run file's name."""
    return [workdir / name for name in sorted(os.listdir(workdir)) if is_run_file(name)]


def set_aside(path: Path) -> Path:
    """Rename a damaged run file to its name plus :data:`UNREADABLE`; the new path."""
    target = path.with_name(path.name + UNREADABLE)
    os.replace(path, target)
    return target


def write_run_file(path: Path, text: str) -> None:
    """Write ``text`` to the run file ``path`` through a temporary name, so that it is
    never half-written.

    Raises
    ------
    WriteFailed
        The OS refused the write (a full disk, a read-only file system), naming ``path``;
        no temporary is left.
    """
    tmp = path.with_name(path.name + TEMPORARY)
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise WriteFailed([path], err.strerror or str(err)) from err


def _refuse_foreign(workdir: Path) -> None:
    """Refuse a directory that is neither new, empty, nor marked as fracpack's, or that
    cannot be made."""
    if not workdir.exists():
        try:
            workdir.mkdir(parents=True)
        except OSError as err:
            raise UnsafeOutput(f"--workdir {workdir} cannot be made ({err.strerror}); give a "
                               "writable --workdir") from None
        return
    if not workdir.is_dir():
        raise UnsafeOutput(f"the work directory {workdir} exists and is not a directory; "
                           "give another --workdir")
    entries = sorted(os.listdir(workdir))
    if entries and MARKER_NAME not in entries:
        shown = ", ".join(entries[:4]) + (", ..." if len(entries) > 4 else "")
        raise UnsafeOutput(f"--workdir {workdir} holds {len(entries)} files that fracpack did "
                           f"not put there ({shown}; no {MARKER_NAME}): a CP work directory "
                           "must be new, empty or one fracpack made, so that nothing else in "
                           "it is overwritten or removed; give another --workdir")


def _replaceable(workdir: Path) -> None:
    """Remove symbolic links under run-file names; refuse a run file that is no file."""
    for path in run_files(workdir):
        mode = os.lstat(path).st_mode
        if stat.S_ISLNK(mode):
            path.unlink()          # the link, not its target: the run writes a new file
        elif not stat.S_ISREG(mode):
            raise UnsafeOutput(f"--workdir {workdir}: {path.name} is not a regular file; "
                               "remove it or give another --workdir")


@contextlib.contextmanager
def claimed(workdir):
    """Hold ``workdir`` as the work directory of this run: checked, marked and locked.

    Yields
    ------
    Path
        The work directory.

    Raises
    ------
    UnsafeOutput
        The directory holds files fracpack did not write, a run file that is not a
        regular file, or is in use by another run (named by its pid and command line).
    """
    workdir = Path(workdir)
    _refuse_foreign(workdir)
    marker = workdir / MARKER_NAME
    try:
        fd = os.open(marker, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
    except OSError as err:
        raise UnsafeOutput(f"--workdir {workdir}: cannot open its marker {MARKER_NAME} "
                           f"({err.strerror}); give another --workdir") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 4096, 0).decode(errors="replace").strip() or "a process"
            raise UnsafeOutput(f"--workdir {workdir} is in use by another CP run ({holder}); "
                               "wait for it to end, or stop it, or give another "
                               "--workdir") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()}: {' '.join(sys.argv)}\n".encode(), 0)
        _replaceable(workdir)
        yield workdir
    finally:
        os.close(fd)
