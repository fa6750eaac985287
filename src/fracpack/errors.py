"""Every exception type of fracpack, on the ground floor: any module may raise or catch them.

* :class:`ConfigError`: an input outside its allowed range (a setting, an option, a
  packing no stage can use); the message names the field. :class:`UnsafeOutput` and
  :class:`InvalidFile` are kinds of it (an output path, an input file).
* :class:`PackingFailed`: a DT packing whose target packing fraction is not reachable.
* :class:`CPError`: a LAMMPS run that failed or left an unusable state;
  :class:`CPInterrupted`: one stopped by SIGTERM, Ctrl-C or the end of its workflow (it
  resumes when run again).
"""

from __future__ import annotations

from pathlib import Path


class ConfigError(ValueError):
    """An input outside its allowed range; the message names the field."""


class UnsafeOutput(ConfigError):
    """An output path that would destroy data or cannot be written; names the option."""


class InvalidFile(ConfigError):
    """An input file that is not what the command reads: the message names the file, the
    dataset or attribute, and what is wrong."""

    def __init__(self, path, layout, what: str, problem: str):
        """``layout``: the :class:`fracpack.io.layouts.Layout` read, or None."""
        self.path = Path(path)
        self.missing = None     # the name of a missing dataset
        kind = f"{layout.name} file" if layout else "file"
        super().__init__(f"{kind} {path}: {what} {problem}" if what else
                         f"{kind} {path} {problem}")


class WriteFailed(OSError):
    """Outputs that could not be written (a full disk, a file-size limit, a read-only file
    system): none of them was renamed into place."""

    def __init__(self, paths, reason: str):
        names = ", ".join(map(str, paths))
        super().__init__(f"cannot write {names}: {reason}; "
                         f"{'none of them was' if len(paths) > 1 else 'it was not'} written "
                         "(free space, or write elsewhere)")


class PackingFailed(RuntimeError):
    """The target packing fraction is not reachable: not every disk found a place."""

    def __init__(self, message, placed, radius, positions=None):
        super().__init__(message)
        self.placed = placed
        self.radius = radius
        #: centres of the disks placed before the failure, shape (placed, 2)
        self.positions = positions
        #: the failed run's statistics (``fracpack.dt.place.DTStats``, set by its ``pack``)
        self.stats = None


class CPError(RuntimeError):
    """A LAMMPS run that failed or whose final state is unusable; the message names its log."""


class CPInterrupted(CPError):
    """SIGTERM (Slurm's scancel or time limit, a job cancel), SIGINT (Ctrl-C), or the end of
    the workflow that started the run, while LAMMPS ran; the run resumes when started again."""
