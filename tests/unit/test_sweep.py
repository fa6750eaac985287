"""Sweep expansion (fracpack.sweep through fracpack.scene.read_scene): ids, values, N_min,
fit-range forms, refusals naming the sweep, the axis and the value."""

import math

import pytest
import yaml

from fracpack.errors import ConfigError
from fracpack.scene import read_scene
from fracpack.sweep import value_text

FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
BASE = {"protocol": "dt", "bc": "periodic", "phi": 0.8, "seed": 1, "N": 600, "m": 1,
        "D": 1.5, "fit": FIT}


def scene(*sweeps, cases=()):
    return read_scene({"cases": list(cases), "sweeps": list(sweeps),
                       "structure": {"qR_max": 1e5, "rR_min": 1e-6}})


def test_product_and_zip_expand_to_every_point_with_ids_from_the_template():
    base = {k: v for k, v in BASE.items() if k not in ("N", "m")}
    s = scene({"name": "s", "base": dict(base, N_min=2000),
               "product": {"ratio": [30, 100]}, "zip": {"D": [1.3, 1.5], "seed": [7, 8]}})
    sw = s.sweeps["s"]
    assert sw.axes == ("D", "seed", "ratio")
    assert [v for _, v in sw.points] == [(1.3, 7, 30), (1.3, 7, 100), (1.5, 8, 30),
                                         (1.5, 8, 100)]
    assert sw.case_ids == ["s-D1.3-s7-R30", "s-D1.3-s7-R100", "s-D1.5-s8-R30", "s-D1.5-s8-R100"]
    for cid, (D, seed, ratio) in sw.points:
        assert s.cases[cid].dt.D == D and s.cases[cid].dt.seed == seed
    assert s.listed == ()


def test_ids_are_stable_and_exact_for_close_floats():
    base = dict(BASE)
    phis = [0.8, 0.8 + 1e-12, 0.1 + 0.2, 0.3]
    sw = scene({"name": "p", "base": base, "product": {"phi": phis}}).sweeps["p"]
    assert len(set(sw.case_ids)) == 4            # 0.1 + 0.2 and 0.3 differ: so do their ids
    assert [float(cid.split("phi")[1]) for cid in sw.case_ids] == phis   # exact round trip
    again = scene({"name": "p", "base": base, "product": {"phi": phis}}).sweeps["p"]
    assert again.case_ids == sw.case_ids
    assert value_text(100.0) == value_text(100) == "100" and value_text(True) == "on"


def test_a_template_that_drops_an_axis_is_refused():
    with pytest.raises(ConfigError, match="sweep s: the id template 'x-{D}' gives the same id"):
        scene({"name": "s", "base": BASE, "id": "x-{D}",
               "product": {"D": [1.3, 1.5], "bc": ["zero", "periodic"]}})


@pytest.mark.parametrize("product, message", [
    ({"D": [1.5, 2.5]}, r"sweep s: point D = 2.5: .*D = 2.5 is outside the allowed range"),
    ({"bc": ["zero", "perodic"]}, r"sweep s: point bc = perodic: .*bc"),
    ({"dt.placement": ["uniform", "contakt"]}, r"sweep s: point placement = contakt|"
                                               r"sweep s: point dt.placement = contakt"),
    ({"trails": [1, 2]}, r"sweep s: point trails = 1: .*unknown keys \['trails'\]"),
    ({"D": []}, r"sweep s: product.D must be a non-empty list"),
    ({"D": [1.5, 1.5]}, r"sweep s: product.D lists a value twice"),
])
def test_bad_axis_values_are_refused_naming_sweep_axis_and_value(product, message):
    with pytest.raises(ConfigError, match=message):
        scene({"name": "s", "base": BASE, "product": product})


#: the (D, R/a) grid of configs/sweep-dt.yaml
SWEEP_DT = yaml.safe_load(open("configs/sweep-dt.yaml"))["sweeps"][0]


def test_n_min_picks_the_smallest_multiple_of_n0_for_every_point_of_the_dt_sweep():
    sw_raw = SWEEP_DT
    s = read_scene({"sweeps": [sw_raw]})
    sw = s.sweeps[sw_raw["name"]]
    n_min = sw_raw["base"]["N_min"]
    axes = sw.axes
    seen = set()
    for cid, values in sw.points:
        v = dict(zip(axes, values))
        n0 = round(v["ratio"] ** v["D"])      # independent: the definition N0 = round((R/a)^D)
        dt = s.cases[cid].dt
        assert dt.N % n0 == 0 and dt.N // n0 == dt.m
        assert dt.N >= n_min and (dt.m - 1) * n0 < n_min
        assert n0 <= sw_raw["max_N0"]
        seen.add((v["D"], v["ratio"]))
    for values, why in sw.skipped:
        v = dict(zip(axes, values))
        assert round(v["ratio"] ** v["D"]) > sw_raw["max_N0"] and "max_N0" in why
        seen.add((v["D"], v["ratio"]))
    assert len(seen) == len(sw_raw["product"]["D"]) * len(sw_raw["product"]["ratio"])


def test_fit_forms_resolve_to_the_definitions_and_lie_inside_the_grid():
    D, N0, m = 1.5, 1000, 2           # R/a = 100
    ratio = N0 ** (1 / D)
    case = dict(BASE, N=N0 * m, m=m, id="c")
    s = read_scene({"cases": [dict(case, fit={"q_a": [0.1, 1.0], "r_a": [2.0, 20.0]}),
                              dict(case, id="f", fit={"q_frac": [0.2, 0.8],
                                                      "r_frac": [0.25, 0.75]})],
                    "structure": {"qR_max": 3000.0}})
    a, f = s.cases["c"].fit, s.cases["f"].fit
    assert a.q == pytest.approx((0.1 * ratio, 1.0 * ratio), rel=1e-12)
    assert a.r == pytest.approx((2.0 / ratio, 20.0 / ratio), rel=1e-12)
    # q from 2pi/R to 2pi/a on a log scale; r from a to R
    lo, hi = math.log(2 * math.pi), math.log(2 * math.pi * ratio)
    assert f.q == pytest.approx(tuple(math.exp(lo + t * (hi - lo)) for t in (0.2, 0.8)))
    assert f.r == pytest.approx(tuple(math.exp(math.log(1 / ratio) * (1 - t))
                                      for t in (0.25, 0.75)))
    with pytest.raises(ConfigError, match=r"case g: fit.q = \[.*must lie inside the grid"):
        read_scene({"cases": [dict(case, id="g", fit={"q_a": [0.1, 100.0], "r": [0.1, 0.5]})]})
    with pytest.raises(ConfigError, match="case h: fit needs one of q, q_a, q_frac"):
        read_scene({"cases": [dict(case, id="h", fit={"q": [5, 9], "q_a": [1, 2],
                                                      "r": [0.1, 0.5]})]})


def test_a_point_equal_to_a_listed_case_is_that_case():
    hand = dict(BASE, id="hand", bc="zero")
    s = scene({"name": "s", "base": BASE, "product": {"bc": ["zero", "periodic"]}},
              cases=[hand])
    sw = s.sweeps["s"]
    assert sw.case_ids == ["hand", "s-periodic"]
    assert sorted(s.cases) == ["hand", "s-periodic"] and s.listed == ("hand",)
    # and two sweeps sharing a point compute it once
    s2 = scene({"name": "a", "base": BASE, "product": {"D": [1.4, 1.5]}},
               {"name": "b", "base": BASE, "product": {"D": [1.5, 1.6]}})
    assert s2.sweeps["b"].case_ids[0] == "a-D1.5" and len(s2.cases) == 3


def test_a_label_axis_names_points_without_becoming_a_case_key():
    """configs/protocol-matrix.yaml zips several of the study's cases under a label."""
    s = scene({"name": "m", "base": {k: v for k, v in BASE.items() if k != "D"},
               "id": "{label}-{dt.placement}",
               "zip": {"label": ["low", "high"], "D": [1.3, 1.7]},
               "product": {"dt.placement": ["uniform", "contact"]}})
    sw = s.sweeps["m"]
    assert sw.case_ids == ["low-uniform", "low-contact", "high-uniform", "high-contact"]
    assert [s.cases[c].dt.D for c in sw.case_ids] == [1.3, 1.3, 1.7, 1.7]
    assert [v[0] for _, v in sw.points] == ["low", "low", "high", "high"]
    matrix = read_scene(yaml.safe_load(open("configs/protocol-matrix.yaml")))
    assert "dt-1575-trim-dt-1575-contact" in matrix.sweeps["matrix-trim"].case_ids


def test_fewer_trials_caps_the_trials_of_points_above_n_and_refuses_a_bad_rule():
    base = {k: v for k, v in BASE.items() if k not in ("N", "m")}
    # N_min 200: R/a 10, 30, 100 give N0 = 32, 164, 1000 and N = 224, 328, 1000; the rule
    # is on N (N0 of R/a 30 is below N_above, its N above) and strict (224 is not above)
    raw = {"name": "s", "base": dict(base, N_min=200, trials=10),
           "product": {"ratio": [10, 30, 100]}, "fewer_trials": {"N_above": 224, "trials": 5}}
    s = scene(raw)
    got = {ratio: (s.cases[cid].dt.N, s.n_trials(cid)) for cid, (ratio,) in s.sweeps["s"].points}
    assert got == {10: (224, 10), 30: (328, 5), 100: (1000, 5)}
    # a point already at fewer trials keeps them
    s = scene(dict(raw, base=dict(raw["base"], trials=3)))
    assert {s.n_trials(cid) for cid in s.sweeps["s"].case_ids} == {3}
    for bad, message in [
            ({"fewer_trials": {"N_above": 2000}}, r"sweep s: fewer_trials.trials required"),
            ({"fewer_trials": [2000, 5]}, r"sweep s: fewer_trials = .* must be a mapping"),
            ({"fewer_trials": {"N_above": 2000, "trials": 0}},
             r"fewer_trials.trials = 0 is outside the allowed range \[1"),
            ({"fewer_trials": {"N_above": 1.5, "trials": 5}}, r"fewer_trials.N_above = 1.5 must"),
            ({"fewer_trials": {"N_above": 5, "trials": 5, "x": 1}}, r"unknown fewer_trials"),
            ({"max_N0": 0.5}, r"sweep s: max_N0 = 0.5 is outside the allowed range \[1.0"),
            ({"name": "s t"}, r"sweep s t: name = 's t' must match"),
            ({"product": {"ratio": [10], "trials": [5, 10]}}, r"sweep s: fewer_trials and a "
                                                               r"trials axis exclude each other")]:
        with pytest.raises(ConfigError, match=message):
            scene(dict(raw, **bad))
