"""The workflow end to end on a tiny scene, through the snakemake command line."""

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from fracpack.io.layouts import read_h5, read_packing

REPO = Path(__file__).resolve().parents[2]

FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
TINY = {
    "cases": [
        {"id": "tiny-zero", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero",
         "phi": 0.8, "trials": 2, "seed": 3, "fit": FIT, "pores": True},
        {"id": "tiny-periodic", "protocol": "dt", "D": 1.5, "N": 600, "m": 1,
         "bc": "periodic", "phi": 0.8, "trials": 1, "seed": 4, "fit": FIT},
        {"id": "tiny-zero-trim", "protocol": "trim", "source": "tiny-zero", "trim": 0.92,
         "fit": FIT},
    ],
    "structure": {"nq": 60, "nr": 60},
    "pores": {"pixels": 1024, "erosion": {"pixels": 1024, "size": 48}},
}


def snakemake(workdir, config, *extra, name="tiny"):
    """Run the workflow on ``config`` written to workdir/<name>.yaml (its scene: results-<name>)."""
    cfg = workdir / f"{name}.yaml"
    cfg.write_text(yaml.safe_dump(config))
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
         str(workdir), "--configfile", str(cfg), "--cores", "2", *extra],
        capture_output=True, text=True)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("scene")
    proc = snakemake(workdir, TINY)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return workdir


def test_tiny_scene_builds_every_packing(tiny_run, valid_packing):
    res = tiny_run / "results-tiny"   # a --configfile without results: results-<stem>
    for case, trials in (("tiny-zero", 2), ("tiny-periodic", 1), ("tiny-zero-trim", 2)):
        for k in range(trials):
            p = read_packing(res / f"{case}/trial-{k}/packing.h5")
            assert p.attrs["trial"] == k
            # trimmed disks may overhang the trimmed square; they still never overlap
            valid_packing(p.positions, p.radii, p.bc, walls="trim" not in case)
            assert (res / f"logs/{'trim' if 'trim' in case else 'dt'}/{case}/trial-{k}.log").exists()
    for table in ("exponents", "pores"):
        for ext in ("csv", "md", "tex"):
            assert (res / f"tables/{table}.{ext}").stat().st_size > 0
    for fig in ("structure-S", "structure-M", "pores-distributions", "erosion"):
        assert (res / f"figures/{fig}.png").stat().st_size > 0
    for log in ("pores_summary/tiny-zero", "pores_table/pores", "pores_figures/pores",
                "structure/tiny-zero/trial-0", "structure_case/tiny-zero", "report/exponents"):
        assert "wrote" in (res / f"logs/{log}.log").read_text()
    assert not (tiny_run / "logs").exists() and not (tiny_run / "results").exists()
    trimmed = read_packing(res / "tiny-zero-trim/trial-1/packing.h5")
    assert trimmed.attrs["trim"] == 0.92 and trimmed.N < 600
    # the kept square's phi beside the whole-disk sum, averaged over the case's trials
    squares = [read_packing(res / f"tiny-zero-trim/trial-{k}/packing.h5").attrs["phi_square"]
               for k in range(2)]
    assert trimmed.attrs["phi_square"] < trimmed.phi
    case_attrs = read_h5(res / "tiny-zero-trim/curves.h5")[1]
    assert case_attrs["phi_square"] == np.mean(squares)
    # trials of one case are independent streams
    a = read_packing(res / "tiny-zero/trial-0/packing.h5").positions
    b = read_packing(res / "tiny-zero/trial-1/packing.h5").positions
    assert not np.array_equal(a, b)


def test_report_holds_every_figure_and_table_with_captions(tiny_run):
    """`snakemake --report` after the run: each PNG and table CSV embedded, with its caption."""
    import base64

    res = tiny_run / "results-tiny"
    figures = sorted((res / "figures").glob("*.png"))
    names = {p.stem for p in figures}
    # every case has a packing picture; the structure and pore figures
    assert names == {"structure-S", "structure-M", "pores-distributions", "erosion",
                     "packing-tiny-zero", "packing-tiny-periodic", "packing-tiny-zero-trim"}
    proc = snakemake(tiny_run, TINY, "--report", "report.html")
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (tiny_run / "report.html").read_text()
    for path in figures + [res / "tables/exponents.csv", res / "tables/pores.csv"]:
        assert base64.b64encode(path.read_bytes()).decode() in html, path.name
    text = html.replace("\\n", " ")            # captions are JSON strings in the page
    for caption in ("fracpack: dense random packings", "Table I: alpha and D_f",
                    "Table II: the pore parameters", "Smoothed structure factor",
                    "Mass-radius relation M(r)", "the pore space (yellow)",
                    "the window of the distance map that holds the most pore disks",
                    "Left: the cumulative pore-size distribution"):
        assert caption in text, caption
    for case in ("tiny-zero", "tiny-periodic", "tiny-zero-trim"):
        assert f'"labels": {{"case": "{case}"}}' in text, case


def test_a_job_that_fails_writes_its_error_into_its_own_log(tmp_path):
    """A failure only a job can see (DT cannot reach phi 0.99 under phi_policy target)."""
    case = dict(TINY["cases"][1], id="too-dense", phi=0.99, dt={"max_failures": 50})
    proc = snakemake(tmp_path, {"cases": [case]}, name="fail")
    assert proc.returncode != 0
    log = (tmp_path / "results-fail/logs/dt/too-dense/trial-0.log").read_text()
    assert "phi = 0.9900" in log and "ERROR target not reachable" in log, log[-2000:]
    assert "Traceback" not in log
    assert not (tmp_path / "results-fail/too-dense/trial-0/packing.h5").exists()


def test_outputs_get_the_umask_permissions(tiny_run):
    mask = os.umask(0o022)
    os.umask(mask)
    res = tiny_run / "results-tiny"
    files = [p for p in res.rglob("*") if p.is_file() and "logs" not in p.parts]
    assert len(files) > 20
    modes = {oct(p.stat().st_mode & 0o777) for p in files}
    assert modes == {oct(0o666 & ~mask)}


def test_rerun_has_nothing_to_do(tiny_run):
    proc = snakemake(tiny_run, TINY, "-n")
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr


@pytest.mark.parametrize("config,message", [
    # a misspelt key was silently ignored (one trial ran); now the case and key are named
    ({"cases": [dict(TINY["cases"][0], trails=5)]},
     "case tiny-zero (protocol dt): unknown keys ['trails']"),
    # R/a 100 at D 1.5 and N 3001 needs m = 3, and 3001 is no multiple of 3: was a job failure
    ({"cases": [{k: v for k, v in dict(TINY["cases"][0], N=3001, ratio=100).items() if k != "m"}]},
     "case tiny-zero: ratio = 100.0 with N = 3001 and D = 1.5 needs m = 3"),
    ({"cases": [TINY["cases"][0]], "structure": {"eps": "1e-20"}}, "structure.eps = 1e-20"),
])
def test_bad_config_is_refused_in_a_dry_run(tmp_path, config, message):
    """The checks of fracpack.scene (tests/unit/test_scene.py) run at parse time."""
    proc = snakemake(tmp_path, config, "-n")
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr
    assert not (tmp_path / "results-tiny").exists()


def test_config_blocks_that_are_valid_parse(tmp_path):
    """A case's structure block overrides the top-level one; gap and trim sources are zero BC."""
    gap_case = {"id": "g", "protocol": "gap", "ratio": 20, "fit": FIT}
    config = {"cases": [dict(TINY["cases"][0], structure={"rR_max": 0.9},
                             dt={"phi_step": 0.002}, phi_policy="highest"),
                        gap_case, {"id": "g-trim", "protocol": "trim", "source": "g", "trim": 0.9,
                                   "fit": FIT}],
              "structure": {"rR_max": 1.0, "eps": "1e-6"},
              "pores": {"p_range": [1, "auto"]}}
    proc = snakemake(tmp_path, config, "-n", "-p")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    out = proc.stdout + proc.stderr
    assert "--phi-step 0.002" in out
    assert not (tmp_path / "results-tiny").exists()


def _digests(root):
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(root.rglob("*"))
            if p.is_file()}


OTHER = {"cases": [{"id": "other", "protocol": "dt", "D": 1.5, "N": 300, "m": 1, "bc": "zero",
                    "phi": 0.7, "fit": FIT}],
         "structure": {"nq": 30, "nr": 30}, "report": {"packing_figures": []}}


def test_two_scenes_in_one_directory_do_not_write_over_each_other(tiny_run):
    before = _digests(tiny_run / "results-tiny")
    # a config.yaml in the directory must not lend the scene its keys (pixels, grids)
    (tiny_run / "config.yaml").write_text(yaml.safe_dump(dict(TINY, structure={"nq": 77})))
    proc = snakemake(tiny_run, OTHER, name="other")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tiny_run / "results-other/tables/exponents.csv").is_file()
    assert read_h5(tiny_run / "results-other/other/curves.h5")[0]["q"].shape == (30,)
    assert _digests(tiny_run / "results-tiny") == before
    proc = snakemake(tiny_run, TINY, "-n")
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_missing_keys_take_the_documented_defaults(tmp_path):
    """Not config.yaml's: the scene given with --configfile is the whole config."""
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(dict(TINY, results="results")))
    one = dict(TINY["cases"][0], pores=False)
    proc = snakemake(tmp_path, {"cases": [one]}, "-n", "-p", name="alone")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "--nq 300 " in out and "--nq 60" not in out   # the default, not config.yaml's 60
    assert "results-alone/tiny-zero/trial-0/packing.h5" in out and " results/" not in out


def test_lint_is_clean():
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Lints for" not in proc.stdout + proc.stderr



