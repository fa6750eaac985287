"""Atomic writes and path safety: how every output of fracpack is written.

Output paths are checked before any work (:func:`check_outputs`). The outputs of one
command are written as a set (:func:`output_set`): temporary names in the target
directories first, then the renames, so an interrupted or failed run never leaves a
half-written result, and leftover temporary files of a killed run are removed by the
next write (:func:`remove_leftovers`), never those of a live process.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import socket
import stat
import tempfile
import time
from pathlib import Path

from ..errors import UnsafeOutput, WriteFailed

log = logging.getLogger("fracpack")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: a temporary file of :func:`output_set` beside ``name``:
#: ``.{name}.{pid}@{host}.{8 random}{suffix}`` (mkstemp's alphabet): the process that
#: writes it and its host, so that a clean-up removes only what no live process owns
_TEMP_NAME = r"\.{name}\.(?P<pid>\d+)@(?P<host>[A-Za-z0-9-]+)\.[a-z0-9_]{{8}}(\.[A-Za-z0-9]+)?"
#: age after which a temporary of another host (a shared file system) counts as left over:
#: a write of one output set takes seconds, and that host's process cannot be asked
FOREIGN_AGE_S = 24 * 3600


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname().split(".")[0])[:63] or "host"


def _temp_pattern(path: Path) -> re.Pattern:
    return re.compile(_TEMP_NAME.format(name=re.escape(path.name)))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):   # another user's process; a huge number
        return True
    return True


def _owned(match: re.Match, entry: os.DirEntry) -> bool:
    """Whether a temporary may still be written: its process lives (this host), or it is
    younger than :data:`FOREIGN_AGE_S` (another host)."""
    if match["host"] == _host():
        return _alive(int(match["pid"]))
    try:
        return time.time() - entry.stat(follow_symlinks=False).st_mtime < FOREIGN_AGE_S
    except FileNotFoundError:
        return True


def remove_leftovers(path) -> list[Path]:
    """Remove the temporary files an interrupted write of ``path`` left beside it.

    Run before each new write of ``path``. A temporary whose process still runs (two
    scenes sharing a results directory, two commands writing one output) is left alone:
    only those of dead processes (or another host's, a day old) go. Returns the removed
    paths.
    """
    path = Path(path)
    pattern = _temp_pattern(path)
    removed = []
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        for entry in os.scandir(path.parent):
            match = pattern.fullmatch(entry.name)
            if match and entry.is_file(follow_symlinks=False) and not _owned(match, entry):
                with contextlib.suppress(FileNotFoundError):   # another clean-up was first
                    os.unlink(entry.path)
                    removed.append(Path(entry.path))
                    log.info("removed %s, left by an interrupted write of %s", entry.path, path)
    return removed


@contextlib.contextmanager
def output_set(paths):
    """Yield one temporary path beside each of ``paths``; rename them all into place on success.

    The outputs of one command are written as a set: if the block raises (or the
    process is stopped), no new output is renamed into place and every temporary file
    is removed. A kill -9 leaves its temporary files; the next write of the same
    output removes them (:func:`remove_leftovers`). The results get the mode an
    ordinary new file gets (0o666 less the umask: 0644 under 022), not mkstemp's
    private 0600, so collaborators can read them.
    """
    paths = [Path(p) for p in paths]
    tmps = []
    try:
        for path in paths:
            path.parent.mkdir(parents=True, exist_ok=True)
            remove_leftovers(path)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}@{_host()}.",
                                       suffix=path.suffix or ".tmp", dir=path.parent)
            os.close(fd)
            tmps.append(Path(tmp))
        yield tmps
        mode = 0o666 & ~_umask()
        for tmp in tmps:
            os.chmod(tmp, mode)
        for tmp, path in zip(tmps, paths):
            os.replace(tmp, path)
    except (OSError, RuntimeError) as err:
        reason = _write_failure(err)
        if reason is None:
            raise
        raise WriteFailed(paths, reason) from err
    finally:
        for tmp in tmps:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)


def _write_failure(err: Exception) -> str | None:
    """The OS's reason for a failed write: an OSError's, or that of h5py's RuntimeError
    for a failed file write (HDF5 reports it so); None for any other error."""
    found = re.search(r"file write failed.*error message = '([^']*)'", str(err), re.S)
    if found:
        return found[1]
    return err.strerror or str(err) if isinstance(err, OSError) and err.errno else None


def _file_kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _identity(path: Path):
    """(resolved path, (device, inode) or None): what two names of one file share."""
    try:
        st = os.stat(path)
        return path.resolve(), (st.st_dev, st.st_ino)
    except OSError:
        return path.resolve(), None


def _named(paths: dict) -> list[tuple[str, Path]]:
    """(option, path) pairs of {option: path, list of paths or None}."""
    out = []
    for option, value in paths.items():
        values = value if isinstance(value, (list, tuple)) else [value]
        out += [(option, v) for v in values if v is not None]
    return out


def check_outputs(inputs: dict, outputs: dict, *, others: dict | None = None) -> None:
    """Refuse, before any work, output paths that would destroy data or cannot be written.

    Each output must be a non-empty path that is not an existing directory, device or
    other non-regular file, whose directory exists or can be made and is writable, and
    that is none of the command's inputs and none of its other outputs (the same
    resolved path or the same file by device and inode: symbolic and hard links too).

    Parameters
    ----------
    inputs, outputs : dict
        Option or argument name ("packing", "--out", "--gsd") to a path, a list of
        paths, or None (not used).
    others : dict, optional
        Outputs of the command checked elsewhere, which ``outputs`` must not be.

    Raises
    ------
    UnsafeOutput
        Naming the option and the path.
    """
    seen = {}
    for role, paths in (("input", inputs), ("output", others or {})):
        for option, path in _named(paths):
            resolved, inode = _identity(Path(path))
            seen[resolved] = seen[inode] = f"the {role} {option} {path}"
    for option, path in _named(outputs):
        if not str(path).strip():
            raise UnsafeOutput(f"{option}: an empty path; give a file name")
        path = Path(path)
        where = f"{option} {path}"
        if os.path.lexists(path):
            try:
                mode = os.stat(path).st_mode
            except OSError:
                mode = stat.S_IFREG   # a dangling symbolic link: the rename replaces the link
            if not stat.S_ISREG(mode):
                raise UnsafeOutput(f"{where} is {_file_kind(mode)}; fracpack writes regular "
                                   f"files only (give a file path)")
        parent = path.resolve().parent
        while not parent.exists():
            parent = parent.parent
        if not parent.is_dir():
            raise UnsafeOutput(f"{where}: {parent} is not a directory, so the file cannot be made")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise UnsafeOutput(f"{where}: directory {parent} is not writable")
        resolved, inode = _identity(path)
        for key in (resolved, inode):
            if key is not None and key in seen:
                raise UnsafeOutput(f"{where} is the same file as {seen[key]}; writing it would "
                                   f"destroy that one (give another path)")
        seen[resolved] = f"the output {where}"
        if inode is not None:
            seen[inode] = seen[resolved]


def check_workdir(workdir, option: str, files: dict) -> None:
    """Refuse, before any work, a work directory that is one of a command's files, holds
    one, or lies under one (the same resolved path: symbolic links followed).

    Parameters
    ----------
    workdir : path
    option : str
        How the work directory was given, for the message.
    files : dict
        The command's inputs and outputs, as for :func:`check_outputs`.

    Raises
    ------
    UnsafeOutput
        Naming both paths.
    """
    work = Path(workdir).resolve()
    for name, path in _named(files):
        resolved = Path(path).resolve()
        if resolved == work:
            relation = "is"
        elif work in resolved.parents:
            relation = "holds"
        elif resolved in work.parents:
            relation = "lies under"
        else:
            continue
        raise UnsafeOutput(f"{option} {workdir} {relation} {name} {path}: the run directory "
                           "and the command's files must be apart (give another --workdir, or "
                           "another path for the file)")
