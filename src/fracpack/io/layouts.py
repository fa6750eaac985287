"""HDF5 layouts of packings, curves and pores: their writers and their one validating reader.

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
the command reads is refused with an :class:`~fracpack.errors.InvalidFile` naming the
file, the dataset or attribute and what is wrong. Every output is written atomically
(:mod:`fracpack.io.atomic`); a packing's GSD copy: :mod:`fracpack.io.gsd`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..errors import ConfigError, InvalidFile
from ..packing import BOUNDARY_CONDITIONS, Packing, check_packing
from .atomic import output_set
from .gsd import write_gsd_frame

PACKING_ATTRS = ("protocol", "bc", "phi", "D", "ratio", "N", "m", "seed", "trial",
                 "fracpack_version")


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


PACKING = Layout("packing", "fracpack pack, fracpack trim",
                 (Data("positions", ("N", 2)), Data("radii", ("N",), "positive")),
                 (Attr("bc", "str", BOUNDARY_CONDITIONS), Attr("protocol", "str")))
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


def read_budget() -> int:
    """Bytes a reader may allocate: half the memory available now (MemAvailable).

    Not :func:`fracpack.resources.memory_limit` (what this process may use at all): a
    file is refused if reading it would take more than half of what is free now."""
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
    if budget[0] > read_budget():
        raise fail(f"declares shape {shape}: reading the file needs {_gb(budget[0])}, more "
                   f"than the memory limit {_gb(read_budget())} (half the available memory)")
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
    agree across datasets), values, and its size against :func:`read_budget`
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
            write_gsd_frame(tmps[1], packing)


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


def write_pores(path, centers, radii, attrs: dict) -> None:
    """Pore disks in the contract layout."""
    missing = [k for k in ("pixels", "F_p", "S_pcov", "d", "phi") if k not in attrs]
    if missing:
        raise ValueError(f"pores attributes missing: {missing}")
    write_h5(path, {"centers": np.asarray(centers, dtype=np.float64).reshape(-1, 2),
                    "radii": np.asarray(radii, dtype=np.float64)}, attrs)
