"""Issue 27 (trust, second round: config, parse time, shell) and issue 26 (the config check
catches what a job would reject): each test reproduces a failure of main before the fix."""

import math

import pytest

from fracpack.cli import main
from fracpack.errors import ConfigError
from fracpack.scene import read_scene

FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
DT = {"id": "z", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero", "phi": 0.8,
      "fit": FIT}
CP = dict(DT, id="c", protocol="cp", bc="periodic", phi=0.66)
PACK_DT = ["pack", "dt", "--D", "1.5", "--N", "600", "--m", "1", "--bc", "zero", "--phi", "0.8",
           "--no-progress"]


def _refused(config, *words):
    with pytest.raises(ConfigError) as err:
        read_scene(config)
    for word in words:
        assert word in str(err.value)
    return str(err.value)


def _cli_refused(argv, capsys, *words):
    with pytest.raises(SystemExit) as err:
        main(argv)
    assert err.value.code == 2
    text = capsys.readouterr().err
    assert "Traceback" not in text
    for word in words:
        assert word in text
    return text


# ---- 27.13 / 26: integers written as floats; overflowing numbers


@pytest.mark.parametrize("key,value", [("N", 6e2), ("N", 600.0), ("seed", 3.0), ("trials", 2.0)])
def test_an_integral_float_is_passed_on_as_an_int(key, value):
    """The one rule: an integer field takes an integral float and passes it on as an int
    (main passed `--N 600.0` to every job, which refused it; trials 2.0 was a TypeError)."""
    case = read_scene({"cases": [dict(DT, **{key: value})]}).cases["z"]
    if key == "trials":
        assert type(case.keys.trials) is int and case.keys.trials == 2
        return
    assert type(getattr(case.dt, key)) is int and getattr(case.dt, key) == int(value)
    assert f"--{key} {int(value)} " in case.dt_argv(0) + " "      # what the job is given


def test_an_integral_float_in_a_cp_block_is_an_int():
    case = read_scene({"cases": [dict(CP, cp={"check_every": 1e3, "restart_every": 2e4})]}).cases["c"]
    assert type(case.cp.check_every) is int and "--check-every 1000 " in case.cp.to_argv() + " "


@pytest.mark.parametrize("key,value", [("N", 600.5), ("seed", 2.5), ("trials", 1.5)])
def test_a_fractional_value_of_an_integer_field_is_refused(key, value):
    _refused({"cases": [dict(DT, **{key: value})]}, key, "must be an integer")


def test_a_400_digit_seed_is_a_sentence_not_an_overflow():
    _refused({"cases": [dict(DT, seed=10 ** 400)]}, "seed", "outside the allowed range")


def test_a_small_D_is_a_sentence_not_an_overflow(capsys):
    """N0^(1/D) = 600^10000 overflowed (OverflowError at parse time and from `--D 1e-4`)."""
    _refused({"cases": [dict(DT, D=1e-4)]}, "D = 0.0001", "R/a", "raise D")
    _cli_refused(PACK_DT[:3] + ["1e-4"] + PACK_DT[4:] + ["--out", "x.h5"], capsys,
                 "D = 0.0001", "raise D")


@pytest.mark.parametrize("N", [10 ** 12, 10 ** 8])
def test_a_huge_periodic_N_is_refused_with_its_range(N):
    """N 1e12 periodic was a 7.28 TiB MemoryError at parse time, N 1e8 a 24 s dry run."""
    _refused({"cases": [dict(DT, bc="periodic", N=N)]}, f"N = {N}", "allowed range [1, ")


# ---- 27.11: phi steps


def test_a_tiny_phi_step_is_refused_with_its_range(capsys):
    """phi_step 1e-17 passed `-n` and the job's phi_steps never ended."""
    for step in (1e-17, 1e-7):
        _refused({"cases": [dict(DT, phi_policy="highest", dt={"phi_step": step})]},
                 f"dt.phi_step = {step}", "allowed range", "100000 steps")
    _cli_refused(PACK_DT + ["--phi-policy", "highest", "--phi-step", "1e-17", "--out", "x.h5"],
                 capsys, "phi_step = 1e-17", "allowed range")


def test_the_phi_step_bound_is_phi_over_the_step_count():
    ok = read_scene({"cases": [dict(DT, phi_policy="highest", dt={"phi_step": 0.8 / 100_000})]})
    assert math.isclose(ok.cases["z"].dt.phi_step, 8e-6)


# ---- 26: messages that say the fix


def test_an_N_that_does_not_fit_the_ratio_names_the_N_that_do():
    """R/a 10 at D 1.5 needs m = round(N / 10^1.5) = 19 for N near 601: 601 is no multiple."""
    case = {k: v for k, v in DT.items() if k != "m"}
    text = _refused({"cases": [dict(case, N=601, ratio=10.0)]}, "needs m = 19")
    # the N named must be multiples of 19 that the same ratio accepts
    named = [int(w) for w in text.split("give N = ")[1].split(" (")[0].split(" or ")]
    assert named and all(n % 19 == 0 for n in named)
    for n in named:
        read_scene({"cases": [dict(case, N=n, ratio=10.0)]})


def test_a_numeric_case_id_in_packing_figures_says_to_quote_it():
    text = _refused({"cases": [dict(DT, id="100")], "report": {"packing_figures": [100]}},
                    "report.packing_figures", "quoted")
    assert "'100'" in text
