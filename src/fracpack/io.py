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

Every input is read through one validating reader (:func:`read_h5` with a
:class:`Layout`, :func:`read_packing`): only the layout's datasets are read, each
checked for type, shape, values and size before use, and a file that is not what
the command reads is refused with an :class:`InvalidFile` naming the file, the
dataset or attribute and what is wrong. Output paths are checked before any work
(:func:`check_outputs`). The outputs of one command are written as a set
(:func:`output_set`): temporary names in the target directories first, then the
renames, so an interrupted or failed run never leaves a half-written result, and
leftover temporary files of a killed run are removed by the next write.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import stat
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .disks import ConfigError

log = logging.getLogger("fracpack")

PACKING_ATTRS = ("protocol", "bc", "phi", "D", "ratio", "N", "m", "seed", "trial",
                 "fracpack_version")


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: a temporary file of :func:`output_set` beside ``name``: ``.{name}.{8 random}{suffix}``
#: (mkstemp's alphabet); older fracpack versions used the same names
_TEMP_NAME = r"\.{name}\.[a-z0-9_]{{8}}(\.[A-Za-z0-9]+)?"


def _temp_pattern(path: Path) -> re.Pattern:
    return re.compile(_TEMP_NAME.format(name=re.escape(path.name)))


def remove_leftovers(path) -> list[Path]:
    """Remove the temporary files an interrupted write of ``path`` left beside it.

    Run before each new write of ``path``: such a file only ever belongs to a write of
    the same output, and two commands writing one output at the same time are not
    supported (the workflow never runs them). Returns the removed paths.
    """
    path = Path(path)
    pattern = _temp_pattern(path)
    removed = []
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        for entry in os.scandir(path.parent):
            if pattern.fullmatch(entry.name) and entry.is_file(follow_symlinks=False):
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
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix or ".tmp",
                                       dir=path.parent)
            os.close(fd)
            tmps.append(Path(tmp))
        yield tmps
        mode = 0o666 & ~_umask()
        for tmp in tmps:
            os.chmod(tmp, mode)
        for tmp, path in zip(tmps, paths):
            os.replace(tmp, path)
    finally:
        for tmp in tmps:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)


class UnsafeOutput(ConfigError):
    """An output path that would destroy data or cannot be written; names the option."""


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


def _attr_value(v):
    if v is None:
        return "none"
    if isinstance(v, (np.generic,)):
        return v.item()
    return v


def _h5_to(tmp, datasets: dict, attrs: dict) -> None:
    with h5py.File(tmp, "w") as f:
        for name, data in datasets.items():
            f.create_dataset(name, data=np.asarray(data))
        for k, v in attrs.items():
            f.attrs[k] = _attr_value(v)


def write_h5(path, datasets: dict, attrs: dict) -> None:
    """Write ``datasets`` and ``attrs`` to an HDF5 file atomically."""
    with output_set([path]) as (tmp,):
        _h5_to(tmp, datasets, attrs)


class InvalidFile(ConfigError):
    """An input file that is not what the command reads: the message names the file, the
    dataset or attribute, and what is wrong."""

    def __init__(self, path, layout: "Layout | None", what: str, problem: str):
        self.path = Path(path)
        self.missing = None     # the name of a missing dataset
        kind = f"{layout.name} file" if layout else "file"
        super().__init__(f"{kind} {path}: {what} {problem}" if what else
                         f"{kind} {path} {problem}")


@dataclass(frozen=True)
class Data:
    """One dataset of a layout.

    ``shape`` holds sizes and names of sizes (datasets naming one size must agree);
    ``values``: "finite", "positive" (finite, > 0), "defined" (finite or NaN, the mark
    of an undefined value, as in periodic S(q) below the first lattice shell).
    """

    name: str
    shape: tuple
    values: str = "finite"


@dataclass(frozen=True)
class Attr:
    """One attribute of a layout: "str" (with ``choices``), "finite", "positive",
    "number" (finite or NaN), "pair" (two finite numbers, increasing)."""

    name: str
    kind: str = "finite"
    choices: tuple = ()


@dataclass(frozen=True)
class Layout:
    """An HDF5 layout: the datasets and attributes a command reads (others are ignored)."""

    name: str
    writer: str
    data: tuple
    attrs: tuple = ()

    def with_attrs(self, *attrs: Attr) -> "Layout":
        return Layout(self.name, self.writer, self.data, self.attrs + attrs)


BCS = ("zero", "periodic")
#: the largest overlap r_i + r_j - d_ij of a packing of hard disks (DT, trim, GAP), in units
#: of its smallest radius a: rounding only. Soft-disk packings (CP) are held to the bound
#: they were made with, their attribute ``cp_max_overlap``.
HARD_OVERLAP = 1e-6
SOFT_PROTOCOLS = ("cp", "dt+cp")

PACKING = Layout("packing", "fracpack pack, fracpack trim",
                 (Data("positions", ("N", 2)), Data("radii", ("N",), "positive")),
                 (Attr("bc", "str", BCS), Attr("protocol", "str")))
_GRIDS = (Data("qR", ("nq",), "positive"), Data("q", ("nq",), "positive"),
          Data("rR", ("nr",), "positive"), Data("r", ("nr",), "positive"))
CURVES = Layout("curves", "fracpack structure",
                _GRIDS + (Data("S", ("nq",), "defined"), Data("S_smooth", ("nq",), "defined"),
                          Data("M", ("nr",))),
                (Attr("phi", "positive"), Attr("N", "positive"), Attr("R", "positive")))
CASE_CURVES = Layout(
    "case curves", "fracpack average",
    _GRIDS + tuple(Data(k + sfx, shape, "defined")
                   for k, n in (("S", "nq"), ("S_smooth", "nq"), ("M", "nr"))
                   for sfx, shape in (("", (n,)), ("_err", (n,)), ("_trials", ("trials", n)))),
    (Attr("R", "positive"),))
PORES = Layout("pores", "fracpack pores",
               (Data("centers", ("K", 2)), Data("radii", ("K",), "positive")),
               tuple(Attr(k) for k in ("pixels", "F_p", "S_pcov", "d", "phi", "a", "R")))
PORE_SUMMARY = Layout("pore summary", "fracpack pores-summary",
                      (Data("r_over_a", ("C",), "positive"), Data("Np", ("trials", "C")),
                       Data("Nc", ("trials", "C"))),
                      (Attr("phi", "positive"),))
LAYOUTS = (PACKING, CURVES, CASE_CURVES, PORES, PORE_SUMMARY)


def memory_limit() -> int:
    """Bytes a reader may allocate: half the memory available now (MemAvailable)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024 // 2
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2


def _gb(nbytes) -> str:
    return f"{nbytes / 2**30:.3g} GiB"


def _describe(f) -> str:
    """What a file that lacks a layout's datasets looks like (a hint for the message)."""
    names = set(f.keys())
    for layout in LAYOUTS:
        if all(d.name in names for d in layout.data):
            return f"; it looks like a {layout.name} file (written by {layout.writer})"
    return ""


def _read_data(path, f, spec: Data, layout: Layout, sizes: dict, budget: list) -> np.ndarray:
    """One dataset of a layout as float64, checked before and after it is read."""
    def fail(problem: str):
        return InvalidFile(path, layout, f"dataset {spec.name}", problem)

    expected = f"({', '.join(map(str, spec.shape))})"
    try:
        obj = f.get(spec.name)
    except (KeyError, OSError, RuntimeError, ValueError) as err:
        raise fail(f"cannot be opened ({err})") from None
    if obj is None:
        err = fail(f"is missing; a {layout.name} file ({layout.writer}) has the datasets "
                   f"{', '.join(d.name for d in layout.data)}{_describe(f)}")
        err.missing = spec.name
        raise err
    if not isinstance(obj, h5py.Dataset):
        raise fail(f"is a {type(obj).__name__.lower()}, not a dataset")
    if obj.dtype.kind != "f":
        raise fail(f"has type {obj.dtype}; floating-point numbers expected")
    shape = obj.shape
    if shape is None or len(shape) != len(spec.shape):
        raise fail(f"has shape {shape}; expected {expected}")
    for size, want in zip(shape, spec.shape):
        if isinstance(want, int) and size != want:
            raise fail(f"has shape {shape}; expected {expected}")
        if isinstance(want, str) and sizes.setdefault(want, (size, spec.name))[0] != size:
            raise fail(f"has shape {shape}; expected {expected} with {want} = "
                       f"{sizes[want][0]}, the size of dataset {sizes[want][1]}")
    budget[0] += int(np.prod(shape, dtype=np.int64)) * 8
    if budget[0] > memory_limit():
        raise fail(f"declares shape {shape}: reading the file needs {_gb(budget[0])}, more "
                   f"than the memory limit {_gb(memory_limit())} (half the available memory)")
    try:
        declared = obj.size * obj.dtype.itemsize
        stored = obj.id.get_storage_size()
        if obj.id.get_create_plist().get_nfilters() == 0 and stored < declared:
            raise fail(f"declares shape {shape} ({declared} bytes) but the file holds only "
                       f"{stored} bytes of it (truncated or damaged)")
        values = np.asarray(obj[()], dtype=np.float64)
    except (OSError, RuntimeError) as err:
        raise fail(f"cannot be read ({err})") from None
    bad = np.isinf(values) if spec.values == "defined" else ~np.isfinite(values)
    if spec.values == "positive":
        bad |= ~(values > 0)
    if bad.any():
        first = np.unravel_index(np.argmax(bad), values.shape)
        rule = {"finite": "finite", "positive": "finite and > 0",
                "defined": "finite or NaN (undefined)"}[spec.values]
        raise fail(f"has {int(bad.sum())} values that are not {rule} (the first at index "
                   f"{tuple(map(int, first))}: {values[first]})")
    return values


def _attr(v):
    if isinstance(v, bytes):
        return v.decode(errors="replace")
    return v.item() if isinstance(v, np.generic) else v


def _read_attrs(path, f, layout: Layout | None) -> dict:
    """Every attribute fracpack can read (others are skipped), the layout's ones checked."""
    attrs = {}
    for k in f.attrs.keys():
        try:
            attrs[k] = _attr(f.attrs[k])
        except (OSError, TypeError, ValueError, RuntimeError):
            continue    # a type fracpack does not write; refused below if it is needed
    for spec in layout.attrs if layout else ():
        def fail(problem: str):
            return InvalidFile(path, layout, f"attribute {spec.name}", problem)

        if spec.name not in attrs:
            raise fail(f"is missing; a {layout.name} file ({layout.writer}) has it")
        v = attrs[spec.name]
        if spec.kind == "str":
            if not isinstance(v, str):
                raise fail(f"is {v!r}; a string expected")
            if spec.choices and v not in spec.choices:
                raise fail(f"is {v!r}; allowed: {', '.join(spec.choices)}")
            continue
        arr = np.asarray(v)
        if arr.dtype.kind not in "iuf" or arr.shape != ((2,) if spec.kind == "pair" else ()):
            raise fail(f"is {v!r}; {'two numbers' if spec.kind == 'pair' else 'a number'} "
                       f"expected")
        x = arr.astype(np.float64)
        if spec.kind == "number":
            ok = not np.isinf(x).any()
        else:
            ok = np.isfinite(x).all() and (spec.kind != "positive" or (x > 0).all()) and \
                (spec.kind != "pair" or x[0] < x[1])
        if not ok:
            rule = {"finite": "a finite number", "positive": "a finite number > 0",
                    "number": "a finite number or NaN", "pair": "two finite numbers, increasing"}
            raise fail(f"is {v!r}; {rule[spec.kind]} expected")
    return attrs


#: a global heap collection of HDF5 (where variable-length strings live): signature,
#: version 1, three reserved zero bytes
_GCOL = b"GCOL\x01\x00\x00\x00"


def _global_heaps_damage(path) -> str | None:
    """Where a global heap collection of the file is inconsistent, or None.

    The HDF5 library loops forever on some damaged collections (an object of size 0
    where the free space begins) while it reads a string attribute, out of reach of
    any signal; so the collections are walked here first, object by object (16-byte
    header with the size, data padded to 8 bytes; index 0, the free space, must end
    the collection exactly).
    """
    import mmap

    with open(path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as m:
        start = m.find(_GCOL)
        while start >= 0:
            end = start + int.from_bytes(m[start + 8:start + 16], "little")
            p = start + 16
            if end > len(m) or end - start < 4096:
                return f"byte {start}: collection size {end - start}"
            while p + 16 <= end:
                index = int.from_bytes(m[p:p + 2], "little")
                size = int.from_bytes(m[p + 8:p + 16], "little")
                if index == 0:
                    if p + size != end:
                        return f"byte {p}: free space of {size} bytes, {end - p} left"
                    break
                p += 16 + -(-size // 8) * 8
            if p > end:
                return f"byte {start}: objects run past the collection's end"
            start = m.find(_GCOL, start + 1)
    return None


def read_h5(path, layout: Layout | None = None) -> tuple[dict, dict]:
    """Return (datasets, attrs) of an HDF5 file, checked against ``layout``.

    With a layout, only its datasets are read (other datasets and groups are
    ignored), each checked for presence, floating-point type, shape (sizes that
    agree across datasets), values, and its size against :func:`memory_limit`
    and what the file holds, before it is read; the layout's attributes are
    checked too. Without one, every top-level dataset is read as it is.

    Raises
    ------
    InvalidFile
        Naming the file, the dataset or attribute, and what is wrong.
    """
    path = Path(path)
    if not path.exists():
        raise InvalidFile(path, layout, "", "does not exist")
    if not path.is_file():
        raise InvalidFile(path, layout, "", "is not a regular file")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise InvalidFile(path, layout, "", f"is not a readable HDF5 file (truncated, damaged "
                                            f"or another format: {err})") from None
    damage = _global_heaps_damage(path)
    if damage:
        f.close()
        raise InvalidFile(path, layout, "", f"is damaged: its string storage (an HDF5 global "
                                            f"heap) is inconsistent at {damage}")
    try:
        with f:
            if layout is None:
                data = {k: v[()] for k, v in f.items() if isinstance(v, h5py.Dataset)}
            else:
                sizes, budget = {}, [0]
                data = {d.name: _read_data(path, f, d, layout, sizes, budget)
                        for d in layout.data}
            attrs = _read_attrs(path, f, layout)
    except InvalidFile:
        raise
    except (OSError, RuntimeError, KeyError, ValueError, TypeError) as err:
        # damage inside an HDF5 structure (h5py raises ValueError for a damaged type)
        raise InvalidFile(path, layout, "", f"cannot be read (damaged: {err})") from None
    return data, attrs


def read_curves(path) -> tuple[dict, dict]:
    """A case's curves file (:data:`CASE_CURVES`) or, lacking its error datasets, one
    trial's (:data:`CURVES`)."""
    try:
        return read_h5(path, CASE_CURVES)
    except InvalidFile as err:
        if err.missing is None or any(d.name == err.missing for d in CURVES.data):
            raise
    return read_h5(path, CURVES)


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


def write_packing(path, packing: Packing, gsd=None) -> None:
    """Write a packing in the contract layout and, if ``gsd`` (a path), its GSD copy.

    ``phi``, ``N`` and the version are set here. The packing is checked as the reader
    checks it (:func:`check_packing`), so no writer makes a file that cannot be read.
    The two files are one set (:func:`output_set`): if either cannot be written,
    neither is.

    Raises
    ------
    ConfigError
        If the packing is not valid; nothing is written then.
    """
    attrs = dict(packing.attrs)
    attrs["phi"] = packing.phi
    attrs["N"] = packing.N
    attrs["fracpack_version"] = __version__
    missing = [k for k in PACKING_ATTRS if k not in attrs]
    if missing:
        raise ValueError(f"packing attributes missing: {missing}")
    datasets = {"positions": np.asarray(packing.positions, dtype=np.float64),
                "radii": np.asarray(packing.radii, dtype=np.float64)}
    try:
        if not np.all(np.isfinite(datasets["radii"]) & (datasets["radii"] > 0)):
            raise ConfigError("radii: not all finite and > 0")
        check_packing(Packing(datasets["positions"], datasets["radii"], attrs))
    except ConfigError as err:
        raise ConfigError(f"the packing for {path} is not valid, nothing written: {err}") \
            from None
    with output_set([path] + ([gsd] if gsd is not None else [])) as tmps:
        _h5_to(tmps[0], datasets, attrs)
        if gsd is not None:
            _gsd_to(tmps[1], packing)


def read_packing(path) -> Packing:
    """The packing of a file, checked (:data:`PACKING`, :func:`check_packing`).

    Raises
    ------
    InvalidFile
        Naming the file and what is wrong.
    """
    data, attrs = read_h5(path, PACKING)
    packing = Packing(positions=data["positions"], radii=data["radii"], attrs=attrs)
    try:
        check_packing(packing)
    except ConfigError as err:
        raise InvalidFile(path, PACKING, "", f"is not valid: {err}") from None
    return packing


def check_packing(packing: Packing) -> None:
    """Refuse a packing that no stage can use: no disks, positions outside [0, 1), N that
    disagrees with the data, phi > 1, overlaps above the tolerance (:data:`HARD_OVERLAP`,
    or ``cp_max_overlap`` for CP packings).

    The overlap search is :func:`fracpack.geometry.contact_pairs` (about 4 phi N pair
    candidates, linear in N).

    Raises
    ------
    ConfigError
        Saying what is wrong.
    """
    from .geometry import contact_pairs

    pos, radii, a = packing.positions, packing.radii, packing.attrs
    if len(radii) == 0:
        raise ConfigError("has no disks (N = 0)")
    outside = ~np.all((pos >= 0.0) & (pos < 1.0), axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        raise ConfigError(f"positions: {int(outside.sum())} disk centres lie outside the unit "
                          f"box [0, 1)^2 (the first, disk {k}, at {tuple(pos[k])})")
    if "N" in a and a["N"] != len(radii):
        raise ConfigError(f"attribute N = {a['N']!r} but there are {len(radii)} disks")
    # a trimmed packing counts its overhanging disks whole in phi (dt-1575 at 0.92: 1.013);
    # what it covers of the box is phi_square
    covered, key = ((float(a["phi_square"]), "phi_square") if "phi_square" in a
                    else (packing.phi, "phi"))
    if covered > 1.0:
        raise ConfigError(f"{key} = {covered:.6g} > 1: the disks cover more than the box")
    i, j, gap = contact_pairs(pos, radii, packing.bc)
    if len(gap):
        rmin = float(radii.min())
        soft = str(a.get("protocol")) in SOFT_PROTOCOLS
        bound = float(a.get("cp_max_overlap", 1.0)) * (1 + 1e-9) if soft else HARD_OVERLAP
        why = "the cp_max_overlap it was made with" if soft else "hard disks: rounding only"
        worst = int(np.argmin(gap))
        if -gap[worst] > bound * rmin:
            raise ConfigError(f"disks {i[worst]} and {j[worst]} overlap by "
                              f"{-gap[worst] / rmin:.3g} a (a = smallest radius); the "
                              f"tolerance is {bound:.3g} a ({why}); "
                              f"{int(np.sum(-gap > bound * rmin))} pairs overlap beyond it")


def gsd_beside(out) -> Path:
    """The default GSD copy of a packing file: beside it, suffix ``.gsd``."""
    return Path(out).with_suffix(".gsd")


def write_gsd(path, packing: Packing) -> None:
    """Write the GSD copy of a packing (:func:`_gsd_to`) atomically."""
    with output_set([path]) as (tmp,):
        _gsd_to(tmp, packing)


def _gsd_to(tmp, packing: Packing) -> None:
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
