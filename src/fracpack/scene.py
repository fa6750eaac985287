"""A workflow scene: one config, checked whole before any job, and the settings of its jobs.

:func:`read_scene` refuses every mistake it can see at parse time (a snakemake dry run
included) with a :class:`~fracpack.disks.ConfigError` that names the case and the key:
unknown keys at every level, values out of range (by the settings classes' own rules),
an N that is not a multiple of the m that R/a needs, fit ranges outside the grids, and
the protocol and boundary-condition rules. The rules read :attr:`Scene.cases` and pass
each job's settings to the ``fracpack`` command line with ``to_argv()``.

Config layout (workflow/schemas/config.schema.yaml describes it too): top-level
``results``, ``cases``, and the blocks ``structure``, ``pores`` (with ``erosion``),
``cp`` and ``report``; a case has the keys of :class:`CaseSettings`, its protocol's
settings keys (``D``, ``N``, ...) and the blocks ``dt``, ``cp``, ``gap``, ``structure``
and ``fit``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path

from .cp import CPParams
from .disks import ConfigError, power_law_disks
from .settings import (DTSettings, ErosionSettings, FitSettings, GapSettings, PoreSettings,
                       ReportSettings, Settings, StructureSettings, TrimSettings, document,
                       setting)

PROTOCOLS = ("dt", "trim", "cp", "dtcp", "gap")
#: protocols whose packings are made by DT (CP and DT+CP: the DT start packing)
DT_PROTOCOLS = ("dt", "cp", "dtcp")
#: keys of a cp block that are scheduler hints, not CPParams: runtime (minutes), mem_mb
CP_SCHEDULER = {"runtime": 60, "mem_mb": 2000}
TOP_KEYS = ("results", "cases", "structure", "pores", "cp", "report")
ID_PATTERN = r"[A-Za-z0-9][A-Za-z0-9._-]*"
#: most trials of one case: Snakemake's DAG holds a few jobs per trial (a dry run of one
#: case took 18 s at 3000 trials and did not finish in 190 s, 1.2 GB, at 30000)
MAX_TRIALS = 1000


@document
@dataclass(frozen=True)
class CaseSettings(Settings):
    """The keys of a case that no stage's settings hold: its name, protocol and counts."""

    id: str = setting(help_text="case id, used in paths", kind=str, case_level=True)
    protocol: str = setting(help_text="dt: random addition; trim: boundary-trimmed copy of "
                                      "another case; cp, dtcp: LAMMPS constant pressure; gap: "
                                      "Apollonian bearing", kind=str, choices=PROTOCOLS,
                            case_level=True)
    trials: int = setting(1, "independent packings of the case (dt, cp, dtcp)", low=1,
                          high=MAX_TRIALS, case_level=True)
    pores: bool = setting(False, "run the pore analysis on the case", case_level=True)
    source: str | None = setting(None, "trim: the case whose packings are trimmed", kind=str,
                                 optional=True, case_level=True)

    def _check(self) -> None:
        if not re.fullmatch(ID_PATTERN, self.id):
            raise ConfigError(f"id = {self.id!r} must match {ID_PATTERN} (it names paths)")


#: the case keys each protocol takes, besides CaseSettings' and the structure keys
PROTOCOL_KEYS = {
    "dt": ("dt",) + tuple(DTSettings.keys(case_level=True)),
    "cp": ("dt", "cp") + tuple(DTSettings.keys(case_level=True)),
    "dtcp": ("dt", "cp") + tuple(DTSettings.keys(case_level=True)),
    "trim": ("bc",) + tuple(TrimSettings.keys(case_level=True)),
    "gap": ("bc", "gap") + tuple(GapSettings.keys(case_level=True)),
}
COMMON_KEYS = ("fit", "structure") + tuple(StructureSettings.keys(case_level=True))


@dataclass(frozen=True)
class Case:
    """One case of a scene with the settings of each of its stages (None: not its stage)."""

    keys: CaseSettings
    fit: FitSettings
    structure: StructureSettings
    dt: DTSettings | None = None
    cp: CPParams | None = None
    cp_runtime: int = CP_SCHEDULER["runtime"]
    cp_mem_mb: int = CP_SCHEDULER["mem_mb"]
    gap: GapSettings | None = None
    trim: TrimSettings | None = None

    @property
    def id(self) -> str:
        return self.keys.id

    @property
    def protocol(self) -> str:
        return self.keys.protocol

    def dt_for(self, trial) -> DTSettings:
        """The DT settings of one trial."""
        return dataclasses.replace(self.dt, trial=int(trial))


@dataclass(frozen=True)
class Scene:
    """A checked config: where its results go, its cases and the scene-wide settings."""

    results: str
    cases: dict
    pores: PoreSettings
    erosion: ErosionSettings
    report: ReportSettings

    def n_trials(self, case_id: str) -> int:
        case = self.cases[case_id]
        if case.protocol == "trim":
            return self.n_trials(case.keys.source)
        return 1 if case.protocol == "gap" else case.keys.trials

    def bc(self, case_id: str) -> str:
        """The boundary condition of a case's packings (gap and trim ones are zero BC)."""
        case = self.cases[case_id]
        return case.dt.bc if case.dt is not None else "zero"

    def pore_case_ids(self) -> list[str]:
        return [cid for cid, case in self.cases.items() if case.keys.pores]

    def packing_figure_cases(self) -> list[str]:
        return list(self.report.packing_figures or [next(iter(self.cases))])


def numbers_from_yaml(node, key=None):
    """PyYAML (YAML 1.1) reads 1e-6, without a dot, as a string: make such values numbers."""
    if isinstance(node, dict):
        return {k: numbers_from_yaml(v, k) for k, v in node.items()}
    if isinstance(node, list):
        return [numbers_from_yaml(v, key) for v in node]
    if isinstance(node, str) and key not in ("id", "source") and \
            re.fullmatch(r"[+-]?\d+[eE][+-]?\d+", node):
        return float(node)
    return node


def default_results(configfiles) -> str:
    """The results directory of a scene that names none: ``results`` for the repository's
    config.yaml, ``results-<stem>`` for files given with ``--configfile`` (so that a scene
    never writes into another's directory unless it names it)."""
    stems = [Path(p).stem for p in configfiles or ()]
    return "results-" + "-".join(stems) if stems else "results"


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
        return cls(**cls.from_config_values(values), **given).validated()
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None


def _read_case(raw, config: dict) -> Case:
    if not isinstance(raw, dict):
        raise ConfigError(f"config: a case must be a mapping, got {raw!r}")
    where = f"case {raw.get('id', '?')}"
    keys = _settings(CaseSettings, where, {}, raw)
    where = f"case {keys.id}"
    own = [k for k in CaseSettings.keys() if (k != "trials" or keys.protocol in DT_PROTOCOLS)
           and (k != "source" or keys.protocol == "trim")]
    _unknown(raw, own + list(COMMON_KEYS) + list(PROTOCOL_KEYS[keys.protocol]),
             f"{where} (protocol {keys.protocol})")
    fit_block = _block(raw, "fit", where)
    missing = sorted({"q", "r"} - set(fit_block))
    if missing:
        raise ConfigError(f"config: {where}: fit needs {missing} (fit ranges q in qR, r in r/R)")
    fit = _settings(FitSettings, where, fit_block)
    structure = _settings(StructureSettings, where,
                          {**_block(config, "structure", "structure"),
                           **_block(raw, "structure", where)}, raw)
    try:
        fit.check_grid(structure)
    except ConfigError as err:
        raise ConfigError(f"config: {where}: {err}") from None
    out = {"keys": keys, "fit": fit, "structure": structure}
    if keys.protocol in DT_PROTOCOLS:
        out["dt"] = _settings(DTSettings, where, _block(raw, "dt", where), raw)
    if keys.protocol in ("cp", "dtcp"):
        block = {**_block(config, "cp", "cp"), **_block(raw, "cp", where)}
        for key, default in CP_SCHEDULER.items():
            out[f"cp_{key}"] = int(block.pop(key, default))
        try:
            out["cp"] = CPParams.from_dict(block)
        except (ConfigError, TypeError) as err:
            raise ConfigError(f"config: {where}: {err}") from None
    if keys.protocol == "gap":
        out["gap"] = _settings(GapSettings, where, _block(raw, "gap", where), raw)
    if keys.protocol == "trim":
        if keys.source is None:
            raise ConfigError(f"config: {where}: protocol trim needs source (a case id)")
        out["trim"] = _settings(TrimSettings, where, {}, raw)
    return Case(**out)


def _check_protocol_rules(scene: Scene, raw_cases: dict) -> None:
    """Boundary conditions of the protocols, trim sources, and what a periodic grid allows."""
    for cid, case in scene.cases.items():
        where = f"config: case {cid}"
        bc = raw_cases[cid].get("bc")
        if case.protocol in ("cp", "dtcp") and bc != "periodic":
            raise ConfigError(f"{where}: bc = {bc!r}; protocol {case.protocol} runs in a periodic "
                              f"box, bc must be 'periodic'")
        if case.protocol in ("gap", "trim") and bc not in (None, "zero"):
            raise ConfigError(f"{where}: bc = {bc!r}; {case.protocol} packings are zero BC")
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
        if case.protocol == "dt" and case.dt.bc == "periodic":
            # the DT radii are known before packing (CP ones grow with the compression)
            d = case.dt
            R = power_law_disks(d.D, d.N, d.phi, m=d.m, ratio=d.ratio).R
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
        The parsed config (after :func:`numbers_from_yaml`).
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
    results = config.get("results", default_results)
    if not isinstance(results, str) or not results:
        raise ConfigError(f"config: results = {results!r} must be a directory name")
    raw = config.get("cases")
    if not isinstance(raw, list) or not raw:
        raise ConfigError("config: cases must be a non-empty list of cases")
    cases = {}
    for c in raw:
        case = _read_case(c, config)
        if case.id in cases:
            raise ConfigError(f"config: case {case.id}: case ids must be unique")
        cases[case.id] = case
    pores_block = _block(config, "pores", "pores")
    erosion = _settings(ErosionSettings, "pores", _block(pores_block, "erosion", "pores"))
    pores_block.pop("erosion", None)
    pores = _settings(PoreSettings, "top level", pores_block)
    report = _settings(ReportSettings, "top level", _block(config, "report", "report"))
    for cid in report.packing_figures or ():
        if cid not in cases:
            raise ConfigError(f"config: report.packing_figures: {cid!r} is not a case id")
    if "cp" in config:   # checked even where no case uses it: a typo must not wait
        try:
            CPParams.from_dict({k: v for k, v in _block(config, "cp", "cp").items()
                                if k not in CP_SCHEDULER})
        except (ConfigError, TypeError) as err:
            raise ConfigError(f"config: cp: {err}") from None
    scene = Scene(results=results, cases=cases, pores=pores, erosion=erosion, report=report)
    _check_protocol_rules(scene, {c["id"]: c for c in raw})
    return scene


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


def config_schema() -> dict:
    """The JSON schema of the workflow config, generated from the settings classes.

    workflow/schemas/config.schema.yaml is this, written by ``python -m fracpack.scene``;
    the schema repeats what :func:`read_scene` checks, for editors and for ``validate``.
    """
    cp = _object({**CPParams.schema_properties(),
                  "runtime": {"type": "integer", "minimum": 1, "default": CP_SCHEDULER["runtime"],
                              "description": "scheduler hint: minutes of one CP job"},
                  "mem_mb": {"type": "integer", "minimum": 1, "default": CP_SCHEDULER["mem_mb"],
                             "description": "scheduler hint: memory of one CP job (MB)"}},
                 description="fracpack.cp.CPParams and the scheduler hints; a case's cp block "
                             "overrides the top-level one")
    fit = _object(FitSettings.schema_properties(), required=["q", "r"],
                  description="fit ranges: q in units of 1/R (qR), r in units of R")
    case = _object(
        {**_case_level(CaseSettings, DTSettings, TrimSettings, GapSettings, StructureSettings),
         "fit": fit, "structure": {"$ref": "#/$defs/structure"},
         "dt": _object(_block_properties(DTSettings), description="options of the DT protocol"),
         "cp": {"$ref": "#/$defs/cp"},
         "gap": _object(_block_properties(GapSettings),
                        description="gap window (strip units) and truncation")},
        required=["id", "protocol", "fit"],
        allOf=[{"if": {"properties": {"protocol": {"enum": list(DT_PROTOCOLS)}}},
                "then": {"required": ["D", "N", "bc", "phi"],
                         "oneOf": [{"required": ["ratio"]}, {"required": ["m"]}]}},
               {"if": {"properties": {"protocol": {"enum": ["cp", "dtcp"]}}},
                "then": {"properties": {"bc": {"const": "periodic"}}}},
               {"if": {"properties": {"protocol": {"enum": ["gap", "trim"]}}},
                "then": {"properties": {"bc": {"const": "zero"}}}},
               {"if": {"properties": {"protocol": {"const": "trim"}}},
                "then": {"required": ["source"]}},
               {"if": {"properties": {"protocol": {"const": "gap"}}},
                "then": {"required": ["ratio"]}}])
    pores = _object({**PoreSettings.schema_properties(),
                     "erosion": _object(ErosionSettings.schema_properties(),
                                        description="the erosion picture")},
                    description="pore analysis of the cases with pores: true")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "description": "fracpack workflow configuration, generated from fracpack.settings "
                       "by `python -m fracpack.scene` (fracpack.scene.read_scene checks the "
                       "same and more, naming the case)",
        "type": "object", "additionalProperties": False, "required": ["cases"],
        "$defs": {"structure": _object(_block_properties(StructureSettings),
                                       description="grids (units of R) and methods of S(q) "
                                                   "and M(r); a case's block overrides the "
                                                   "top-level one"),
                  "cp": cp},
        "properties": {
            "results": {"type": "string",
                        "description": "directory of all outputs (default: results for "
                                       "config.yaml, results-<stem> for a --configfile)"},
            "cases": {"type": "array", "minItems": 1, "items": case},
            "structure": {"$ref": "#/$defs/structure"},
            "pores": pores,
            "cp": {"$ref": "#/$defs/cp"},
            "report": _object(ReportSettings.schema_properties(), description="figures"),
        },
    }


if __name__ == "__main__":
    import sys

    import yaml

    sys.stdout.write("# Generated by `python -m fracpack.scene` from fracpack.settings: do not "
                     "edit.\n" + yaml.safe_dump(config_schema(), sort_keys=False, width=100))
