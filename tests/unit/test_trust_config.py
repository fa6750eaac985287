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
CP = dict(DT, id="c", protocol="cp", bc="periodic", phi=0.66, N=1200, m=2)  # m = 2: scene._check_cp_reach
PACK_DT = ["pack", "dt", "--D", "1.5", "--N", "600", "--m", "1", "--bc", "zero", "--phi", "0.8",
           "--no-progress"]


def _pack_dt(N, D="1.5"):
    """`fracpack pack dt` of N disks (m = 1) at exponent D."""
    return ["pack", "dt", "--D", D, "--N", str(N), *PACK_DT[6:]]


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


def test_the_command_line_takes_integers_by_the_same_rule(tmp_path, capsys):
    """`--N 6e2` is 600 as `N: 6e2` is (argparse refused it); 600.5 is refused naming N;
    a 20-digit seed stays exact (no float on the way)."""
    from fracpack.io.layouts import read_packing

    out = tmp_path / "p.h5"
    assert main(_pack_dt("6e2") + ["--seed", "18446744073709551615", "--out", str(out),
                                   "--no-gsd"]) == 0
    attrs = read_packing(out).attrs
    assert int(attrs["N"]) == 600 and int(attrs["seed"]) == 2 ** 64 - 1
    _cli_refused(_pack_dt("600.5") + ["--out", str(out)], capsys, "N = 600.5 must be an integer")


@pytest.mark.parametrize("key,value", [("N", 600.5), ("seed", 2.5), ("trials", 1.5)])
def test_a_fractional_value_of_an_integer_field_is_refused(key, value):
    _refused({"cases": [dict(DT, **{key: value})]}, key, "must be an integer")


def test_a_400_digit_seed_is_a_sentence_not_an_overflow():
    _refused({"cases": [dict(DT, seed=10 ** 400)]}, "seed", "outside the allowed range")


def test_a_small_D_is_a_sentence_not_an_overflow(capsys):
    """N0^(1/D) = 600^10000 overflowed (OverflowError at parse time and from `--D 1e-4`)."""
    _refused({"cases": [dict(DT, D=1e-4)]}, "D = 0.0001", "R/a", "raise D")
    _cli_refused(_pack_dt(600, D="1e-4") + ["--out", "x.h5"], capsys,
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


def test_an_id_that_reads_as_a_number_stays_a_name_in_packing_figures():
    import yaml

    from fracpack.configfile import numbers_from_yaml

    text = "cases: [{id: 1e3}]\nreport: {packing_figures: [1e3]}\n"
    assert numbers_from_yaml(yaml.safe_load(text))["report"]["packing_figures"] == ["1e3"]


def test_a_numeric_case_id_in_packing_figures_says_to_quote_it():
    text = _refused({"cases": [dict(DT, id="100")], "report": {"packing_figures": [100]}},
                    "report.packing_figures", "quoted")
    assert "'100'" in text


# ---- 27.1, 27.15, 26: results: and ids that a path should not hold


@pytest.mark.parametrize("results,bad", [("/tmp/out space/r", "' '"), ("res{case}", "'{}'"),
                                         ("r;rm -rf x", "' ;'"), ("r$(id)", "'$()'"),
                                         ("a`b`", "'`'"), ("r>x", "'>'")])
def test_results_with_shell_or_pattern_characters_is_refused(results, bad):
    """`results: /x/out space/r` passed -n and the job's `> {log}` truncated /x/out."""
    _refused({"results": results, "cases": [DT]}, "config: results = ", f"holds {bad}",
             "letters, digits")


def test_results_that_is_or_lies_under_a_file_is_refused(tmp_path):
    """An existing file as results: was a NotADirectoryError traceback from Snakemake."""
    (tmp_path / "f").write_text("a user's file")
    for results in (tmp_path / "f", tmp_path / "f" / "r"):
        _refused({"results": str(results), "cases": [DT]}, "an existing file, not a directory")
    assert (tmp_path / "f").read_text() == "a user's file"


def test_over_long_ids_and_results_names_are_refused():
    """A 300-character id was `File name too long` at run time."""
    _refused({"cases": [dict(DT, id="a" * 300)]}, "id = ", "must match")
    read_scene({"cases": [dict(DT, id="a" * 100)]})
    _refused({"results": "r/" + "x" * 300, "cases": [DT]}, "too long", "255")


# ---- 27.9: sweeps counted before they are expanded


def _sweep(**axes):
    base = {"protocol": "dt", "D": 1.5, "bc": "zero", "phi": 0.8, "m": 1, "fit": FIT}
    return {"sweeps": [{"name": "big", "base": base, "product": axes}]}


def test_a_sweep_over_too_many_points_is_refused_naming_it_and_the_count():
    """1e4 points did not finish `snakemake -n` in 400 s; 1e9 was a MemoryError at 7.6 GB.
    Here 10^9 points: refused without expanding (expanding would not end in a test)."""
    axes = {"N": list(range(100, 1100, 100)), "seed": list(range(10)), "phi": [0.1 * k for k in
            range(1, 11)], **{f"dt.{k}": list(range(1, 11)) for k in ("max_failures",)},
            "trials": list(range(1, 11)), "sigma_r": [0.1 * k for k in range(1, 11)],
            "structure.nq": list(range(10, 110, 10)), "structure.nr": list(range(10, 110, 10)),
            "structure.max_vectors": list(range(1, 11))}
    text = _refused(_sweep(**axes), "sweep big", "1000000000 points", "more than the 1000")
    assert "N 10" in text


def test_a_sweep_at_the_bound_expands():
    scene = read_scene(_sweep(N=list(range(100, 1100, 100)), seed=list(range(100))))
    assert len(scene.sweeps["big"].points) == 1000


# ---- 26: a typo in a sweep axis, a sweep without N


def test_a_misspelt_sweep_axis_is_an_unknown_key():
    """`ratoi` with N_min in the base was reported as "N_min needs ratio"."""
    base = {"protocol": "dt", "D": 1.4, "N_min": 50, "bc": "zero", "phi": 0.8,
            "fit": {"q_frac": [0.2, 0.6], "r_frac": [0.2, 0.6]}}
    text = _refused({"sweeps": [{"name": "dt", "base": base, "product": {"ratoi": [50]}}]},
                    "unknown keys ['ratoi']")
    assert "N_min" not in text.split("allowed")[0]


def test_a_sweep_without_N_is_told_about_N():
    """Was refused with a message about fit.q_frac."""
    base = {"protocol": "dt", "D": 1.4, "ratio": 10, "bc": "zero", "phi": 0.8,
            "fit": {"q_frac": [0.2, 0.6], "r_frac": [0.2, 0.6]}}
    text = _refused({"sweeps": [{"name": "s", "base": base, "product": {"D": [1.2, 1.4]}}]},
                    "disk count is missing", "give N with ratio or m, or N_min with ratio")
    assert "q_frac" not in text


# ---- 27.10: the config files read strictly


def test_a_key_given_twice_is_refused_naming_both_lines(tmp_path):
    from fracpack.configfile import check_config_file

    path = tmp_path / "c.yaml"
    path.write_text("cases:\n  - {id: z, phi: 0.8, phi: 0.7}\n")
    with pytest.raises(ConfigError, match=r"key 'phi' is given twice \(lines 2 and 2\)"):
        check_config_file(path)
    path.write_text("cases: []\nresults: r\ncases: []\n")
    with pytest.raises(ConfigError, match=r"key 'cases' is given twice \(lines 1 and 3\)"):
        check_config_file(path)
    path.write_text("base: &b {x: 1, y: 2}\nother: {<<: *b, x: 3}\n")   # a merge overrides
    assert check_config_file(path) == {"base": {"x": 1, "y": 2}, "other": {"x": 3, "y": 2}}


def _alias_bomb(depth: int) -> str:
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, depth)]
    return "\n".join(lines) + f"\ncases: [*a{depth - 1}]\n"


def test_an_alias_bomb_is_refused_before_it_is_expanded(tmp_path):
    """10^9 values: fracpack's own number parsing expanded it before read_scene refused it."""
    import yaml

    from fracpack.configfile import check_config_file, numbers_from_yaml

    path = tmp_path / "bomb.yaml"
    path.write_text(_alias_bomb(9))
    with pytest.raises(ConfigError, match="expands to more than 100000 values"):
        check_config_file(path)
    with pytest.raises(ConfigError, match="more than 100000 values"):
        numbers_from_yaml(yaml.safe_load(path.read_text()))     # what Snakemake loaded
    path.write_text(_alias_bomb(3))                             # 1000 values: not a bomb
    assert len(check_config_file(path)["cases"][0][0]) == 10


def test_the_shipped_configs_read_strictly_as_they_read_loosely():
    import glob

    import yaml

    from fracpack.configfile import check_config_file

    for path in ["config.yaml", *glob.glob("configs/*.yaml")]:
        assert check_config_file(path) == yaml.safe_load(open(path)), path


# ---- 26: a results directory belongs to one scene


def test_another_scenes_results_directory_is_refused(tmp_path, monkeypatch):
    from fracpack.configfile import check_results_owner, claim_results

    monkeypatch.chdir(tmp_path)
    (tmp_path / "config.yaml").write_text("{}")
    mine, other = tmp_path / "mine.yaml", tmp_path / "other.yaml"
    with pytest.raises(ConfigError, match="is the default scene's directory"):
        check_results_owner("results", [mine])
    check_results_owner("results", ["config.yaml"])           # the default scene's own
    claim_results("shared", [other])
    check_results_owner("shared", [other])                     # a rerun of that scene
    with pytest.raises(ConfigError, match="results directory of the scene of .*other.yaml"):
        check_results_owner("shared", [mine])


# ---- 27.1: every path a rule gives a shell is quoted


def test_every_path_in_a_rule_shell_command_is_quoted():
    """No rule quoted {input}, {output}, {log}: a space or a shell metacharacter in a path
    was executed. Option strings ({params.options}, built by to_argv/shlex) are quoted
    where they are made."""
    import re
    from pathlib import Path

    repo = Path(__file__).resolve().parents[2]
    placeholders = []
    for path in [repo / "Snakefile", *sorted((repo / "workflow/rules").glob("*.smk"))]:
        text = path.read_text()
        for block in re.findall(r"shell:\n((?:\s+(?:f?\"[^\n]*\"|'[^\n]*')\n)+)", text):
            placeholders += [(path.name, p) for p in re.findall(r"\{([^{}]+)\}", block)]
    assert len(placeholders) > 50
    bare = [(name, p) for name, p in placeholders if not p.endswith(":q")
            and p not in ("threads", "params.options", "params.pores")]
    assert bare == []


# ---- 27.15: sentences instead of tracebacks


def test_plot_sweep_of_a_bad_csv_is_a_sentence(tmp_path, capsys):
    """A CSV without the sweep columns was a KeyError traceback; random bytes a
    UnicodeDecodeError."""
    for name, data in (("cols.csv", b"a,b\n1,2\n"), ("bytes.csv", b"garbage\x00\xff\xfe\n")):
        path = tmp_path / name
        path.write_bytes(data)
        text = _cli_refused(["plot", "sweep", str(path), "--x", "ratio", "--out",
                             str(tmp_path / "s.png")], capsys, str(path), "sweep table CSV")
        assert "no column" in text or "readable" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bytes.csv", "cols.csv"]


@pytest.fixture(scope="module")
def small_packing(tmp_path_factory):
    out = tmp_path_factory.mktemp("packing") / "p.h5"
    assert main(_pack_dt(300) + ["--out", str(out), "--no-gsd"]) == 0
    return out


@pytest.mark.parametrize("window", [["nan", "0", "0.5"], ["0", "inf", "0.5"], ["-5", "0", "0.3"],
                                    ["0", "0", "nan"]])
def test_plot_packing_with_a_window_outside_the_box_is_a_sentence(small_packing, tmp_path,
                                                                  capsys, window):
    """--window nan 0 0.5 was `ValueError: Axis limits cannot be NaN or Inf`."""
    _cli_refused(["plot", "packing", str(small_packing), "--window", *window, "--out",
                  str(tmp_path / "w.png")], capsys, "window", "allowed range")
    assert not (tmp_path / "w.png").exists()


@pytest.mark.parametrize("value", ["0", "abc", "-1"])
def test_a_bad_numba_thread_count_is_a_sentence(value):
    """NUMBA_NUM_THREADS=0 was numba's ValueError traceback on `fracpack --help`."""
    import os
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "fracpack.cli", "--help"], capture_output=True,
                          text=True, env=dict(os.environ, NUMBA_NUM_THREADS=value))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert f"NUMBA_NUM_THREADS = '{value}'" in proc.stderr and "unset it" in proc.stderr


FILE_SIZE_LIMIT = """
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)      # a write past the limit fails with EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
from fracpack.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_write_that_the_disk_refuses_is_a_sentence_and_leaves_nothing(tmp_path):
    """A full disk was a traceback (and a crash at exit): here the OS refuses the write by a
    file-size limit (RLIMIT_FSIZE, EFBIG: no root or tmpfs needed), as a full disk
    refuses it with ENOSPC."""
    import subprocess
    import sys

    out = tmp_path / "p.h5"
    proc = subprocess.run([sys.executable, "-c", FILE_SIZE_LIMIT, *_pack_dt(3000), "--out",
                           str(out)], capture_output=True, text=True)
    assert proc.returncode == 1, proc.stderr[-2000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"fracpack: error: cannot write {out}") and "File too large" in last
    assert sorted(p.name for p in tmp_path.iterdir()) == []       # no output, no temporary


def test_a_log_that_cannot_be_written_fails_the_command(tmp_path, monkeypatch, capsys):
    """`--log` on a full disk returned 0 with an empty log. /dev/full refuses every write
    with ENOSPC; the log file's stream is pointed at it once it is open."""
    import logging

    from fracpack import cli

    real, full = cli.setup_logging, []

    def full_disk_log(logfile, verbose):
        real(logfile, verbose)
        full.append(next(h for h in logging.getLogger().handlers if hasattr(h, "baseFilename")))
        full[0].stream = open("/dev/full", "w")

    monkeypatch.setattr(cli, "setup_logging", full_disk_log)
    try:
        with pytest.raises(SystemExit) as err:
            main(PACK_DT + ["--out", str(tmp_path / "p.h5"), "--no-gsd", "--log",
                            str(tmp_path / "p.log")])
    finally:        # the next command's logging closes this handler: let it
        full[0].stream = open(tmp_path / "closed.log", "w")
    assert err.value.code == 1
    text = capsys.readouterr().err
    assert f"the log {tmp_path / 'p.log'} could not be written" in text
    assert "No space left on device" in text


# ---- 27.16: inconsistent inputs


@pytest.fixture(scope="module")
def two_cases(tmp_path_factory):
    """A zero-BC and a periodic DT trial (N 300), each with its pores and curves."""
    d = tmp_path_factory.mktemp("cases")
    out = {}
    for bc, seed in (("zero", "1"), ("periodic", "2")):
        p = d / f"{bc}.h5"
        argv = _pack_dt(300) + ["--seed", seed, "--out", str(p), "--no-gsd"]
        argv[argv.index("--bc") + 1] = bc
        assert main(argv) == 0
        assert main(["pores", str(p), "--pixels", "512", "--out", str(d / f"{bc}-pores.h5"),
                     "--no-progress"]) == 0
        assert main(["structure", str(p), "--nq", "20", "--nr", "20", "--rR-max", "0.4",
                     "--out", str(d / f"{bc}-curves.h5"), "--no-progress"]) == 0
        out[bc] = p
    return d


def test_pores_summary_of_another_packings_pores_is_refused(two_cases, capsys):
    """Pores of one packing with --packings of another were summarised silently."""
    d = two_cases
    _cli_refused(["pores-summary", str(d / "zero-pores.h5"), "--packings", str(d / "periodic.h5"),
                  "--out", str(d / "s.h5")], capsys, "is not of packing", "its bc = 'zero'")
    assert not (d / "s.h5").exists()
    assert main(["pores-summary", str(d / "zero-pores.h5"), "--packings", str(d / "zero.h5"),
                 "--out", str(d / "s.h5")]) == 0


def test_average_of_a_periodic_and_a_zero_bc_trial_is_refused(two_cases, capsys):
    d = two_cases
    _cli_refused(["average", str(d / "zero-curves.h5"), str(d / "periodic-curves.h5"), "--out",
                  str(d / "avg.h5")], capsys, "different cases", "bc = zero and periodic")
    assert not (d / "avg.h5").exists()


def test_pores_table_with_an_alpha_csv_lacking_the_columns_is_refused(two_cases, capsys):
    """An --alpha CSV without case/alpha columns gave Table II without alpha, silently."""
    d = two_cases
    assert main(["pores-summary", str(d / "zero-pores.h5"), "--packings", str(d / "zero.h5"),
                 "--out", str(d / "sz.h5")]) == 0
    (d / "t1.csv").write_text("name,exponent\nzero,1.2\n")
    _cli_refused(["pores-table", str(d / "sz.h5"), "--alpha", str(d / "t1.csv"), "--out",
                  str(d / "t2")], capsys, "Table I CSV", "no column alpha")
    assert not (d / "t2.csv").exists()


def test_a_zero_bc_dt_disk_through_the_wall_is_refused(two_cases, tmp_path, capsys):
    """Only centres were checked: a DT disk half outside the box was accepted."""
    import numpy as np

    from fracpack.io.layouts import read_packing, write_packing
    from fracpack.packing import Packing

    attrs = dict(read_packing(two_cases / "zero.h5").attrs, N=2)
    # disk 1 (radius 0.05) centred 0.02 from the wall x = 0: it crosses it by 0.03
    p = Packing(positions=np.array([[0.5, 0.5], [0.02, 0.2]]), radii=np.array([0.1, 0.05]),
                attrs=attrs)
    bad = tmp_path / "bad.h5"
    with pytest.raises(ConfigError, match="disk 1 .* crosses a wall by 0.03 box"):
        write_packing(bad, p)                     # the writer checks, and refuses
    # the same disks as a trimmed packing overhang by design: accepted
    p.attrs.update(trim=0.92, phi_square=0.03)
    write_packing(bad, p)
    assert read_packing(bad).N == 2


# ---- 26: messages that say the fix (the job's)


def test_table_of_an_average_without_fit_ranges_names_the_options(two_cases, capsys):
    """`fracpack average` without --fit-q/--fit-r succeeded and `table` then only said the
    attribute was missing."""
    d = two_cases
    (d / "c").mkdir(exist_ok=True)
    assert main(["average", str(d / "zero-curves.h5"), "--out", str(d / "c/curves.h5")]) == 0
    assert "give --fit-q LO HI and --fit-r LO HI" in capsys.readouterr().err
    _cli_refused(["table", str(d / "c/curves.h5"), "--out", str(d / "t1")], capsys,
                 "attribute fit_q is missing", "--fit-q LO HI and --fit-r LO HI")


def test_an_unreachable_phi_names_phi_policy_highest(tmp_path):
    import subprocess
    import sys

    argv = _pack_dt(1000) + ["--max-failures", "2000", "--out", str(tmp_path / "p.h5")]
    argv[argv.index("--phi") + 1] = "0.97"
    proc = subprocess.run([sys.executable, "-m", "fracpack.cli", *argv], capture_output=True,
                          text=True)
    assert proc.returncode == 1
    assert "not reachable" in proc.stderr and "--phi-policy highest" in proc.stderr
    assert "phi_policy: highest" in proc.stderr
