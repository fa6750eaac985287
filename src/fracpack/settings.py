"""The settings of every stage: one frozen dataclass each, every default and rule once.

A settings class declares its fields with :func:`setting` (default, help text and the
rule the value must obey) and inherits from :class:`Settings`:

* building one checks it, once: every field by its declared rule, then the class's rules
  that tie fields together (``_check``); a value outside its rule raises
  :class:`~fracpack.errors.ConfigError` naming the field and the allowed range, so a
  settings object that exists is valid and nothing downstream checks it again;
* ``from_dict()`` builds one from a config block, refusing unknown keys by name;
* ``attrs()`` gives the fields as HDF5 attributes;
* ``add_arguments()`` / ``from_args()`` generate the ``fracpack`` options and read them
  back; ``to_argv()`` writes the options that rebuild the same settings (the workflow's
  rules call the command line with them);
* ``schema_properties()`` gives the JSON-schema properties of the config block, with the
  range or the choices of every field (tests/unit/test_settings.py proves
  workflow/schemas/config.schema.yaml agrees);
* :func:`document` writes the class docstring's Attributes section from the same fields.

Where a field lives in the workflow config: the class's ``section`` names its block
(``dt``, ``cp``, ``structure``, ``pores``, ...); a field with ``case_level=True`` is a key
of the case itself (``D``, ``phi``, ``sigma_r``); one with ``config=False`` is not a config
key (a wildcard or a command-line-only switch). :mod:`fracpack.scene` reads the config this
way. docs/design.md says why this framework and not pydantic.
"""

from __future__ import annotations

import dataclasses
import math
import re
import shlex
from dataclasses import dataclass

from .cp.params import DT_FRACTION_MAX, EXECUTION, NEIGHBOR_STYLES, PRESSURE_MAX, STOP_ON
from .disks import SEED_MAX, check_range, resolve_counts
from .errors import ConfigError
from .packing import BOUNDARY_CONDITIONS
from .pores import COUNTS, EROSION_DEFAULTS, MAX_PIXELS, NEIGHBOURHOODS, READINGS

#: kinds of a field besides the Python types float, int, str, bool
PAIR = "pair"      # (lo, hi) fit range; hi may be None ('auto' on the command line)
NAMES = "names"    # list of strings (case ids)

TRIANGULATIONS = ("power", "delaunay")
PLACEMENTS = ("uniform", "contact")
#: how placement uniform draws its candidates (fracpack.dt.place.pack)
SAMPLERS = ("boxes", "cells")
PHI_POLICIES = ("target", "highest")
#: most trials of one case: Snakemake's DAG holds a few jobs per trial (a dry run of one
#: case took 18 s at 3000 trials and did not finish in 190 s, 1.2 GB, at 30000)
MAX_TRIALS = 1000
#: case ids and sweep names: they name paths
ID_PATTERN = r"[A-Za-z0-9][A-Za-z0-9._-]*"
#: most points of an S(q) or M(r) grid (the default is 300; the pair counter keeps
#: 8 * threads * 4 histogram bins per r value)
MAX_GRID = 100_000


def setting(default=dataclasses.MISSING, help_text="", *, kind=None, low=-math.inf,
            high=math.inf, low_open=True, high_open=True, choices=None, pattern=None,
            optional=False, auto=False, case_level=False, config=True, cli=True):
    """A settings field: its one default (none: required), its help (what it means, with
    its unit: ``--help``, docstrings, schema) and its rule: ``kind`` (float, int, str,
    bool, :data:`PAIR` or :data:`NAMES`; default: the type of ``default``); the range
    ``low``, ``high``, ``low_open``, ``high_open`` of a number (ints: closed); ``choices``
    (of each name, for NAMES); ``pattern``: the regular expression a str matches whole;
    ``optional``: None allowed (not given); ``auto``: a PAIR's upper end may be None
    ('auto'). ``case_level``, ``config``: where it is in the workflow config (see the
    module docstring); ``cli``: it is a command-line option (False: a workflow setting)."""
    if kind is None:
        kind = type(default)
    meta = {"help": help_text, "kind": kind, "low": low, "high": high, "low_open": low_open,
            "high_open": high_open, "choices": choices, "pattern": pattern, "optional": optional,
            "auto": auto,
            "case_level": case_level, "config": config, "cli": cli}
    return dataclasses.field(default=default, metadata=meta)


def _meta(f) -> dict:
    """The rule of a field (every field is made with :func:`setting`)."""
    return f.metadata


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_field(name: str, value, m) -> None:
    """Raise :class:`ConfigError` unless ``value`` obeys the rule ``m`` of field ``name``."""
    kind = m["kind"]
    if value is None:
        if m["optional"]:
            return
        raise ConfigError(f"{name} is required")
    if m["choices"] is not None and kind == NAMES:
        _check_field(name, value, dict(m, choices=None))
        for v in value:
            _check_field(name, v, dict(m, kind=str))
        if len(set(value)) < len(value):
            raise ConfigError(f"{name} = {list(value)} names a value twice")
        return
    if m["choices"] is not None:
        if isinstance(value, bool) or value not in m["choices"]:
            raise ConfigError(f"{name} = {value!r} is not allowed; choose one of {m['choices']}")
        return
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name} = {value!r} must be true or false")
    elif kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r} must be a string")
        if m["pattern"] is not None and not re.fullmatch(m["pattern"], value):
            raise ConfigError(f"{name} = {value!r} must match {m['pattern']}")
    elif kind is int:
        if not _is_number(value) or not float(value).is_integer():
            raise ConfigError(f"{name} = {value!r} must be an integer in [{m['low']}, {m['high']}]")
        # exactly, as integers: a seed of 2**64 is 2**64 - 1 as a float
        if not m["low"] <= int(value) <= m["high"]:
            raise ConfigError(f"{name} = {value!r} is outside the allowed range "
                              f"[{m['low']}, {m['high']}]")
    elif kind is float:
        if not _is_number(value):
            raise ConfigError(f"{name} = {value!r} must be a number")
        check_range(name, value, m["low"], m["high"], low_open=m["low_open"],
                    high_open=m["high_open"])
    elif kind == PAIR:
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise ConfigError(f"{name} = {value!r} must be a pair [lo, hi]")
        lo, hi = value
        if not _is_number(lo) or not (_is_number(hi) or (hi is None and m["auto"])):
            raise ConfigError(f"{name} = {list(value)} must be two numbers"
                              + (" (hi may be null: auto)" if m["auto"] else ""))
        check_range(f"{name}[0]", lo, m["low"], math.inf)
        if hi is not None:
            check_range(f"{name}[1]", hi, lo, math.inf)
    elif kind == NAMES:
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ConfigError(f"{name} = {value!r} must be a list of names")
    else:
        raise TypeError(f"field {name}: unknown kind {kind!r}")


def _parse_pair(name: str, values, auto: bool):
    """(lo, hi) from the command line's two strings; hi None for 'auto'."""
    lo, hi = values
    try:
        return float(lo), None if auto and hi == "auto" else float(hi)
    except ValueError:
        raise ConfigError(f"{name} = {lo} {hi} must be two numbers"
                          + (" (HI may be 'auto')" if auto else "")) from None


def _json_number(m, kind) -> dict:
    out = {"type": "integer" if kind is int else "number"}
    for bound, key, is_open in (("low", "minimum", m["low_open"]),
                                ("high", "maximum", m["high_open"])):
        v = m[bound]
        if math.isfinite(v):
            if kind is int or not is_open:
                out[key] = v
            else:
                out["exclusive" + key.capitalize()] = v
    return out


@dataclass(frozen=True)
class Settings:
    """Base of the settings classes (see the module docstring)."""

    #: config block of the fields (also the prefix of their names in messages)
    section = ""

    @classmethod
    def field_name(cls, name: str) -> str:
        """The name the messages give a field: its config key, with the block."""
        case_level = _meta(cls._field(name))["case_level"]
        return name if case_level or not cls.section else f"{cls.section}.{name}"

    @classmethod
    def _field(cls, name: str):
        return next(f for f in dataclasses.fields(cls) if f.name == name)

    @classmethod
    def check_fields(cls, **values) -> None:
        """Check single fields by their rules (for library functions given loose arguments)."""
        for name, value in values.items():
            _check_field(cls.field_name(name), value, _meta(cls._field(name)))

    def __post_init__(self) -> None:
        """Check every field, then the rules between fields (``ConfigError``: the first field
        out of its rule, and the rule): once, when the object is built."""
        for f in dataclasses.fields(self):
            _check_field(self.field_name(f.name), getattr(self, f.name), _meta(f))
        self._check()

    def _check(self) -> None:
        """Rules that tie several fields together (none by default)."""

    @classmethod
    def keys(cls, *, case_level: bool | None = None, required: bool = False) -> list[str]:
        """The config keys of the class (only case-level or block ones, or required ones, if
        asked)."""
        return [f.name for f in dataclasses.fields(cls) if _meta(f)["config"]
                and (case_level is None or _meta(f)["case_level"] == case_level)
                and not (required and f.default is not dataclasses.MISSING)]

    @classmethod
    def from_config_values(cls, d: dict) -> dict:
        """Config (YAML) values as field values: a pair as a tuple, its 'auto' end as None."""
        out = dict(d)
        for f in dataclasses.fields(cls):
            v = out.get(f.name)
            if _meta(f)["kind"] == PAIR and isinstance(v, list):
                out[f.name] = tuple(None if _meta(f)["auto"] and x == "auto" else x for x in v)
        return out

    @classmethod
    def from_dict(cls, d: dict | None, **given):
        """Build from a config mapping (plus ``given`` fields); unknown or missing keys are an
        error."""
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ConfigError(f"unknown {cls.section} parameters {unknown}; "
                              f"allowed: {sorted(names)}")
        missing = [cls.field_name(k) for k in cls.keys(required=True) if k not in {**d, **given}]
        if missing:
            raise ConfigError(f"{', '.join(missing)} required")
        return cls(**cls.from_config_values(d), **given)

    def attrs(self) -> dict:
        """The fields as attributes."""
        return dataclasses.asdict(self)

    def replace(self, **changes):
        """A copy with some fields changed (checked, as every new one)."""
        return dataclasses.replace(self, **changes)

    # ---- command line

    @classmethod
    def _dest(cls, name: str) -> str:
        return f"{cls.section.replace('.', '_')}_{name}" if cls.section else name

    @classmethod
    def add_arguments(cls, parser, *, prefix: str = "", skip=(), optional=()) -> None:
        """Add one option per field, ``--<prefix><name>``; ``optional`` fields default to None."""
        for f in dataclasses.fields(cls):
            m = _meta(f)
            if f.name in skip or not m["cli"]:
                continue
            has_default = f.default is not dataclasses.MISSING and f.name not in optional
            default = f.default if has_default else None
            shown = (f" (default {_cli_text(default, m)})" if default is not None else
                     " (default: not applied)" if f.name in optional else "")
            if m["choices"] is not None:
                shown = f"; one of {', '.join(map(str, m['choices']))}" + shown
            elif m["kind"] in (int, float) and (math.isfinite(m["low"]) or math.isfinite(m["high"])):
                ints = m["kind"] is int
                lo = "[" if math.isfinite(m["low"]) and (ints or not m["low_open"]) else "("
                hi = "]" if math.isfinite(m["high"]) and (ints or not m["high_open"]) else ")"
                shown = f"; in {lo}{m['low']}, {m['high']}{hi}" + shown
            kw = {"dest": cls._dest(f.name), "help": m["help"] + shown}
            if m["kind"] is bool:
                kw.update(action="store_true", default=bool(default))
            elif m["kind"] == PAIR:
                kw.update(nargs=2, metavar=("LO", "HI"), default=default)
            elif m["kind"] == NAMES:
                kw.update(nargs="+", default=default)
            else:
                kw.update(type=m["kind"], default=default, metavar=f.name.upper())
                if f.default is dataclasses.MISSING:
                    kw["required"] = True
            parser.add_argument("--" + prefix + f.name.replace("_", "-"), **kw)

    @classmethod
    def from_args(cls, args, *, skip=(), **given):
        """The settings given by the options of :meth:`add_arguments` (checked when built)."""
        values = {}
        for f in dataclasses.fields(cls):
            if f.name in skip or f.name in given or not _meta(f)["cli"]:
                continue
            v = getattr(args, cls._dest(f.name))
            if _meta(f)["kind"] == PAIR and v is not None:
                v = _parse_pair(cls.field_name(f.name), v, _meta(f)["auto"])
            values[f.name] = v
        return cls(**values, **given)

    def to_argv(self, *, prefix: str = "", skip=(), **wildcards) -> str:
        """The options of :meth:`add_arguments` that give these settings (None: left out).

        ``wildcards`` give fields that are not config keys (a job's trial number) their value
        in the options; the job's settings, built from the options, check it.
        """
        if any(_meta(self._field(k))["config"] for k in wildcards):
            raise TypeError(f"to_argv: {sorted(wildcards)} must be fields that are no config keys")
        out = []
        for f in dataclasses.fields(self):
            v = wildcards.get(f.name, getattr(self, f.name))
            if f.name in skip or v is None or v is False or not _meta(f)["cli"]:
                continue
            out.append("--" + prefix + f.name.replace("_", "-"))
            if v is not True:
                out.append(_cli_text(v, _meta(f)))
        return " ".join(out)

    # ---- config schema

    @classmethod
    def schema_properties(cls) -> dict:
        """JSON-schema properties of the config keys, with the help as description."""
        props = {}
        for f in dataclasses.fields(cls):
            m = _meta(f)
            if not m["config"]:
                continue
            kind = m["kind"]
            if m["choices"] is not None and kind == NAMES:
                p = {"type": "array", "items": {"enum": list(m["choices"])}, "uniqueItems": True}
            elif m["choices"] is not None:
                p = {"enum": list(m["choices"])}
            elif kind in (int, float):
                p = _json_number(m, kind)
            elif kind is str:
                p = {"type": "string"} if m["pattern"] is None else \
                    {"type": "string", "pattern": f"^{m['pattern']}$"}
            elif kind is bool:
                p = {"type": "boolean"}
            elif kind == PAIR:
                end = _json_number(dict(m, high=math.inf), float)
                hi = {"anyOf": [{"type": ["number", "null"]}, {"const": "auto"}]} if m["auto"] \
                    else {"type": "number"}
                p = {"type": "array", "minItems": 2, "maxItems": 2, "prefixItems": [end, hi]}
            else:
                p = {"type": "array", "items": {"type": "string"}}
            if f.default is not dataclasses.MISSING and f.default is not None:
                p["default"] = list(f.default) if isinstance(f.default, tuple) else f.default
            if m["help"]:
                p["description"] = m["help"]
            props[f.name] = p
        return props


def _cli_text(value, m) -> str:
    if m["kind"] == PAIR:
        lo, hi = value
        return f"{lo} {'auto' if hi is None else hi}"
    if isinstance(value, (list, tuple)):
        return " ".join(shlex.quote(str(v)) for v in value)
    return shlex.quote(str(value))


def document(cls):
    """Append the generated Attributes section (from the field help) to a class docstring."""
    cls.__doc__ += "\n    Attributes\n    ----------\n" + "".join(
        f"    {f.name} : {getattr(_meta(f)['kind'], '__name__', _meta(f)['kind'])}\n"
        f"        {_meta(f)['help']}; default "
        f"{'required' if f.default is dataclasses.MISSING else repr(f.default)}.\n"
        for f in dataclasses.fields(cls))
    return cls


# ---------------------------------------------------------------------------- the stages


@document
@dataclass(frozen=True)
class DTSettings(Settings):
    """A DT packing: the disk set (docs/methods.md section 1) and the DT protocol (section 2)."""

    section = "dt"

    D: float = setting(help_text="exponent of N(r) ~ r^-D", low=0.0, high=2.0,
                       kind=float, case_level=True)
    N: int = setting(help_text="number of disks", low=1, kind=int, case_level=True)
    bc: str = setting(help_text="boundary condition", choices=BOUNDARY_CONDITIONS, kind=str,
                      case_level=True)
    phi: float = setting(help_text="target packing fraction", low=0.0, high=1.0, kind=float,
                         case_level=True)
    ratio: float | None = setting(None, "size ratio R/a = N0^(1/D) (give ratio or m)",
                                  kind=float, low=1.0, optional=True, case_level=True)
    m: int | None = setting(None, "repeats of each distinct radius, N/m = N0 (give ratio or m)",
                            kind=int, low=1, optional=True, case_level=True)
    seed: int = setting(0, "seed of the case", low=0, high=SEED_MAX, case_level=True)
    trial: int = setting(0, "trial number: stream `trial` of SeedSequence(seed).spawn",
                         low=0, high=SEED_MAX, config=False)
    phi_policy: str = setting("target", "target: fail if phi is not reached; highest: lower "
                                        "phi in steps of phi_step until every disk is placed",
                              choices=PHI_POLICIES, case_level=True)
    phi_step: float = setting(0.005, "phi decrement of phi_policy highest", low=0.0)
    triangulation: str = setting("power", "power (weighted Delaunay) or delaunay",
                                 choices=TRIANGULATIONS)
    placement: str = setting("uniform", "where a disk goes in a drawn gap: uniform (a uniform "
                                        "admissible point: RSA) or contact (touching two disks "
                                        "of the gap's triangle)", choices=PLACEMENTS)
    sampler: str = setting("boxes", "how placement uniform draws a disk's candidates: boxes "
                                    "(uniform points of the gaps' free boxes until one fits) or "
                                    "cells (the same until misses pile up, then refined cells of "
                                    "the admissible region, whose emptiness is decided exactly)",
                           choices=SAMPLERS)
    rebuild_fraction: float = setting(0.5, "re-triangulate when the placed count grew by this "
                                           "fraction", low=0.0, high=10.0)
    max_failures: int = setting(200_000, "consecutive rejected candidates for one disk before "
                                         "giving up on a fresh triangulation", low=1)

    def _check(self) -> None:
        if (self.ratio is None) == (self.m is None):
            raise ConfigError("give one of ratio (R/a) or m, not both")
        resolve_counts(self.D, self.N, self.m, self.ratio)   # N a multiple of the m needed
        if self.phi_step >= self.phi:
            raise ConfigError(f"dt.phi_step = {self.phi_step} is outside the allowed range "
                              f"(0, phi = {self.phi})")


@document
@dataclass(frozen=True)
class CPParams(Settings):
    """Parameters of one CP run (units and choices: :mod:`fracpack.cp`, docs/methods.md
    section 3)."""

    section = "cp"

    pressure: float = setting(1e-4, "target pressure p_a (kn/a); docs/methods.md: 1e-4",
                              low=0.0, high=PRESSURE_MAX, high_open=False)
    dt_fraction: float = setting(1.0 / 25.0, "timestep in units of t_c = pi sqrt(m_min/kn)",
                                 low=0.0, high=DT_FRACTION_MAX, high_open=False)
    pdamp: float = setting(5.0, "barostat damping time (LAMMPS time); only pdamp*modulus "
                                "matters", low=0.0)
    modulus: float = setting(1.0, "barostat bulk modulus (kn/a); only pdamp*modulus matters",
                             low=0.0)
    ke_threshold: float = setting(1e-9, "stop when the mean kinetic energy per disk is below "
                                        "this (kn a^2)", low=0.0)
    pressure_tol: float = setting(0.005, "stop when |P/p_a - 1| is below this", low=0.0,
                                  high=0.5)
    stop_on: str = setting("all", "disks whose kinetic energy the stop criterion averages: "
                                  "all, or contacts (disks with a contact)", choices=STOP_ON)
    check_every: int = setting(1000, "steps between evaluations of the stop criterion and "
                                     "rows of the thermo table", low=1)
    max_steps: int = setting(10_000_000, "hard cap on the steps; reaching it is an error", low=1)
    neighbor: str = setting("multi", "LAMMPS neighbour-list style", choices=NEIGHBOR_STYLES)
    skin: float = setting(0.5, "neighbour skin (a)", low=0.0, high=10.0, high_open=False)
    collection_ratio: float = setting(2.0, "multi: ratio of the upper diameter bounds of "
                                           "consecutive size collections", low=1.0)
    max_overlap: float = setting(0.05, "largest allowed overlap r_i + r_j - d_ij of the final "
                                       "state (a); a pair also passes within "
                                       "max_overlap_load p_a r / kn (r the larger radius)",
                                 low=0.0, high=1.0, high_open=False)
    max_overlap_load: float = setting(
        100.0, "largest allowed overlap of a pair of the final state in units of p_a r / kn, "
               "r its larger radius (the overlap of a contact carrying p_a over r), at most "
               "half its smaller radius",
        low=0.0, low_open=False, high=1e6, high_open=False)
    threads: int = setting(1, "OpenMP threads of LAMMPS (-sf omp); 1 runs the plain styles",
                           low=1)
    ranks: int = setting(1, "MPI ranks of LAMMPS; more than one runs it on this node under the "
                            "mpiexec of the mpich package (or under `launcher`)", low=1)
    launcher: str = setting("", "command prefix for MPI runs, e.g. 'srun -n {ranks}' across "
                                "nodes ({ranks} is replaced); empty: mpiexec -launcher fork -n "
                                "{ranks} when ranks > 1")
    restart_every: int = setting(20_000, "steps between LAMMPS restart files (a multiple of "
                                         "check_every; 0: none); an interrupted run resumes "
                                         "from the newest complete one", low=0)

    def _check(self) -> None:
        if self.restart_every % self.check_every:
            raise ConfigError(f"cp.restart_every = {self.restart_every} must be 0 or a multiple "
                              f"of cp.check_every = {self.check_every}")

    def attrs(self) -> dict:
        """The parameters as packing attributes (``cp_`` prefix), without the execution settings
        (threads, ranks, launcher, restart_every)."""
        return {f"cp_{k}": v for k, v in dataclasses.asdict(self).items() if k not in EXECUTION}


@document
@dataclass(frozen=True)
class TrimSettings(Settings):
    """The boundary-trimmed construction (docs/methods.md section 2)."""

    section = "trim"

    trim: float = setting(0.92, "edge of the kept centred square (zero BC); the kept disks "
                                "are rescaled to the unit square", low=0.0, high=1.0,
                          high_open=False, case_level=True)


@document
@dataclass(frozen=True)
class GapSettings(Settings):
    """The windowed space-filling bearing (docs/methods.md section 4); lengths in strip units."""

    section = "gap"

    ratio: float = setting(help_text="size ratio R/a (at most fracpack.gap.RATIO_MAX)",
                           kind=float, low=1.0, case_level=True)
    n1: int = setting(0, "family index n1 (at most fracpack.gap.N_MAX)", low=0)
    n2: int = setting(0, "family index n2 (n1 or n2 must be 0)", low=0)
    window_side: float = setting(1.0, "window edge (1: the strip height)", low=0.0, high=1.0,
                                 high_open=False)
    window_x: float = setting(0.0, "window centre x (0: the C1-C2 axis)")
    window_y: float = setting(0.5, "window centre y, side/2 <= y <= 1 - side/2", low=0.0,
                              high=1.0, low_open=False, high_open=False)
    keep: str = setting("inside", "inside: circles wholly inside the window; centre: circles "
                                  "whose centre is inside", choices=("inside", "centre"))

    def window(self):
        """The :class:`fracpack.gap.Window` of these (checked) settings."""
        from .gap import Window

        return Window(side=self.window_side, x_centre=self.window_x, y_centre=self.window_y,
                      keep=self.keep)

    def _check(self) -> None:
        from .gap import RATIO_MAX, bearing_geometry

        check_range("ratio", self.ratio, 1.0, RATIO_MAX, high_open=False)
        h = self.window_side / 2
        if not h <= self.window_y <= 1.0 - h:
            raise ConfigError(f"gap.window_y = {self.window_y} is outside the allowed range "
                              f"[window_side/2, 1 - window_side/2] = [{h}, {1.0 - h}]: the "
                              f"window must lie in the strip")
        bearing_geometry(self.n1, self.n2)


@document
@dataclass(frozen=True)
class StructureSettings(Settings):
    """Grids (in units of the largest radius R) and methods of S(q) and M(r) (section 5)."""

    section = "structure"

    nq: int = setting(300, "number of q values", low=2, high=MAX_GRID)
    qR_min: float = setting(0.1, "smallest q*R", low=0.0)
    qR_max: float = setting(3000.0, "largest q*R", low=0.0)
    nr: int = setting(300, "number of r values", low=2, high=MAX_GRID)
    rR_min: float = setting(1e-4, "smallest r/R", low=0.0)
    rR_max: float = setting(1.0, "largest r/R; pairs are counted only up to it (periodic BC "
                                 "needs rR_max * R < 0.5)", low=0.0)
    eps: float = setting(1e-6, "NUFFT tolerance", low=1e-15, high=0.1)
    max_vectors: int = setting(20000, "periodic BC: vector budget per q shell; a larger shell is "
                                      "averaged over the sub-lattice 2 pi m Z^2 that fits it",
                               low=1)
    sigma_r: float | None = setting(None, "relative width of the log-normal smoothing (none: "
                                          "the study's for the packing's protocol, "
                                          "fracpack.structure.smoothing.default_sigma_r)",
                                    kind=float, low=0.0, high=10.0, optional=True,
                                    case_level=True)

    def _check(self) -> None:
        for x in ("q", "r"):
            lo, hi = getattr(self, f"{x}R_min"), getattr(self, f"{x}R_max")
            if not lo < hi:
                raise ConfigError(f"structure.{x}R_min = {lo} must be below "
                                  f"structure.{x}R_max = {hi}")

    def sigma_r_for(self, protocol: str) -> float:
        """The smoothing width for a packing of ``protocol``: the given one, or the study's."""
        from .structure.smoothing import default_sigma_r

        return self.sigma_r if self.sigma_r is not None else default_sigma_r(protocol)

    def check_packing(self, R: float, bc: str) -> None:
        """Periodic BC counts pairs by minimum image: the largest r must be below half the box."""
        if bc == "periodic" and self.rR_max * R >= 0.5:
            raise ConfigError(f"structure.rR_max = {self.rR_max} gives r = {self.rR_max * R:.4g} "
                              f"box; periodic BC needs r < 0.5 box, i.e. rR_max < {0.5 / R:.4g}")


@document
@dataclass(frozen=True)
class FitSettings(Settings):
    """Fit ranges of the exponents of Table I: alpha over q*R, D_f over r/R."""

    section = "fit"

    q: tuple | None = setting(None, "fit range of S(q) in q*R", kind=PAIR, low=0.0,
                              optional=True)
    r: tuple | None = setting(None, "fit range of M(r) in r/R", kind=PAIR, low=0.0,
                              optional=True)

    def check_grid(self, grid: StructureSettings) -> None:
        """Each range must lie inside the grid the curves are computed on."""
        for axis in ("q", "r"):
            rng = getattr(self, axis)
            lo_key, hi_key = f"{axis}R_min", f"{axis}R_max"
            lo_g, hi_g = getattr(grid, lo_key), getattr(grid, hi_key)
            if rng is not None and not lo_g <= rng[0] < rng[1] <= hi_g:
                raise ConfigError(f"fit.{axis} = [{rng[0]}, {rng[1]}] must lie inside the grid "
                                  f"[{lo_key}, {hi_key}] = [{lo_g}, {hi_g}] (set structure: "
                                  f"{{{hi_key}: ...}} in the case)")

    def check_defined(self, grid: StructureSettings, R: float, bc: str) -> None:
        """Periodic BC: the q range must lie where the shells hold lattice vectors."""
        from .fit import check_defined
        from .structure.grids import log_grid
        from .structure.periodic import UNDEFINED_PERIODIC, shell_defined

        if bc != "periodic" or self.q is None:
            return
        qR = log_grid(grid.qR_min, grid.qR_max, grid.nq)
        check_defined(qR, shell_defined(qR / R), self.q, UNDEFINED_PERIODIC)


@document
@dataclass(frozen=True)
class PoreSettings(Settings):
    """The erosion pores of one packing and their parameters (docs/methods.md section 6)."""

    section = "pores"

    pixels: int = setting(2048, "raster edge P", low=8, high=MAX_PIXELS)
    neighbourhood: int = setting(8, "erosion neighbourhood: 8 (chessboard) or 4 (city block)",
                                 choices=NEIGHBOURHOODS)
    count: str = setting("pixels", "pixels: every vanishing pixel is a pore disk (the spec); "
                                   "islands: one disk per island that vanishes whole; "
                                   "sequential: a step's pixels leave one by one in row-major "
                                   "order, a pore disk where no neighbour is left",
                         choices=COUNTS)
    p_range: tuple | None = setting(None, "D_p fit range in units of a; HI 'auto' (null): the "
                                          "10th largest pore (none: 1 auto)", kind=PAIR,
                                    low=0.0, optional=True, auto=True)
    c_range: tuple | None = setting(None, "D_c fit range in units of a; HI 'auto' (null): R/a "
                                          "(none: 1 auto)", kind=PAIR, low=0.0, optional=True,
                                    auto=True)
    exact: bool = setting(False, "pixel-free pores: circles tangent to three disks or walls",
                          config=False)
    trials: int | None = setting(None, "pores of the first TRIALS trials of each case with "
                                       "pores (null: every trial)", kind=int, low=1,
                                 high=MAX_TRIALS, optional=True, cli=False)
    readings: list | None = setting(None, "further readings of the same trials, each with its "
                                          "own files and table rows: exact (the continuum "
                                          "pores) or a count other than `count`", kind=NAMES,
                                    choices=READINGS, optional=True, cli=False)

    def _check(self) -> None:
        if self.readings and self.count in self.readings:
            raise ConfigError(f"pores.readings = {list(self.readings)} repeats pores.count = "
                              f"{self.count!r}, the main reading")

    @property
    def reading(self) -> str:
        """This reading's name: ``exact`` or the count."""
        return "exact" if self.exact else self.count

    def for_reading(self, name: str):
        """The settings of one packing's reading ``name`` (one of :data:`READINGS`)."""
        return self.replace(exact=name == "exact", count=self.count if name == "exact" else name,
                            readings=None)

    def check_packing(self, a: float) -> None:
        """The raster must resolve the smallest disk (radius ``a``, box units): a >= 1 pixel.

        Below it the smallest disks fall between pixel centres, the pores are those of the
        raster, and d/a and D_p describe the pixels, not the packing.
        """
        if self.exact or a * self.pixels >= 1.0:
            return
        need = math.ceil(1.0 / a)
        fix = (f"pores.pixels must be at least {need}" if need <= MAX_PIXELS else
               f"no raster up to {MAX_PIXELS} pixels does; use the exact pores (--exact)")
        raise ConfigError(f"pores.pixels = {self.pixels} puts the smallest disk radius a = "
                          f"{a:.3g} box at {a * self.pixels:.3g} pixel, below one pixel: {fix}")

    def memory_mb(self) -> int:
        """Scheduler memory of one job: the uint16 distance map (2 bytes a pixel) and margin."""
        return int(3 * 2 * self.pixels * self.pixels / 2**20) + 1000


@document
@dataclass(frozen=True)
class ErosionSettings(Settings):
    """The erosion picture: the window of the distance map with the most pore disks."""

    section = "erosion"

    pixels: int = setting(EROSION_DEFAULTS["pixels"], "raster edge P of the picture", low=8,
                          high=MAX_PIXELS)
    size: int = setting(EROSION_DEFAULTS["size"], "window edge in pixels (<= pixels)", low=3)

    def _check(self) -> None:
        if self.size > self.pixels:
            raise ConfigError(f"erosion.size = {self.size} is outside the allowed range "
                              f"[3, pixels = {self.pixels}]")


@document
@dataclass(frozen=True)
class ReportSettings(Settings):
    """Figures of the report."""

    section = "report"

    packing_figures: list | None = setting(None, "case ids whose trial 0 is drawn (not given: "
                                                 "every listed case; []: none)", kind=NAMES, optional=True)
    paper: bool = setting(False, "also the paper's outputs: figures/paper/, the tables in the "
                                 "study's layout and the reproduction status (paper.smk)")
