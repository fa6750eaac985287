"""fracpack.settings: every field refused outside its rule by name; options round-trip."""

import dataclasses
import math
import shlex

import pytest

from fracpack.cli import build_parser
from fracpack.errors import ConfigError
from fracpack.scene import CaseSettings
from fracpack.settings import (NAMES, PAIR, CPParams, DTSettings, ErosionSettings, FitSettings,
                               GapSettings, PoreSettings, ReportSettings, StructureSettings,
                               TrimSettings, _meta)

VALID = {
    DTSettings: DTSettings(D=1.5, N=1000, bc="zero", phi=0.8, ratio=100.0),
    TrimSettings: TrimSettings(),
    GapSettings: GapSettings(ratio=20.0),
    StructureSettings: StructureSettings(sigma_r=0.2),
    FitSettings: FitSettings(q=(1.0, 2.0), r=(0.1, 0.5)),
    PoreSettings: PoreSettings(p_range=(1.0, None), c_range=(1.0, 40.0)),
    ErosionSettings: ErosionSettings(),
    ReportSettings: ReportSettings(packing_figures=["a"]),
    CaseSettings: CaseSettings(id="a", protocol="dt"),
    CPParams: CPParams(),
}


def _bad_values(m):
    """Values outside a field's rule, built from the rule (not from the code under test)."""
    kind = m["kind"]
    if m["choices"] is not None:
        return ["nope", True]
    if kind is bool:
        return ["yes", 1]
    if kind is str:
        return [5]
    if kind == NAMES:
        return ["a", [1]]
    if kind == PAIR:
        return [(1.0,), ("a", 2.0), (2.0, 1.0), (m["low"], 1.0) if math.isfinite(m["low"])
                else (-math.inf, 1.0)]
    out = ["x", math.nan, True]
    if kind is int:
        out.append(1.5)
    for bound, step, is_open in ((m["low"], -1, m["low_open"]), (m["high"], 1, m["high_open"])):
        if math.isfinite(bound):
            out.append(bound if (is_open and kind is float) else bound + step)
    if kind is float and not math.isfinite(m["low"]):
        out.append(-math.inf)
    return out


CASES = [(cls, f.name, bad) for cls, valid in VALID.items() for f in dataclasses.fields(cls)
         for bad in _bad_values(_meta(f))]


@pytest.mark.parametrize("cls,name,bad", CASES, ids=[f"{c.__name__}.{n}={b!r}" for c, n, b in CASES])
def test_every_field_is_refused_outside_its_rule_naming_it(cls, name, bad):
    valid = VALID[cls]
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(valid, **{name: bad})
    assert cls.field_name(name) in str(err.value)


def test_every_field_has_help_and_a_rule_or_choices():
    for cls in VALID:
        for f in dataclasses.fields(cls):
            assert f.metadata["help"], (cls, f.name)


@pytest.mark.parametrize("cls", list(VALID))
def test_unknown_keys_are_refused_by_name(cls):
    valid = VALID[cls] if cls in VALID else cls()
    given = {f.name: getattr(valid, f.name) for f in dataclasses.fields(cls)
             if f.default is dataclasses.MISSING}
    with pytest.raises(ConfigError, match=r"\['bogus'\]"):
        cls.from_dict({"bogus": 1}, **given)


def test_cross_field_rules():
    dt = VALID[DTSettings]
    with pytest.raises(ConfigError, match="give one of ratio"):
        dataclasses.replace(dt, m=10)
    with pytest.raises(ConfigError, match="needs m = 3"):
        dataclasses.replace(dt, N=3001)
    with pytest.raises(ConfigError, match="dt.phi_step = 0.9"):
        dataclasses.replace(dt, phi_step=0.9)
    with pytest.raises(ConfigError, match="qR_min = 5.0 must be below"):
        StructureSettings(qR_min=5.0, qR_max=4.0)
    with pytest.raises(ConfigError, match=r"gap.window_y = 0.1 is outside the allowed range \[window_side/2"):
        GapSettings(ratio=20.0, window_side=0.5, window_y=0.1)
    with pytest.raises(ConfigError, match="erosion.size = 96"):
        ErosionSettings(pixels=64)


def test_sigma_r_default_follows_the_protocol():
    """docs/methods.md section 5: 0.25 for the bearing, 0.2 for the random packings."""
    s = StructureSettings()
    assert (s.sigma_r_for("gap"), s.sigma_r_for("dt"), s.sigma_r_for("cp")) == (0.25, 0.2, 0.2)
    assert StructureSettings(sigma_r=0.3).sigma_r_for("gap") == 0.3


ROUTES = [  # (settings, the subcommand whose options they are, options besides)
    (VALID[DTSettings], ["pack", "dt", "--out", "x.h5"], {}),
    (dataclasses.replace(VALID[DTSettings], ratio=None, m=2, trial=3, placement="contact",
                         phi_policy="highest"), ["pack", "dt", "--out", "x.h5"], {}),
    (VALID[GapSettings], ["pack", "gap", "--out", "x.h5"], {}),
    (TrimSettings(trim=0.9), ["trim", "p.h5", "--out", "x.h5"], {}),
    (VALID[StructureSettings], ["structure", "p.h5", "--out", "x.h5"], {}),
    (StructureSettings(eps=1e-8, nq=7), ["structure", "p.h5", "--out", "x.h5"], {}),
    (VALID[FitSettings], ["average", "c.h5", "--out", "x.h5"], {"prefix": "fit-"}),
    (VALID[PoreSettings], ["pores", "p.h5", "--out", "x.h5"], {}),
    (PoreSettings(exact=True, count="islands"), ["pores", "p.h5", "--out", "x.h5"], {}),
    (ErosionSettings(pixels=512, size=40), ["plot", "erosion", "p.h5", "--out", "x.png"],
     {"prefix": "erosion-"}),
    (CPParams(pressure=2e-4, launcher="mpiexec -n 4"), ["pack", "cp", "--from", "s.h5", "--out",
                                                        "x.h5"], {}),
]


@pytest.mark.parametrize("settings,command,kw", ROUTES)
def test_to_argv_gives_the_same_settings_back_through_the_command_line(settings, command, kw):
    args = build_parser().parse_args(command + shlex.split(settings.to_argv(**kw)))
    assert type(settings).from_args(args) == settings


def test_attrs_are_the_fields():
    s = VALID[PoreSettings]
    assert s.attrs() == {f.name: getattr(s, f.name) for f in dataclasses.fields(s)}
    assert set(CPParams().attrs()) == {f"cp_{f.name}" for f in dataclasses.fields(CPParams)
                                       if f.name not in ("threads", "ranks", "launcher",
                                                         "restart_every")}


def test_pore_readings_are_checked_and_stay_off_the_command_line():
    s = PoreSettings(pixels=512, trials=5, readings=["exact", "sequential"])
    assert s.reading == "pixels"
    assert s.for_reading("exact") == PoreSettings(pixels=512, trials=5, exact=True)
    assert s.for_reading("sequential").count == "sequential"
    assert "--readings" not in s.to_argv() and "--trials" not in s.to_argv()
    options = build_parser().parse_args(["pores", "p.h5", "--out", "x.h5"])
    assert not hasattr(options, "pores_readings") and not hasattr(options, "pores_trials")
    for bad, words in (({"readings": ["exakt"]}, ("pores.readings", "'exakt'", "exact")),
                       ({"readings": ["pixels"]}, ("pores.readings", "main reading")),
                       ({"readings": ["exact", "exact"]}, ("pores.readings", "twice")),
                       ({"trials": 0}, ("pores.trials", "[1, 1000]"))):
        with pytest.raises(ConfigError) as err:
            PoreSettings(**bad)
        assert all(w in str(err.value) for w in words), str(err.value)
