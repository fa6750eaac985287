"""fracpack.scene: every config mistake refused by name at parse time; the schema agrees."""

import copy
import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from fracpack.configfile import numbers_from_yaml
from fracpack.errors import ConfigError
from fracpack.scene import PROTOCOL_RULES, PROTOCOLS, config_schema, default_results, read_scene

REPO = Path(__file__).resolve().parents[2]
FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
DT = {"id": "z", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero", "phi": 0.8,
      "fit": FIT}
PERIODIC = dict(DT, id="p", bc="periodic")
CP = dict(DT, id="c", protocol="cp", bc="periodic", phi=0.66, N=1200, m=2)  # m = 2: scene._check_cp_reach
GAP = {"id": "g", "protocol": "gap", "ratio": 20, "fit": FIT}
TRIM = {"id": "t", "protocol": "trim", "source": "z", "fit": FIT}


def _refused(config, message):
    with pytest.raises(ConfigError) as err:
        read_scene(config)
    assert message in str(err.value)


@pytest.mark.parametrize("name", ["config.yaml"] + sorted(
    str(p.relative_to(REPO)) for p in (REPO / "configs").glob("*.yaml")))
def test_the_shipped_configs_read(name):
    config = numbers_from_yaml(yaml.safe_load((REPO / name).read_text()))
    scene = read_scene(config)
    assert scene.results == config.get("results", "results")
    jsonschema.validate(config, config_schema())


@pytest.mark.parametrize("D,N0", [(1.5, 600), (1.5, 2763), (1.3, 300), (1.8, 100), (1.7, 7287)])
def test_a_cp_disk_set_the_box_cannot_hold_is_refused_at_parse_time(D, N0):
    """The parse-time rule agrees with the CP start's own check (cp.checks.check_start, which
    measures the packing's phi) on both sides: the m it names is the first the start passes."""
    from fracpack.cp.checks import check_start
    from fracpack.disks import power_law_disks
    from fracpack.packing import Packing

    def start_refused(m):
        disks = power_law_disks(D, m * N0, 0.66, m=m)
        start = Packing(positions=np.zeros((m * N0, 2)), radii=disks.radii,
                        attrs={"bc": "periodic"})
        try:
            check_start(start)
        except ConfigError:
            return True
        return False

    case = dict(CP, D=D, N=N0, m=1)
    assert start_refused(1)                   # each of these sets fails the start with m = 1
    with pytest.raises(ConfigError) as err:
        read_scene({"cases": [case]})
    need = int(re.search(r"use m >= (\d+)", str(err.value)).group(1))
    assert "case c: N = " in str(err.value) and f"N_min: {need * N0}" in str(err.value)
    assert start_refused(need - 1) and not start_refused(need)
    read_scene({"cases": [dict(case, N=need * N0, m=need)]})


def test_a_pore_raster_the_pores_job_would_refuse_is_refused_at_parse_time():
    """The smallest DT disk below one pixel: the dry run says what the pores job would, with
    the same fix (PoreSettings.check_packing on the packing's own a)."""
    from fracpack.disks import power_law_disks
    from fracpack.settings import PoreSettings

    case = dict(DT, N=20000, m=1, phi=0.9, pores=True)
    a = power_law_disks(1.5, 20000, 0.9, m=1).radii.min()
    fine, coarse = int(np.ceil(1.0 / a)), int(np.ceil(1.0 / a)) - 1
    with pytest.raises(ConfigError) as job:
        PoreSettings(pixels=coarse).check_packing(a)
    with pytest.raises(ConfigError) as err:
        read_scene({"cases": [case], "pores": {"pixels": coarse}})
    assert str(err.value) == f"config: case z: {job.value}"
    assert f"pores.pixels must be at least {fine}" in str(err.value)
    read_scene({"cases": [case], "pores": {"pixels": fine}})
    read_scene({"cases": [dict(case, pores=False)], "pores": {"pixels": coarse}})
    # CP's box shrinks, so only a raster that even phi = 1 cannot resolve is refused
    cp = dict(CP, N=20000, m=10, pores=True)
    a_cp = power_law_disks(1.5, 20000, 0.66, m=10).radii.min()
    read_scene({"cases": [cp], "pores": {"pixels": int(np.ceil(1.0 / a_cp)) - 1}})
    _refused({"cases": [cp], "pores": {"pixels": int(np.floor(0.99 * np.sqrt(0.66) / a_cp))}},
             "(even at phi = 1, the most CP can reach)")


def test_a_valid_scene_takes_the_documented_defaults():
    scene = read_scene({"cases": [DT, TRIM, GAP]}, default_results="results-x")
    assert scene.results == "results-x"
    z = scene.cases["z"]
    assert (z.dt.placement, z.dt.seed, z.keys.trials, z.structure.nq) == ("uniform", 0, 1, 300)
    assert scene.cases["t"].trim.trim == 0.92
    assert scene.n_trials("t") == scene.n_trials("z") == 1
    assert scene.pores.pixels == 2048 and scene.erosion.pixels == 4096
    assert scene.packing_figure_cases() == ["z", "t", "g"]      # every case
    listed = read_scene({"cases": [DT, TRIM, GAP], "report": {"packing_figures": ["g"]}})
    assert listed.packing_figure_cases() == ["g"]
    assert read_scene({"cases": [DT], "report": {"packing_figures": []}}).packing_figure_cases() == []


def test_default_results_of_a_configfile_is_its_own():
    assert default_results([]) == "results"
    assert default_results(["configs/mine.yaml"]) == "results-mine"


@pytest.mark.parametrize("config,message", [
    ({"cases": [DT], "trails": 5}, "top level: unknown keys ['trails']"),
    ({"cases": [dict(DT, trails=5)]}, "case z (protocol dt): unknown keys ['trails']"),
    ({"cases": [dict(DT, phi_polcy="highest")]}, "case z (protocol dt): unknown keys ['phi_polcy']"),
    ({"cases": [dict(GAP, trials=3)]}, "case g (protocol gap): unknown keys ['trials']"),
    ({"cases": [dict(GAP, D=1.46)]}, "case g (protocol gap): unknown keys ['D']"),
    ({"cases": [dict(DT, source="z")]}, "case z (protocol dt): unknown keys ['source']"),
    ({"cases": [dict(DT, dt={"rebuild": 0.3})]}, "case z: dt: unknown keys ['rebuild']"),
    ({"cases": [dict(DT, dt={"phi": 0.3})]}, "case z: dt: unknown keys ['phi']"),
    ({"cases": [DT], "structure": {"qr_max": 310}}, "case z: structure: unknown keys ['qr_max']"),
    ({"cases": [DT], "structure": {"sigma_r": 0.3}}, "unknown keys ['sigma_r']"),
    ({"cases": [DT], "pores": {"pixel": 512}}, "top level: pores: unknown keys ['pixel']"),
    ({"cases": [DT], "pores": {"erosion": {"side": 5}}}, "pores: erosion: unknown keys ['side']"),
    ({"cases": [dict(GAP, gap={"window": 0.5})]}, "case g: gap: unknown keys ['window']"),
    ({"cases": [DT], "report": {"figures": ["z"]}}, "report: unknown keys ['figures']"),
    ({"cases": [dict(CP, cp={"press": 1e-4})]}, "case c: unknown cp parameters ['press']"),
    ({"cases": [DT], "cp": {"press": 1e-4}}, "config: cp: unknown cp parameters ['press']"),
])
def test_unknown_keys_are_refused_naming_key_and_case(config, message):
    _refused(config, message)


@pytest.mark.parametrize("config,message", [
    ({"cases": [dict(DT, D=2.5)]}, "case z: D = 2.5 is outside the allowed range (0.0, 2.0)"),
    ({"cases": [dict(DT, bc="walls")]}, "case z: bc = 'walls' is not allowed"),
    ({"cases": [dict(DT, protocol="rsa")]}, "case z: protocol = 'rsa' is not allowed"),
    ({"cases": [dict(DT, id="bad id")]}, "id = 'bad id' must match"),
    ({"cases": [dict(DT, trials=0)]}, "case z: trials = 0 is outside the allowed range [1"),
    ({"cases": [dict(DT, pores="yes")]}, "case z: pores = 'yes' must be true or false"),
    ({"cases": [dict(DT, fit={"q": [5.0, 30.0]})]}, "case z: fit needs one of r, r_a, r_frac"),
    ({"cases": [dict(DT, dt={"placement": "tangent"})]}, "case z: dt.placement = 'tangent'"),
    ({"cases": [dict(DT, phi_policy="best")]}, "case z: phi_policy = 'best' is not allowed"),
    ({"cases": [dict(DT, sigma_r=-0.1)]}, "case z: sigma_r = -0.1 is outside"),
    ({"cases": [dict(DT, ratio=100)]}, "case z: give one of ratio (R/a) or m, not both"),
    ({"cases": [{k: v for k, v in DT.items() if k != "phi"}]}, "case z: phi required"),
    ({"cases": [DT], "pores": {"neighbourhood": 6}}, "pores.neighbourhood = 6 is not allowed"),
    ({"cases": [DT], "pores": {"pixels": 4}}, "pores.pixels = 4 is outside the allowed range"),
    ({"cases": [DT], "pores": {"erosion": {"pixels": 64, "size": 96}}}, "erosion.size = 96"),
    ({"cases": [DT], "structure": {"eps": 1e-20}}, "case z: structure.eps = 1e-20"),
    ({"cases": [dict(CP, cp={"pressure": 1.0})]}, "case c: cp.pressure = 1.0"),
    ({"cases": [dict(CP, cp={"runtime": 0})]}, "case c: cp.runtime = 0 is outside the allowed range [1"),
    ({"cases": [DT], "cp": {"mem_mb": "lots"}}, "config: cp: cp.mem_mb = 'lots' must be an integer"),
    ({"cases": [dict(GAP, gap={"n1": 1, "n2": 1})]}, "case g:"),
    ({"cases": [dict(GAP, ratio=2e5)]}, "case g: ratio = 200000.0 is outside the allowed range"),
    ({"cases": [dict(TRIM, trim=1.5), DT]}, "case t: trim = 1.5 is outside"),
    ({"cases": [DT], "report": {"packing_figures": ["nope"]}}, "'nope' is not a case id"),
    ({"cases": [DT, DT]}, "case z: case ids must be unique"),
])
def test_values_out_of_range_are_refused_naming_the_field(config, message):
    _refused(config, message)


def test_n_not_a_multiple_of_the_m_of_the_ratio_is_refused():
    """R/a = 100 at D = 1.5 and N = 3001 needs m = round(3001 / 1000) = 3; 3001 = 3 * 1000 + 1."""
    case = {k: v for k, v in DT.items() if k != "m"}
    read_scene({"cases": [dict(case, N=3000, ratio=100)]})   # 3 * 1000: fine
    _refused({"cases": [dict(case, N=3001, ratio=100)]},
             "case z: ratio = 100.0 with N = 3001 and D = 1.5 needs m = 3")
    _refused({"cases": [dict(DT, N=601, m=2)]}, "case z: N = 601 must be a multiple of m = 2")


@pytest.mark.parametrize("config,message", [
    ({"cases": [dict(DT, fit={"q": [5.0, 30.0], "r": [0.05, 2.0]})]},
     "case z: fit.r = [0.05, 2.0] must lie inside the grid [rR_min, rR_max] = [0.0001, 1.0]"),
    ({"cases": [dict(DT, structure={"qR_max": 20.0})]},
     "case z: fit.q = [5.0, 30.0] must lie inside the grid"),
    ({"cases": [DT], "structure": {"qR_min": 10.0}}, "fit.q = [5.0, 30.0] must lie inside"),
    ({"cases": [dict(DT, fit={"q": [30.0, 5.0], "r": [0.05, 0.5]})]}, "case z: fit.q[1] = 5.0"),
])
def test_fit_ranges_must_lie_inside_the_grids(config, message):
    _refused(config, message)


def test_a_case_structure_block_overrides_the_top_level_one():
    scene = read_scene({"cases": [dict(DT, structure={"rR_max": 0.9})],
                        "structure": {"rR_max": 2.0, "nq": 50}})
    assert (scene.cases["z"].structure.rR_max, scene.cases["z"].structure.nq) == (0.9, 50)


@pytest.mark.parametrize("config,message", [
    ({"cases": [dict(CP, bc="zero")]}, "case c: bc = 'zero'; protocol cp makes periodic BC packings"),
    ({"cases": [dict(GAP, bc="periodic")]}, "case g: bc = 'periodic'; protocol gap makes zero BC packings"),
    ({"cases": [PERIODIC, dict(TRIM, source="p")]},
     "case t: trim applies to bc = zero only; source p has bc = periodic"),
    ({"cases": [dict(TRIM, source="nope")]}, "case t: source 'nope' is not a case id"),
    ({"cases": [dict(TRIM, id="a", source="b"), dict(TRIM, id="b", source="a")]},
     "trim sources form a cycle"),
    ({"cases": [{k: v for k, v in TRIM.items() if k != "source"}]}, "protocol trim needs source"),
    # R of this periodic disk set is 0.068 box: r/R up to 10 would cross half the box
    ({"cases": [dict(PERIODIC, structure={"rR_max": 10.0}, fit={"q": [5.0, 30.0], "r": [0.1, 1.0]})]},
     "case p: structure.rR_max = 10.0 gives r ="),
])
def test_protocol_and_boundary_rules(config, message):
    _refused(config, message)


@pytest.mark.parametrize("case", [
    dict(CP, bc="zero"), dict(GAP, bc="periodic"), dict(TRIM, bc="periodic"),
    {k: v for k, v in TRIM.items() if k != "source"}, {k: v for k, v in GAP.items() if k != "ratio"},
    {k: v for k, v in DT.items() if k != "phi"}, dict(DT, ratio=100), dict(DT, N_min=500),
    dict(GAP, trials=3), dict(DT, source="z"), dict(GAP, D=1.5), dict(TRIM, gap={}),
])
def test_the_schema_refuses_what_the_protocol_rules_refuse(case):
    """One rule table (fracpack.scene.PROTOCOL_RULES), two readers: read_scene and the schema."""
    config = {"cases": [DT, case] if case.get("id") == "t" else [case]}
    with pytest.raises(ConfigError):
        read_scene(config)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(config, config_schema())
    ok = {"cases": [DT, TRIM, GAP, CP, dict(DT, id="n", N_min=500, ratio=100, m=None)]}
    ok["cases"][-1].pop("m"), ok["cases"][-1].pop("N")
    read_scene(ok)
    jsonschema.validate(ok, config_schema())


def test_every_protocol_has_one_rule():
    assert tuple(PROTOCOL_RULES) == PROTOCOLS


def test_gap_and_trim_sources_count_as_zero_bc():
    read_scene({"cases": [GAP, dict(TRIM, source="g"), dict(TRIM, id="t2", source="t")]})


def test_yaml_exponent_strings_are_numbers():
    config = numbers_from_yaml(yaml.safe_load("structure: {eps: 1e-6}\ncases: [{id: 1e5}]"))
    assert config["structure"]["eps"] == 1e-6 and config["cases"][0]["id"] == "1e5"


def test_the_schema_file_is_the_generated_one():
    committed = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    assert committed == config_schema()


def test_the_schema_refuses_what_the_settings_refuse():
    """Independent of the generation: jsonschema itself must refuse the same bad values."""
    schema = config_schema()
    good = {"cases": [copy.deepcopy(DT)]}
    jsonschema.validate(good, schema)
    for bad in ({"D": 2.0}, {"N": 0}, {"trials": 0}, {"bc": "open"}, {"phi": 1.0},
                {"dt": {"max_failures": 0}}, {"structure": {"eps": 0.1}}, {"sigma_r": 0.0},
                {"trails": 5}):
        config = {"cases": [dict(copy.deepcopy(DT), **bad)]}
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(config, schema)
        with pytest.raises(ConfigError):
            read_scene(config)


def test_an_auto_upper_end_of_a_pore_range_is_none():
    scene = read_scene({"cases": [DT], "pores": {"p_range": [1, "auto"], "c_range": [2, None]}})
    assert (scene.pores.p_range, scene.pores.c_range) == ((1, None), (2, None))
    assert scene.pores.to_argv().endswith("--p-range 1 auto --c-range 2 auto")
