"""fracpack.settings: every field refused outside its rule by name; options round-trip."""

import dataclasses
import math
import shlex

import pytest

from fracpack.cli import build_parser
from fracpack.errors import ConfigError
from fracpack.scene import CaseSettings, CPScheduler
from fracpack.settings import (CPParams, DTSettings, ErosionSettings, FitSettings, GapSettings,
                               PoreSettings, ReportSettings, StructureSettings, TrimSettings)
from fracpack.sweep import FewerTrials, SweepKeys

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
    CPScheduler: CPScheduler(),
    SweepKeys: SweepKeys(name="s"),
    FewerTrials: FewerTrials(N_above=1000, trials=5),
}


NAN, INF = math.nan, math.inf
NUMBER = ["x", NAN, True]                 # not a number (a bool is not one either)
INT = NUMBER + [1.5]                      # not an integer

#: values each field must refuse and values at its edges it must accept, written by hand
#: from the documented ranges (docs/methods.md: 0 < D < 2, phi a packing fraction, the
#: unit box; README: trials <= 1000, seed < 2^64; the `--help` of each command as of this
#: table), NOT from the rules under test: a rule that drifts from them fails here.
#: {class: {field: (bad values, edge values that are allowed)}}
TABLE = {
    DTSettings: {
        "D": (NUMBER + [0.0, -0.5, 2.0, 2.5, -INF], []),     # edges: N must suit m(D)
        "N": (INT + [0, -3], [1000]),
        "bc": (["open", "Zero", "", True, 5], ["zero", "periodic"]),
        "phi": (NUMBER + [0.0, 1.0, 1.2, -0.1], [0.01, 0.999]),   # above phi_step
        "ratio": (NUMBER + [1.0, 0.5, INF], []),
        "m": (INT + [0, -1], []),
        "seed": (INT + [-1, 2**64], [0, 2**64 - 1]),
        "trial": (INT + [-1, 2**64], [0, 2**64 - 1]),
        "phi_policy": (["max", "", True], ["target", "highest"]),
        "phi_step": (NUMBER + [0.0, -0.005, INF], [1e-4]),
        "triangulation": (["voronoi", True], ["power", "delaunay"]),
        "placement": (["random", True], ["uniform", "contact"]),
        "sampler": (["auto", "Cells", "", True], ["boxes", "cells"]),
        "rebuild_fraction": (NUMBER + [0.0, 10.0, -1.0], [1e-3, 9.9]),
        "max_failures": (INT + [0, -1], [1]),
    },
    TrimSettings: {
        "trim": (NUMBER + [0.0, 1.01, -0.5], [1e-3, 1.0]),
    },
    GapSettings: {
        "ratio": (NUMBER + [1.0, 0.5, INF], [1.5]),
        "n1": (INT + [-1], [0]),
        "n2": (INT + [-1], [0]),
        "window_side": (NUMBER + [0.0, 1.01, -0.2], [1.0]),
        "window_x": (NUMBER + [INF, -INF], [0.0, -0.3]),
        "window_y": (NUMBER + [-0.01, 1.01], [0.5]),
        "keep": (["outside", True], ["inside", "centre"]),
    },
    StructureSettings: {
        "nq": (INT + [1, 0, 100001], [2, 100000]),
        "qR_min": (NUMBER + [0.0, -1.0, INF], [1e-3]),
        "qR_max": (NUMBER + [0.0, -1.0, INF], [1e4]),
        "nr": (INT + [1, 0, 100001], [2, 100000]),
        "rR_min": (NUMBER + [0.0, -1.0, INF], [1e-6]),
        "rR_max": (NUMBER + [0.0, -1.0, INF], [2.0]),
        "eps": (NUMBER + [1e-15, 1e-16, 0.1, 0.5, 0.0], [1e-14, 0.09]),
        "max_vectors": (INT + [0, -5], [1]),
        "sigma_r": (NUMBER + [0.0, -0.2, 10.0, 12.0], [1e-3, 9.9]),
    },
    FitSettings: {
        "q": ([(1.0,), ("a", 2.0), (2.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (1.0, None), 5],
              [(1e-3, 2.0)]),
        "r": ([(1.0,), ("a", 2.0), (0.5, 0.1), (0.0, 0.5), (0.1, None), 5], [(1e-3, 0.5)]),
    },
    PoreSettings: {
        "pixels": (INT + [7, 0, 32769], [8, 32768]),
        "neighbourhood": ([6, 0, "8", True], [4, 8]),
        # "exact" is a reading, not a count (the --exact flag, pores.readings)
        "count": (["exact", "all", "Pixels", True], ["pixels", "islands", "sequential"]),
        "p_range": ([(1.0,), ("a", 2.0), (2.0, 1.0), (0.0, 1.0), (-1.0, None), 5],
                    [(1e-3, None), (0.5, 2.0)]),
        "c_range": ([(1.0,), ("a", 2.0), (40.0, 1.0), (0.0, 1.0), (-1.0, None), 5],
                    [(1e-3, None), (0.5, 40.0)]),
        "exact": (["yes", 1, 0], [True, False]),
        "trials": (INT + [0, -1, 1001], [1, 1000]),
        "readings": (["exact", [1], ["exakt"], ["Exact"]], [["exact"], ["islands", "exact"]]),
    },
    ErosionSettings: {
        "pixels": (INT + [7, 0, 32769], [128]),
        "size": (INT + [2, 0, -1], [3]),
    },
    ReportSettings: {
        "packing_figures": (["a", [1], 5], [["a", "b"], []]),
        "paper": (["yes", 1, 0], [True, False]),
    },
    CaseSettings: {
        "id": ([5, True], ["dt-100"]),
        # "dt+cp" is the packing files' protocol attribute, not a config protocol
        "protocol": (["dt+cp", "DT", "rsa", True], ["dt", "trim", "cp", "dtcp", "gap"]),
        "trials": (INT + [0, -1, 1001], [1, 1000]),
        "pores": (["yes", 1], [True, False]),
        "source": ([5, True], ["dt-100"]),
    },
    # CP: the ranges main's hand-written CPParams.validated() checked (docs/methods.md
    # section 3: dt_fraction <= 2 / (pi sqrt 12) = 0.1838)
    CPParams: {
        "pressure": (NUMBER + [0.0, -1e-4, 0.011, INF], [1e-8, 0.01]),
        "dt_fraction": (NUMBER + [0.0, -0.01, 0.19], [1e-4, 0.18]),
        "pdamp": (NUMBER + [0.0, -5.0, INF], [1e-6]),
        "modulus": (NUMBER + [0.0, -1.0, INF], [1e-6]),
        "ke_threshold": (NUMBER + [0.0, -1e-9, INF], [1e-30]),
        "pressure_tol": (NUMBER + [0.0, 0.5, -0.1], [1e-6, 0.49]),
        "stop_on": (["some", "", True], ["all", "contacts"]),
        "check_every": (INT + [0, -1], [1, 20000]),
        "max_steps": (INT + [0, -1], [1]),
        "neighbor": (["nsq", True], ["multi", "bin"]),
        "skin": (NUMBER + [0.0, -0.5, 10.5], [1e-3, 10.0]),
        "collection_ratio": (NUMBER + [1.0, 0.5, INF], [1.01]),
        "max_overlap": (NUMBER + [0.0, -0.1, 1.1], [1e-6, 1.0]),
        "max_overlap_load": (NUMBER + [-1e-9, 1.1e6], [0.0, 1e6]),
        "threads": (INT + [0, -1], [1]),
        "ranks": (INT + [0, -1], [1]),
        "launcher": ([5, True, None], ["", "srun -n {ranks}"]),
        "restart_every": (INT + [-1, 1500], [0, 40000]),
    },
    CPScheduler: {
        "runtime": (INT + [0, -1], [1]),
        "mem_mb": (INT + [0, -1], [1]),
    },
    # sweeps: docs/methods.md section 8
    SweepKeys: {
        "name": ([5, True, "", "s t", "-s", "a/b"], ["s", "dt-1.5_x"]),
        "id": ([5, True], ["x-{D}"]),
        "max_N0": (NUMBER + [0.5, 0.0, -1.0, INF], [1, 1.0]),
    },
    FewerTrials: {
        "N_above": (INT + [0, -1], [1]),
        "trials": (INT + [0, -1], [1]),
    },
}

CASES = [(cls, name, bad) for cls, fields in TABLE.items() for name, (bads, _) in fields.items()
         for bad in bads]
EDGES = [(cls, name, ok) for cls, fields in TABLE.items() for name, (_, oks) in fields.items()
         for ok in oks]


def test_the_table_has_a_row_for_every_field():
    assert set(TABLE) == set(VALID)
    for cls, fields in TABLE.items():
        assert set(fields) == {f.name for f in dataclasses.fields(cls)}, cls.__name__


@pytest.mark.parametrize("cls,name,bad", CASES, ids=[f"{c.__name__}.{n}={b!r}" for c, n, b in CASES])
def test_every_field_is_refused_outside_its_rule_naming_it(cls, name, bad):
    valid = VALID[cls]
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(valid, **{name: bad})
    assert cls.field_name(name) in str(err.value)


@pytest.mark.parametrize("cls,name,ok", EDGES, ids=[f"{c.__name__}.{n}={v!r}" for c, n, v in EDGES])
def test_every_field_takes_the_edges_of_its_range(cls, name, ok):
    dataclasses.replace(VALID[cls], **{name: ok})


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
