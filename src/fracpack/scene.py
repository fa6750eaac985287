"""A workflow scene: one config, checked whole before any job, and the settings of its jobs.

:func:`read_scene` refuses every mistake it can see at parse time (a snakemake dry run
included) with a :class:`~fracpack.errors.ConfigError` that names the case and the key:
unknown keys at every level, values out of range (by the settings classes' own rules),
an N that is not a multiple of the m that R/a needs, fit ranges outside the grids, and
the protocol and boundary-condition rules. The rules read :attr:`Scene.cases` and pass
each job's settings to the ``fracpack`` command line with ``to_argv()``.

Config layout (workflow/schemas/config.schema.yaml describes it too): top-level
``results``, ``cases``, ``sweeps`` (:mod:`fracpack.sweep`: expanded here into cases),
and the blocks ``structure``, ``pores`` (with ``erosion``), ``cp``, ``report`` and
``disks`` (:class:`~fracpack.settings.DiskSettings`: the radii of every DT-made case); a
case has the keys of :class:`CaseSettings`, its protocol's settings keys (``D``, ``N``,
...) and the blocks ``dt``, ``cp``, ``gap``, ``structure`` and ``fit``.

Two case keys are resolved here, before the settings see them (docs/methods.md section
8): ``N_min`` (with ``ratio``) becomes N = m N0 with N0 = round((R/a)^D) and the
smallest m that gives N >= N_min; the fit forms ``q_a``, ``q_frac``, ``r_a``, ``r_frac``
become ``q`` (in qR) and ``r`` (in r/R) with the case's R/a.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

from . import sweep as sweeps
from .disks import is_integral, power_law_disks, resolve_counts
from .errors import ConfigError
from .job_checks import check_cp_reach, check_pore_raster
from .packing import STORED_PROTOCOL
from .settings import (ID_PATTERN, MAX_TRIALS, CPParams, DiskSettings, DTSettings, ErosionSettings,
                       FitSettings, GapSettings, PoreSettings, ReportSettings, Settings,
                       StructureSettings, TrimSettings, document, setting)


@dataclass(frozen=True)
class ProtocolRule:
    """What the case of one protocol takes and needs.

    :data:`PROTOCOL_RULES` is the one statement of the protocol and boundary-condition
    rules: :func:`read_scene` checks a case by it, and :func:`config_schema` writes it as
    the schema's per-protocol ``allOf``.
    """

    #: the settings classes its keys feed: their case-level keys and blocks are the case's
    #: keys, their required fields its required keys
    settings: tuple
    #: the boundary condition of its packings (None: the case's own ``bc``, either)
    bc: str | None = None
    #: :class:`CaseSettings` keys only this protocol takes, and those of them it needs
    own: tuple = ()
    needs: tuple = ()


#: a case's protocol ids (what each stores in its packings: fracpack.packing.STORED_PROTOCOL)
PROTOCOLS = tuple(STORED_PROTOCOL)
#: the rules of each (tests/unit/test_scene.py: one for every id of PROTOCOLS)
PROTOCOL_RULES = {
    "dt": ProtocolRule((DTSettings,), own=("trials",)),
    "trim": ProtocolRule((TrimSettings,), bc="zero", own=("source",), needs=("source",)),
    "cp": ProtocolRule((DTSettings, CPParams), bc="periodic", own=("trials",)),
    "dtcp": ProtocolRule((DTSettings, CPParams), bc="periodic", own=("trials",)),
    "gap": ProtocolRule((GapSettings,), bc="zero"),
}
#: protocols whose packings are made by DT (CP and DT+CP: the DT start packing)
DT_PROTOCOLS = tuple(p for p, rule in PROTOCOL_RULES.items() if DTSettings in rule.settings)
#: the forms in which a DT case gives its disk counts, exactly one of them
#: (:func:`resolve_n_min` and :class:`~fracpack.settings.DTSettings` check them)
COUNT_FORMS = (("N", "ratio"), ("N", "m"), ("N_min", "ratio"))
TOP_KEYS = ("results", "cases", "sweeps", "structure", "pores", "cp", "report", "disks")


@document
@dataclass(frozen=True)
class CaseSettings(Settings):
    """The keys of a case that no stage's settings hold: its name, protocol and counts."""

    id: str = setting(help_text="case id, used in paths", kind=str, pattern=ID_PATTERN,
                      case_level=True)
    protocol: str = setting(help_text="dt: random addition; trim: boundary-trimmed copy of "
                                      "another case; cp, dtcp: LAMMPS constant pressure; gap: "
                                      "Apollonian bearing", kind=str, choices=PROTOCOLS,
                            case_level=True)
    trials: int = setting(1, "independent packings of the case (dt, cp, dtcp)", low=1,
                          high=MAX_TRIALS, case_level=True)
    pores: bool = setting(False, "run the pore analysis on the case", case_level=True)
    source: str | None = setting(None, "trim: the case whose packings are trimmed", kind=str,
                                 pattern=ID_PATTERN, optional=True, case_level=True)


@document
@dataclass(frozen=True)
class CPScheduler(Settings):
    """The keys of a cp block that are scheduler hints of a CP job, not :class:`CPParams`."""

    section = "cp"

    runtime: int = setting(60, "scheduler hint: minutes of one CP job", low=1, cli=False)
    mem_mb: int = setting(2000, "scheduler hint: memory of one CP job (MB)", low=1, cli=False)


#: the case keys of every protocol: CaseSettings' and the structure keys
COMMON_KEYS = tuple(k for k in CaseSettings.keys()
                    if not any(k in rule.own for rule in PROTOCOL_RULES.values())) \
    + ("fit", "structure") + tuple(StructureSettings.keys(case_level=True))


def protocol_keys(protocol: str) -> tuple:
    """The case keys a protocol takes besides :data:`COMMON_KEYS` (by :data:`PROTOCOL_RULES`)."""
    rule = PROTOCOL_RULES[protocol]
    keys = list(rule.own) + (["bc"] if rule.bc else [])
    for cls in rule.settings:
        keys += cls.keys(case_level=True) + ([cls.section] if cls.keys(case_level=False) else [])
    if DTSettings in rule.settings:
        keys += [k for form in COUNT_FORMS for k in form]
    return tuple(dict.fromkeys(keys))


def protocol_needs(protocol: str) -> tuple:
    """The case keys a protocol requires besides ``id``, ``protocol``, ``fit`` (and besides
    its counts, :data:`COUNT_FORMS`)."""
    rule = PROTOCOL_RULES[protocol]
    counts = {k for form in COUNT_FORMS for k in form} if DTSettings in rule.settings else set()
    return tuple(dict.fromkeys(list(rule.needs) + [
        k for cls in rule.settings for k in cls.keys(case_level=True, required=True) if k not in counts]))


@dataclass(frozen=True)
class Case:
    """One case of a scene with the settings of each of its stages (None: not its stage)."""

    keys: CaseSettings
    fit: FitSettings
    structure: StructureSettings
    dt: DTSettings | None = None
    disks: DiskSettings = DiskSettings()
    cp: CPParams | None = None
    cp_runtime: int = CPScheduler.runtime
    cp_mem_mb: int = CPScheduler.mem_mb
    gap: GapSettings | None = None
    trim: TrimSettings | None = None

    @property
    def id(self) -> str:
        return self.keys.id

    @property
    def protocol(self) -> str:
        return self.keys.protocol

    def dt_argv(self, trial) -> str:
        """The ``fracpack pack dt`` options of one trial. The default radii add no option,
        so the jobs of results made before the ``disks`` block keep their command line (a
        changed one reruns them)."""
        radii = "" if self.disks == DiskSettings() else " " + self.disks.to_argv()
        return self.dt.to_argv(trial=int(trial)) + radii


@dataclass(frozen=True)
class Scene:
    """A checked config: where its results go, its cases and the scene-wide settings."""

    results: str
    cases: dict
    pores: PoreSettings
    erosion: ErosionSettings
    report: ReportSettings
    #: ids of the cases listed under ``cases`` (the scene's own tables and figures)
    listed: tuple = ()
    #: name -> :class:`fracpack.sweep.Sweep`
    sweeps: dict = dataclasses.field(default_factory=dict)

    def n_trials(self, case_id: str) -> int:
        case = self.cases[case_id]
        if case.protocol == "trim":
            return self.n_trials(case.keys.source)
        return 1 if case.protocol == "gap" else case.keys.trials

    def bc(self, case_id: str) -> str:
        """The boundary condition of a case's packings (gap and trim ones are zero BC)."""
        case = self.cases[case_id]
        return PROTOCOL_RULES[case.protocol].bc or case.dt.bc

    def pore_case_ids(self, *, listed: bool = False) -> list[str]:
        """The cases with pores; ``listed``: only those under ``cases`` (Table II and the
        pore figures; sweep points have theirs in their sweep table)."""
        ids = self.listed if listed else self.cases
        return [cid for cid in ids if self.cases[cid].keys.pores]

    def pore_trials(self, case_id: str) -> int:
        """How many trials of a case get pores: the first ``pores.trials`` (all by default)."""
        n = self.n_trials(case_id)
        return n if self.pores.trials is None else min(n, self.pores.trials)

    def pore_readings(self) -> list[str]:
        """The pore readings: the main one (``pores.count``), then ``pores.readings``."""
        return [self.pores.reading, *(self.pores.readings or ())]

    def packing_figure_cases(self) -> list[str]:
        """The cases that get a packing picture: those named, every listed case by default."""
        named = self.report.packing_figures
        return list(self.listed) if named is None else list(named)


def default_results(configfiles) -> str:
    """The results directory of a scene that names none: ``results`` for the repository's
    config.yaml, ``results-<stem>`` for files given with ``--configfile`` (so that a scene
    never writes into another's directory unless it names it)."""
    stems = [Path(p).stem for p in configfiles or ()]
    return "results-" + "-".join(stems) if stems else "results"


#: the characters of a results path: it is written into shell commands and Snakemake
#: patterns, where a space, a shell metacharacter or a brace would be executed or expanded
RESULTS_CHARACTERS = r"[A-Za-z0-9._/+-]"
#: longest name in a results path (NAME_MAX), and longest results path (room under PATH_MAX
#: for the case ids and file names below it)
NAME_MAX, RESULTS_MAX = 255, 1024


def check_results(results) -> str:
    """The results directory of a config, normalised: a non-empty path of the characters
    :data:`RESULTS_CHARACTERS`, not over-long, that is a directory or can be made one;
    one outside the project directory (the working directory) only when given as an
    absolute path, so that ``results: ../x`` cannot write elsewhere by a slip."""
    if not isinstance(results, str) or not results.strip():
        raise ConfigError(f"config: results = {results!r} must be a non-empty directory path")
    bad = sorted(set(re.sub(RESULTS_CHARACTERS, "", results)))
    if bad:
        raise ConfigError(f"config: results = {results!r} holds {''.join(bad)!r}: a results "
                          f"path may hold letters, digits and . _ / + - only (it is written "
                          f"into shell commands)")
    path = os.path.normpath(results)
    longest = max(path.split(os.sep), key=len)
    if len(path) > RESULTS_MAX or len(longest) > NAME_MAX:
        raise ConfigError(f"config: results = {results[:40]!r}... is too long: at most "
                          f"{RESULTS_MAX} characters, {NAME_MAX} between two slashes")
    if not os.path.isabs(path) and (path == os.pardir or path.startswith(os.pardir + os.sep)):
        raise ConfigError(f"config: results = {results!r} lies outside the project directory; "
                          f"give it as an absolute path to write there")
    existing = path
    while not os.path.lexists(existing):
        existing = os.path.dirname(existing) or os.curdir
    if not os.path.isdir(existing):
        what = "is" if existing == path else f"lies under {existing!r}, which is"
        raise ConfigError(f"config: results = {results!r} {what} an existing file, not a "
                          f"directory: give a directory path")
    return path


def _unknown(keys, allowed, where: str) -> None:
    unknown = sorted(set(keys) - set(allowed))
    if unknown:
        raise ConfigError(f"config: {where}: unknown keys {unknown}; allowed: {sorted(allowed)}")


def _block(config: dict, key: str, where: str) -> dict:
    value = config.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"config: {where}: {key} must be a mapping, got {value!r}")
    return dict(value)


def _settings(cls, where: str, block: dict, case: dict | None = None, **given):
    """Settings of ``cls`` from a config block and the case-level keys; errors name ``where``."""
    _unknown(block, cls.keys(case_level=False), f"{where}: {cls.section}")
    values = dict(block)
    for key in cls.keys(case_level=True):
        if case is not None and key in case:
            values[key] = case[key]
    missing = [cls.field_name(f.name) for f in dataclasses.fields(cls)
               if f.default is dataclasses.MISSING and f.name not in values and f.name not in given]
    if missing:
        raise ConfigError(f"config: {where}: {', '.join(missing)} required")
    try:
        return cls(**cls.from_config_values(values), **given)
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None


def resolve_n_min(raw: dict, where: str) -> dict:
    """A case with ``N_min`` and ``ratio``: N = m N0, N0 = round((R/a)^D), m the smallest
    that gives N >= N_min. The case then has N and m instead (R/a = N0^(1/D) is the one
    its packings use and report)."""
    if "N_min" not in raw:
        return raw
    if "N" in raw or "m" in raw or "ratio" not in raw:
        raise ConfigError(f"config: {where}: N_min needs ratio (R/a) and neither N nor m")
    try:
        D, ratio = raw.get("D"), raw["ratio"]
        DTSettings.check_fields(D=D, ratio=ratio)      # the DT settings' rules, before N exists
        n_min = raw["N_min"]
        if not is_integral(n_min) or n_min < 1:
            raise ConfigError(f"N_min = {n_min!r} must be an integer >= 1")
    except (ConfigError, TypeError, ValueError) as err:
        raise ConfigError(f"config: {where}: {err}") from None
    n0 = max(1, round(ratio ** D))
    m = max(1, math.ceil(int(n_min) / n0))
    out = {k: v for k, v in raw.items() if k not in ("N_min", "ratio")}
    return {**out, "N": m * n0, "m": m}


#: the forms of a fit range: key -> (axis, the conversion to q*R or r/R at R/a = ratio)
FIT_FORMS = {
    "q": ("q", lambda v, ratio: v),                               # q*R
    "q_a": ("q", lambda v, ratio: v * ratio),                     # q*a
    "q_frac": ("q", lambda v, ratio: 2 * math.pi * ratio ** v),   # of log(2pi/R .. 2pi/a)
    "r": ("r", lambda v, ratio: v),                               # r/R
    "r_a": ("r", lambda v, ratio: v / ratio),                     # r/a
    "r_frac": ("r", lambda v, ratio: ratio ** (v - 1.0)),          # of log(a .. R)
}


def case_ratio(protocol: str, raw: dict):
    """The R/a of a case's packings from its keys (None where it depends on another case)."""
    if protocol in DT_PROTOCOLS:
        try:
            m, n0, ratio = resolve_counts(raw.get("D"), raw.get("N"), raw.get("m"),
                                          raw.get("ratio"))
        except (ConfigError, TypeError, ValueError):
            return None     # the DT settings say what is wrong
        return n0 ** (1.0 / float(raw["D"]))
    if protocol == "gap":
        return raw.get("ratio")
    return None


def resolve_fit(block: dict, ratio, where: str) -> dict:
    """A fit block with one form per range (:data:`FIT_FORMS`) as ``q`` (qR) and ``r`` (r/R)."""
    out = {k: v for k, v in block.items() if k not in FIT_FORMS}
    for axis in ("q", "r"):
        given = [k for k in FIT_FORMS if FIT_FORMS[k][0] == axis and k in block]
        if len(given) != 1:
            raise ConfigError(f"config: {where}: fit needs one of {axis}, {axis}_a, {axis}_frac "
                              f"(the {axis} fit range in units of R, of a, or as fractions of "
                              f"the log range between them), got {given or 'none'}")
        key = given[0]
        pair = block[key]
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair)):
            raise ConfigError(f"config: {where}: fit.{key} = {pair!r} must be [lo, hi]")
        if key == axis:
            out[axis] = list(pair)
            continue
        if ratio is None:
            raise ConfigError(f"config: {where}: fit.{key} needs the case's R/a; give fit.{axis} "
                              f"in units of R for this protocol")
        out[axis] = [FIT_FORMS[key][1](float(v), float(ratio)) for v in pair]
    return out


def _read_case(raw, config: dict) -> Case:
    if not isinstance(raw, dict):
        raise ConfigError(f"config: a case must be a mapping, got {raw!r}")
    where = f"case {raw.get('id', '?')}"
    keys = _settings(CaseSettings, where, {}, raw)
    where = f"case {keys.id}"
    # unknown keys first: a typo (a sweep axis `ratoi`) must not read as a missing key
    _unknown(raw, COMMON_KEYS + protocol_keys(keys.protocol), f"{where} (protocol {keys.protocol})")
    rule = PROTOCOL_RULES[keys.protocol]
    out = {"keys": keys}
    if DTSettings in rule.settings:
        raw = resolve_n_min(raw, where)
        if not any(k in raw for k in ("ratio", "m")) or "N" not in raw:
            raise ConfigError(f"config: {where}: the disk count is missing: give N with ratio "
                              f"or m, or N_min with ratio (docs/methods.md section 8)")
        # the disk set before the fit ranges that its R/a converts
        out["dt"] = _settings(DTSettings, where, _block(raw, "dt", where), raw)
    for key in rule.needs:
        if raw.get(key) is None:
            raise ConfigError(f"config: {where}: protocol {keys.protocol} needs {key} "
                              f"({CaseSettings._field(key).metadata['help']})")
    out["fit"] = fit = _settings(FitSettings, where, resolve_fit(
        _block(raw, "fit", where), case_ratio(keys.protocol, raw), where))
    out["structure"] = structure = _settings(StructureSettings, where,
                                             {**_block(config, "structure", "structure"),
                                              **_block(raw, "structure", where)}, raw)
    try:
        fit.check_grid(structure)
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None
    # the scene's radii reading, read with every case (a GAP-only scene's too: a typo must
    # not wait); only the DT-made cases use it
    out["disks"] = _settings(DiskSettings, "top level", _block(config, "disks", "disks"))
    if CPParams in rule.settings:
        out["cp"], hints = _cp_settings({**_block(config, "cp", "cp"),
                                         **_block(raw, "cp", where)}, where)
        out["cp_runtime"], out["cp_mem_mb"] = int(hints.runtime), int(hints.mem_mb)
    if GapSettings in rule.settings:
        out["gap"] = _settings(GapSettings, where, _block(raw, "gap", where), raw)
    if TrimSettings in rule.settings:
        out["trim"] = _settings(TrimSettings, where, {}, raw)
    return Case(**out)


def _cp_settings(block: dict, where: str) -> tuple:
    """The :class:`CPParams` and the :class:`CPScheduler` hints of a cp block."""
    hints = {k: v for k, v in block.items() if k in CPScheduler.keys()}
    try:
        return (CPParams.from_dict({k: v for k, v in block.items() if k not in hints}),
                CPScheduler.from_dict(hints))
    except (ConfigError, TypeError) as err:
        raise ConfigError(f"config: {where}: {err}") from None


def _check_protocol_rules(scene: Scene, raw_cases: dict) -> None:
    """Boundary conditions of the protocols, trim sources, and what a periodic grid allows."""
    for cid, case in scene.cases.items():
        where = f"config: case {cid}"
        bc, rule = raw_cases[cid].get("bc"), PROTOCOL_RULES[case.protocol]
        if rule.bc is not None and bc not in (None, rule.bc):
            raise ConfigError(f"{where}: bc = {bc!r}; protocol {case.protocol} makes {rule.bc} BC "
                              f"packings, bc must be {rule.bc!r}")
        if case.protocol == "trim":
            seen, source = {cid}, case.keys.source
            while True:
                if source not in scene.cases:
                    raise ConfigError(f"{where}: source {source!r} is not a case id")
                if source in seen:
                    raise ConfigError(f"{where}: trim sources form a cycle through {source}")
                if scene.bc(source) != "zero":
                    raise ConfigError(f"{where}: trim applies to bc = zero only; source {source} "
                                      f"has bc = {scene.bc(source)}")
                if scene.cases[source].protocol != "trim":
                    break
                seen.add(source)
                source = scene.cases[source].keys.source
        if CPParams in rule.settings:
            check_cp_reach(case.dt, where)
        pores = case.keys.pores and case.protocol in ("dt", "cp", "dtcp")
        periodic_dt = case.protocol == "dt" and case.dt.bc == "periodic"
        if pores or periodic_dt:
            # the quantile disk set, made once for the checks that read it
            d = case.dt
            disks = power_law_disks(d.D, d.N, d.phi, m=d.m, ratio=d.ratio)
        if pores:
            check_pore_raster(scene, case, disks.radii[-1], where)
        if periodic_dt:
            # the DT radii are known before packing (CP ones grow with the compression; random
            # radii are a draw whose largest lies near the quantiles' R, and the structure
            # stage checks the packing's own)
            R = disks.R
            try:
                case.structure.check_packing(R, "periodic")
                case.fit.check_defined(case.structure, R, "periodic")
            except ConfigError as err:
                raise ConfigError(f"{where}: {err}") from None


def read_scene(config: dict, *, default_results: str = "results") -> Scene:
    """Check a whole config and return its scene.

    Parameters
    ----------
    config : dict
        The parsed config (after :func:`fracpack.configfile.numbers_from_yaml`).
    default_results : str
        The results directory when the config names none (:func:`default_results`).

    Raises
    ------
    ConfigError
        Naming the case and the key of the first mistake.
    """
    if not isinstance(config, dict):
        raise ConfigError("config: must be a mapping")
    _unknown(config, TOP_KEYS, "top level")
    results = check_results(config.get("results", default_results))
    raw = config.get("cases") or []
    raw_sweeps = config.get("sweeps") or []
    if not isinstance(raw, list) or not isinstance(raw_sweeps, list) or not (raw or raw_sweeps):
        raise ConfigError("config: cases must be a list of cases and sweeps a list of sweeps, "
                          "one of them non-empty")
    cases = {}
    for c in raw:
        case = _read_case(c, config)
        if case.id in cases:
            raise ConfigError(f"config: case {case.id}: case ids must be unique")
        cases[case.id] = case
    listed = tuple(cases)
    sweep_map, raw = _read_sweeps(raw_sweeps, config, cases, list(raw))
    pores_block = _block(config, "pores", "pores")
    erosion = _settings(ErosionSettings, "pores", _block(pores_block, "erosion", "pores"))
    pores_block.pop("erosion", None)
    pores = _settings(PoreSettings, "top level", pores_block)
    report = _settings(ReportSettings, "top level", _block(config, "report", "report"))
    for cid in report.packing_figures or ():
        if cid not in cases:
            raise ConfigError(f"config: report.packing_figures: {cid!r} is not a case id")
    if "cp" in config:   # checked even where no case uses it: a typo must not wait
        _cp_settings(_block(config, "cp", "cp"), "cp")
    scene = Scene(results=results, cases=cases, pores=pores, erosion=erosion, report=report,
                  listed=listed, sweeps=sweep_map)
    _check_protocol_rules(scene, {c["id"]: c for c in raw})
    return scene


def _same_case_key(case: Case) -> str:
    """What makes two cases the same computation: everything but the id."""
    keys = {k: v for k, v in dataclasses.asdict(case.keys).items() if k != "id"}
    return repr((dataclasses.replace(case, keys=None), keys))


def _read_sweeps(raw_sweeps, config: dict, cases: dict, raw_cases: list):
    """Expand the sweeps into ``cases`` (in place); a point equal to a known case is that
    case. Returns (name -> Sweep, the raw cases with the new points appended)."""
    known = {_same_case_key(c): cid for cid, c in cases.items()}
    out = {}
    for raw in raw_sweeps:
        info, points, skipped = sweeps.expand(raw)
        rule = info.pop("fewer_trials")
        if info["name"] in out:
            raise ConfigError(f"config: sweep {info['name']}: sweep names must be unique")
        refs = []
        for values, c in points:
            try:
                case = _read_case(c, config)
                # a point's N is known once it is read (N_min resolved)
                if rule and case.dt is not None and case.dt.N > rule[0] \
                        and case.keys.trials > rule[1]:
                    c = dict(c, trials=rule[1])
                    case = _read_case(c, config)
            except ConfigError as err:
                raise sweeps.point_error(info["name"], info["axes"], values, err) from None
            cid = known.get(_same_case_key(case))
            if cid is None:
                if case.id in cases:
                    raise ConfigError(f"config: sweep {info['name']}: point id {case.id} is "
                                      f"already the id of another case")
                cid = case.id
                cases[cid] = case
                known[_same_case_key(case)] = cid
                raw_cases.append(c)
            refs.append((cid, tuple(values)))
        out[info["name"]] = sweeps.Sweep(points=tuple(refs), skipped=tuple(skipped), **info)
    return out, raw_cases


# ---------------------------------------------------------------- the config schema


def _object(properties: dict, **extra) -> dict:
    return {"type": "object", "additionalProperties": False, "properties": properties, **extra}


def _case_level(*classes) -> dict:
    """The case-level properties of several settings classes (one fragment per key)."""
    out = {}
    for cls in classes:
        props = cls.schema_properties()
        for key in cls.keys(case_level=True):
            frag = {k: v for k, v in props[key].items() if k != "description"}
            if key in out and {k: v for k, v in out[key].items() if k != "description"} != frag:
                raise ValueError(f"case key {key} has two rules: {out[key]} and {props[key]}")
            out.setdefault(key, props[key])
    return out


def _block_properties(cls) -> dict:
    props = cls.schema_properties()
    return {k: props[k] for k in cls.keys(case_level=False)}


def sweep_schema() -> dict:
    """A sweep block (its points are checked as cases by :func:`read_scene`)."""
    axes = {"type": "object", "additionalProperties": {"type": "array", "minItems": 1},
            "description": "axis (a case key, dotted for a block: dt.placement) -> values"}
    names = {"oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]}
    return _object(
        {**sweeps.SweepKeys.schema_properties(),
         "base": {"type": "object", "description": "the keys every point shares (a case "
                                                   "without id)"},
         "product": {**axes, "description": "axes whose every combination is a point"},
         "zip": {**axes, "description": "axes varied together (equal lengths), combined "
                                        "with the product axes"},
         "fewer_trials": _object(sweeps.FewerTrials.schema_properties(),
                                 required=sweeps.FewerTrials.keys(required=True),
                                 description="points with more than N_above disks run at most "
                                             "this many trials (DT settings only; not with a "
                                             "trials axis)"),
         "figure": _object({"x": {"type": "string"}, "series": names, "panels": names},
                           description="axes of the sweep figure (defaults: ratio or phi on "
                                       "x, panels by bc, placement or protocol)")},
        required=["name", "base"],
        description="a sweep: points expanded into cases (fracpack.sweep)")


def protocol_schema() -> list:
    """:data:`PROTOCOL_RULES` as the case schema's ``allOf``: per protocol, the keys it needs
    (its counts in one of :data:`COUNT_FORMS`), its packings' bc, the keys it does not take."""
    every = set(k for p in PROTOCOL_RULES for k in protocol_keys(p))
    out = []
    for protocol, rule in PROTOCOL_RULES.items():
        then = {"required": list(protocol_needs(protocol))}
        if DTSettings in rule.settings:
            counts = sorted({k for form in COUNT_FORMS for k in form})
            then["oneOf"] = [{"required": list(form), "not": {"anyOf": [
                {"required": [k]} for k in counts if k not in form]}} for form in COUNT_FORMS]
        if rule.bc is not None:
            then["properties"] = {"bc": {"const": rule.bc}}
        others = sorted(every - set(protocol_keys(protocol)))
        if others:
            then["not"] = {"anyOf": [{"required": [k]} for k in others]}
        out.append({"if": {"properties": {"protocol": {"const": protocol}}}, "then": then})
    return out


def config_schema() -> dict:
    """The JSON schema of the workflow config, generated from the settings classes.

    workflow/schemas/config.schema.yaml is this, written by ``python -m fracpack.scene``;
    the schema repeats what :func:`read_scene` checks, for editors and for ``validate``.
    """
    cp = _object({**CPParams.schema_properties(), **CPScheduler.schema_properties()},
                 description="fracpack.settings.CPParams and the scheduler hints; a case's cp block "
                             "overrides the top-level one")
    pair = {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}}
    fit = _object(
        {**FitSettings.schema_properties(),
         "q_a": {**pair, "description": "fit range of S(q) in q*a"},
         "q_frac": {**pair, "description": "fit range of S(q) as fractions f of the log range: "
                                           "qR = 2pi (R/a)^f"},
         "r_a": {**pair, "description": "fit range of M(r) in r/a"},
         "r_frac": {**pair, "description": "fit range of M(r) as fractions f of the log range: "
                                           "r/a = (R/a)^f"}},
        allOf=[{"oneOf": [{"required": [k]} for k in FIT_FORMS if k.startswith(axis)]}
               for axis in ("q", "r")],
        description="fit ranges, each in one form: q in qR, q*a or log fraction; r in r/R, "
                    "r/a or log fraction (docs/methods.md section 8)")
    case = _object(
        {**_case_level(CaseSettings, DTSettings, TrimSettings, GapSettings, StructureSettings),
         "N_min": {"type": "integer", "minimum": 1,
                   "description": "with ratio: N = m round((R/a)^D), the smallest m with "
                                  "N >= N_min (instead of N and m)"},
         "fit": fit, "structure": {"$ref": "#/$defs/structure"},
         "dt": _object(_block_properties(DTSettings), description="options of the DT protocol"),
         "cp": {"$ref": "#/$defs/cp"},
         "gap": _object(_block_properties(GapSettings),
                        description="gap window (strip units) and truncation")},
        required=["id", "protocol", "fit"],
        allOf=protocol_schema())
    pores = _object({**PoreSettings.schema_properties(),
                     "erosion": _object(ErosionSettings.schema_properties(),
                                        description="the erosion picture")},
                    description="pore analysis of the cases with pores: true")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "description": "fracpack workflow configuration, generated from fracpack.settings "
                       "by `python -m fracpack.scene` (fracpack.scene.read_scene checks the "
                       "same and more, naming the case)",
        "type": "object", "additionalProperties": False,
        "anyOf": [{"required": ["cases"]}, {"required": ["sweeps"]}],
        "$defs": {"structure": _object(_block_properties(StructureSettings),
                                       description="grids (units of R) and methods of S(q) "
                                                   "and M(r); a case's block overrides the "
                                                   "top-level one"),
                  "cp": cp},
        "properties": {
            "results": {"type": "string",
                        "description": "directory of all outputs (default: results for "
                                       "config.yaml, results-<stem> for a --configfile)"},
            "cases": {"type": "array", "items": case},
            "sweeps": {"type": "array", "items": sweep_schema()},
            "structure": {"$ref": "#/$defs/structure"},
            "pores": pores,
            "cp": {"$ref": "#/$defs/cp"},
            "report": _object(ReportSettings.schema_properties(), description="figures"),
            "disks": _object(DiskSettings.schema_properties(),
                             description="how the radii of every DT-made case follow the law"),
        },
    }


if __name__ == "__main__":
    import sys

    import yaml

    sys.stdout.write("# Generated by `python -m fracpack.scene` from fracpack.settings: do not "
                     "edit.\n" + yaml.safe_dump(config_schema(), sort_keys=False, width=100))
