"""Sweeps: a config's ``sweeps`` block expanded, at parse time, into ordinary cases.

A sweep has a ``name``, a ``base`` case (any keys of a case), and axes: ``product``
(every combination of the listed values) and optionally ``zip`` (lists of equal length
varied together; the zipped rows are combined with the product axes). An axis is any
case key, a dotted key for a case block (``dt.placement``, ``structure.sigma_r``) or
one of the resolved keys ``N_min`` and the fit-range forms (docs/methods.md section 8);
an axis named ``label`` only names the points (ids, tables), for a zip of several cases.
Each point is base + axis values (its trials capped by ``fewer_trials`` where it has more
disks than that rule's N_above), then checked by :func:`fracpack.scene.read_scene`
exactly like a hand-written case, naming the sweep, the axis and the value.

Ids come from a template (``id``: ``{axis}`` fields; default ``<name>-<axis><value>-...``)
and values are written exactly: an integer as itself, a float as its shortest
round-trip form (``repr``), so two distinct values never share an id or a path.
A point equal to a case already in the scene (hand-written or another sweep's) is that
case: it is computed once and appears in both tables.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from dataclasses import dataclass

from .errors import ConfigError
from .settings import ID_PATTERN, Settings, document, setting

#: the axis that only names points (ids, tables): not a case key
LABEL = "label"
#: most points of one sweep, counted before it is expanded: each point is a case with its
#: jobs in Snakemake's DAG (1e4 points did not finish a dry run in 400 s; 1e9 was a
#: MemoryError at 7.6 GB)
MAX_POINTS = 1000
#: the keys of a sweep that are mappings (the others: :class:`SweepKeys`)
BLOCK_KEYS = ("base", "product", "zip", "fewer_trials", "figure")
FIGURE_KEYS = ("x", "series", "panels")
#: short prefixes of numeric axes in default ids (string axes show their value only)
ID_PREFIX = {"D": "D", "ratio": "R", "m": "m", "N": "N", "N_min": "N", "phi": "phi",
             "trials": "t", "seed": "s", "sigma_r": "sr"}
#: axes that split a sweep's figure into panels by default (the first one present)
PANEL_AXES = ("bc", "dt.placement", "protocol")
#: axes that can be a figure's x axis by default, in order of preference
X_AXES = ("ratio", "phi", "D", "N_min", "N")


@dataclass(frozen=True)
class Sweep:
    """One expanded sweep.

    Attributes
    ----------
    name : str
    axes : tuple of str
        Axis keys in config order (zip axes first).
    points : tuple of (str, tuple)
        (case id, the axis values as configured) per point, in expansion order.
    skipped : tuple of (tuple, str)
        (axis values, why) of the points left out (``max_N0``).
    x, series, panels : str, tuple of str, tuple of str
        The figure: x axis, the axes whose values make the series, those of the panels.
    """

    name: str
    axes: tuple
    points: tuple
    skipped: tuple
    x: str
    series: tuple
    panels: tuple

    @property
    def case_ids(self) -> list[str]:
        return [cid for cid, _ in self.points]


def value_text(value) -> str:
    """An axis value as ids and tables write it: exact, and the same for equal values."""
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):     # a range: lo_hi
        return "_".join(value_text(v) for v in value)
    return str(value)


def values_text(values) -> str:
    """A point's axis values as the sweep-table command takes them: comma-separated."""
    return ",".join(value_text(v) for v in values)


def _where(name, axis=None, value=None) -> str:
    out = f"sweep {name}"
    if axis is not None:
        out += f": axis {axis}"
    if value is not None:
        out += f" = {value!r}"
    return out


def _set(case: dict, key: str, value, where: str) -> None:
    """Set a case key, dotted for a block (``dt.placement``)."""
    *blocks, last = key.split(".")
    node = case
    for b in blocks:
        child = node.setdefault(b, {})
        if not isinstance(child, dict):
            raise ConfigError(f"config: {where}: {b} is not a block of the base case")
        node = child
    node[last] = value


def _default_template(name: str, axes) -> str:
    parts = [name]
    for axis in axes:
        short = ID_PREFIX.get(axis.split(".")[-1])
        parts.append(f"{short}{{{axis}}}" if short else f"{{{axis}}}")
    return "-".join(parts)


def _fill(template: str, values: dict, where: str) -> str:
    def field(match):
        key = match.group(1)
        if key not in values:
            raise ConfigError(f"config: {where}: id template field {{{key}}} is not an axis; "
                              f"axes: {sorted(values)}")
        return value_text(values[key])
    return re.sub(r"\{([A-Za-z0-9_.]+)\}", field, template)


def _axes(raw: dict, key: str, where: str) -> dict:
    block = raw.get(key) or {}
    if not isinstance(block, dict):
        raise ConfigError(f"config: {where}: {key} must be a mapping of axis -> list of values")
    for axis, values in block.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(f"config: {where}: {key}.{axis} must be a non-empty list, "
                              f"got {values!r}")
        if key == "product" and len({value_text(v) for v in values}) != len(values):
            raise ConfigError(f"config: {where}: {key}.{axis} lists a value twice: {values}")
    return dict(block)


def _figure(raw: dict, axes: tuple, where: str) -> tuple[str, tuple, tuple]:
    fig = raw.get("figure") or {}
    if not isinstance(fig, dict):
        raise ConfigError(f"config: {where}: figure must be a mapping with {list(FIGURE_KEYS)}")
    unknown = sorted(set(fig) - set(FIGURE_KEYS))
    if unknown:
        raise ConfigError(f"config: {where}: figure: unknown keys {unknown}; allowed: "
                          f"{list(FIGURE_KEYS)}")
    x = fig.get("x", next((a for a in X_AXES if a in axes), axes[0]))
    panels = fig.get("panels", [next((a for a in PANEL_AXES if a in axes and a != x), None)])
    panels = tuple(p for p in ([panels] if isinstance(panels, str) else panels) if p)
    series = fig.get("series", [a for a in axes if a != x and a not in panels])
    series = tuple([series] if isinstance(series, str) else series)
    for role, names in (("x", (x,)), ("panels", panels), ("series", series)):
        for n in names:
            if n not in axes:
                raise ConfigError(f"config: {where}: figure.{role} = {n!r} is not an axis; "
                                  f"axes: {list(axes)}")
    return x, series, panels


@document
@dataclass(frozen=True)
class SweepKeys(Settings):
    """The scalar keys of a sweep block."""

    name: str = setting(help_text="names tables/sweep-<name>.* and figures/sweep-<name>.*",
                        kind=str, pattern=ID_PATTERN)
    id: str | None = setting(None, "id template of the points: {axis} fields (default "
                                   "<name>-<axis><value>-...)", kind=str, optional=True)
    max_N0: float | None = setting(None, "leave out points with round((R/a)^D) above this",
                                   kind=float, low=1.0, low_open=False, optional=True)


@document
@dataclass(frozen=True)
class FewerTrials(Settings):
    """A sweep's ``fewer_trials``: points with more than N_above disks run at most ``trials``
    trials (DT settings only; not with a trials axis)."""

    section = "fewer_trials"

    N_above: int = setting(help_text="points with more disks than this run fewer trials",
                           kind=int, low=1)
    trials: int = setting(help_text="the most trials of such a point", kind=int, low=1)


#: every key of a sweep block
SWEEP_KEYS = tuple(SweepKeys.keys()) + BLOCK_KEYS


def _n0(case: dict):
    """N0 = round((R/a)^D) of a point that gives ratio and D, else None."""
    try:
        return round(float(case["ratio"]) ** float(case["D"]))
    except (KeyError, TypeError, ValueError, OverflowError):
        return None


def _fewer_trials(rule, where: str):
    """``fewer_trials: {N_above, trials}`` checked: (N_above, trials) or None."""
    if rule is None:
        return None
    if not isinstance(rule, dict):
        raise ConfigError(f"config: {where}: fewer_trials = {rule!r} must be a mapping with "
                          f"the keys {FewerTrials.keys()}")
    try:
        rule = FewerTrials.from_dict(rule)
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None
    return int(rule.N_above), int(rule.trials)


def expand(raw: dict) -> tuple[dict, list[tuple[tuple, dict]], list[tuple[tuple, str]]]:
    """Expand one sweep block into raw cases.

    Returns
    -------
    info : dict
        name, axes, figure (x, series, panels), fewer_trials ((N_above, trials) or None:
        points with more than N_above disks run at most that many trials).
    points : list of (values, case)
        The axis values (tuple, config order) and the raw case of each point, ``id`` set.
    skipped : list of (values, why)
    """
    if not isinstance(raw, dict):
        raise ConfigError(f"config: a sweep must be a mapping, got {raw!r}")
    name = raw.get("name")
    where = _where(name) if isinstance(name, str) else "a sweep"
    unknown = sorted(set(raw) - set(SWEEP_KEYS))
    if unknown:
        raise ConfigError(f"config: {where}: unknown keys {unknown}; allowed: {list(SWEEP_KEYS)}")
    try:
        keys = SweepKeys.from_dict({k: v for k, v in raw.items() if k not in BLOCK_KEYS})
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None
    base = raw.get("base")
    if not isinstance(base, dict) or "id" in base:
        raise ConfigError(f"config: {where}: base must be a mapping of case keys without id")
    zipped, product = _axes(raw, "zip", where), _axes(raw, "product", where)
    if not zipped and not product:
        raise ConfigError(f"config: {where}: give axes in product (and optionally zip)")
    both = sorted(set(zipped) & set(product))
    if both:
        raise ConfigError(f"config: {where}: axes {both} are in both zip and product")
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        raise ConfigError(f"config: {where}: zip lists must have equal lengths, got "
                          f"{ {k: len(v) for k, v in zipped.items()} }")
    axes = tuple(zipped) + tuple(product)
    sizes = {"zip": len(next(iter(zipped.values())))} if zipped else {}
    sizes.update((axis, len(v)) for axis, v in product.items())
    count = math.prod(sizes.values())
    if count > MAX_POINTS:
        raise ConfigError(f"config: {where}: {count} points ("
                          f"{' x '.join(f'{k} {n}' for k, n in sizes.items())}), more than "
                          f"the {MAX_POINTS} a sweep may have: split it or give fewer values")
    max_n0 = keys.max_N0
    fewer = _fewer_trials(raw.get("fewer_trials"), where)
    if fewer is not None and "trials" in axes:
        raise ConfigError(f"config: {where}: fewer_trials and a trials axis exclude each other "
                          f"(give the trials in the axis)")
    template = keys.id if keys.id is not None else _default_template(name, axes)
    rows = list(zip(*zipped.values())) if zipped else [()]
    if len({tuple(map(value_text, r)) for r in rows}) != len(rows):
        raise ConfigError(f"config: {where}: zip lists the same row of values twice")
    points, skipped = [], []
    for zrow, prow in itertools.product(rows, itertools.product(*product.values())):
        values = zrow + prow
        case = copy.deepcopy(base)
        for axis, value in zip(axes, values):
            if axis != LABEL:
                _set(case, axis, value, _where(name, axis, value))
        n0 = _n0(case)
        if max_n0 is not None and n0 is not None and n0 > max_n0:
            skipped.append((values, f"N0 = round((R/a)^D) = {n0} > max_N0 = "
                                    f"{value_text(max_n0)}"))
            continue
        case["id"] = _fill(template, dict(zip(axes, values)), where)
        points.append((values, case))
    ids = [c["id"] for _, c in points]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ConfigError(f"config: {where}: the id template {template!r} gives the same id to "
                          f"several points ({dup[:3]}); put every axis in it")
    x, series, panels = _figure(raw, axes, where)
    return {"name": name, "axes": axes, "x": x, "series": series, "panels": panels,
            "fewer_trials": fewer}, points, skipped


def point_error(name: str, axes, values, err: ConfigError) -> ConfigError:
    """A case error of a sweep point, naming the sweep and the point's axis values."""
    point = ", ".join(f"{a} = {value_text(v)}" for a, v in zip(axes, values))
    return ConfigError(f"config: {_where(name)}: point {point}: "
                       f"{str(err).removeprefix('config: ')}")
