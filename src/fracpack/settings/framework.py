"""The settings framework: fields with their rules, checked once, as config, options and schema.

A settings class declares its fields with :func:`setting` (default, help text and the
rule the value must obey) and inherits from :class:`Settings`:

* building one checks it, once: every field by its declared rule, then the class's rules
  that tie fields together (``_check``); a value outside its rule raises
  :class:`~fracpack.errors.ConfigError` naming the field and the allowed range, so a
  settings object that exists is valid and nothing downstream checks it again;
* ``from_dict()`` builds one from a config block, refusing unknown keys by name; ``attrs()``
  gives the fields as HDF5 attributes;
* ``add_arguments()`` / ``from_args()`` generate the ``fracpack`` options and read them back;
  ``to_argv()`` writes the options that rebuild the same settings (for the rules);
* ``schema_properties()`` gives the JSON-schema properties of the config block, with the
  range or the choices of every field (tests/unit/test_settings.py proves
  workflow/schemas/config.schema.yaml agrees); :func:`document` writes the docstrings'
  Attributes sections from the same fields.

Where a field lives in the workflow config (:mod:`fracpack.scene` reads it so): the class's
``section`` names its block (``dt``, ``cp``, ``pores``, ...); a field with ``case_level=True``
is a key of the case itself (``D``, ``phi``); one with ``config=False`` is not a config key
(a wildcard or a command-line-only switch). docs/design.md says why not pydantic.
The stages' classes are in :mod:`fracpack.settings`.
"""

from __future__ import annotations

import dataclasses
import math
import re
import shlex
from dataclasses import dataclass

from ..disks import check_range, is_integral, is_number
from ..errors import ConfigError

#: kinds of a field besides the Python types float, int, str, bool
PAIR = "pair"      # (lo, hi) fit range; hi may be None ('auto' on the command line)
NAMES = "names"    # list of strings (case ids)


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
    kind = type(default) if kind is None else kind
    meta = {"help": help_text, "kind": kind, "low": low, "high": high, "low_open": low_open,
            "high_open": high_open, "choices": choices, "pattern": pattern, "optional": optional,
            "auto": auto, "case_level": case_level, "config": config, "cli": cli}
    return dataclasses.field(default=default, metadata=meta)


def _meta(f) -> dict:
    """The rule of a field (every field is made with :func:`setting`)."""
    return f.metadata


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
        if not is_integral(value):
            raise ConfigError(f"{name} = {value!r} must be an integer in [{m['low']}, {m['high']}]")
        # exactly, as integers: a seed of 2**64 is 2**64 - 1 as a float
        if not m["low"] <= int(value) <= m["high"]:
            raise ConfigError(f"{name} = {value!r} is outside the allowed range "
                              f"[{m['low']}, {m['high']}]")
    elif kind is float:
        if not is_number(value):
            raise ConfigError(f"{name} = {value!r} must be a number")
        check_range(name, value, m["low"], m["high"], low_open=m["low_open"],
                    high_open=m["high_open"])
    elif kind == PAIR:
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise ConfigError(f"{name} = {value!r} must be a pair [lo, hi]")
        lo, hi = value
        if not is_number(lo) or not (is_number(hi) or (hi is None and m["auto"])):
            raise ConfigError(f"{name} = {list(value)} must be two numbers"
                              + (" (hi may be null: auto)" if m["auto"] else ""))
        check_range(f"{name}[0]", lo, m["low"], math.inf)
        if hi is not None:
            check_range(f"{name}[1]", hi, lo, math.inf)
    elif kind == NAMES:
        other = next((v for v in value if not isinstance(v, str)), None) \
            if isinstance(value, (list, tuple)) else value
        if other is not None:
            raise ConfigError(f"{name} = {value!r} must be a list of names; {other!r} is none "
                              f"(write a name as a string, quoted in YAML: '{other}')")
    else:
        raise TypeError(f"field {name}: unknown kind {kind!r}")


def _number(text: str):
    """An int option: an int as written (a 20-digit seed exactly), else a float that the
    field's rule takes when integral (``--N 6e2``: 600), as in a config."""
    return int(text) if text.strip().lstrip("+-").isdigit() else float(text)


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
            value = getattr(self, f.name)
            _check_field(self.field_name(f.name), value, _meta(f))
            if _meta(f)["kind"] is int and isinstance(value, float):   # N: 6e2 passes as 600
                object.__setattr__(self, f.name, int(value))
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
                kw.update(type=_number if m["kind"] is int else m["kind"], default=default,
                          metavar=f.name.upper())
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
