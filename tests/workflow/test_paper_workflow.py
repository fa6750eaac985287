"""The paper's outputs on a tiny scene: every figure file, both study-layout tables and the
reproduction status, through the snakemake command line (`report: {paper: true}`)."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from fracpack import reproduction as rp

REPO = Path(__file__).resolve().parents[2]
FIT = {"q": [5.0, 30.0], "r": [0.05, 0.5]}
# study ids as case ids (the figures pick their cases by id), at tiny sizes; no CP, DT+CP or
# dt-2500: those study cases are "not run" here
TINY_PAPER = {
    "results": "results-paper",
    "cases": [
        {"id": "gap-1575", "protocol": "gap", "ratio": 40, "bc": "zero", "sigma_r": 0.25,
         "fit": {"q": [5.0, 30.0], "r": [0.05, 0.4]}, "pores": True},
        {"id": "dt-292", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "periodic",
         "phi": 0.8, "trials": 2, "seed": 5, "fit": FIT, "pores": True},
        {"id": "dt-1575", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero",
         "phi": 0.8, "trials": 2, "seed": 6, "fit": FIT, "pores": True},
        {"id": "dt-1575-trim", "protocol": "trim", "source": "dt-1575", "trim": 0.92,
         "fit": FIT},
        {"id": "dt-d17", "protocol": "dt", "D": 1.7, "N": 700, "m": 1, "bc": "zero",
         "phi": 0.8, "trials": 1, "seed": 7, "fit": FIT},
    ],
    "structure": {"nq": 60, "nr": 60},
    "pores": {"pixels": 1024, "erosion": {"pixels": 1024, "size": 48}},
    "report": {"paper": True, "packing_figures": []},
}


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("paper")
    cfg = workdir / "paper.yaml"
    cfg.write_text(yaml.safe_dump(TINY_PAPER))
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
         str(workdir), "--configfile", str(cfg), "--cores", "2"],
        capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return workdir / "results-paper"


def test_every_paper_figure_and_table(paper_run):
    for name in rp.PAPER_FIGURES:
        for ext in ("png", "pdf", "rst"):
            assert (paper_run / f"figures/paper/fig-{name}.{ext}").stat().st_size > 0, name
    for stem in ("reproduction", "study-table1", "study-table2"):
        for ext in ("csv", "md", "tex"):
            assert (paper_run / f"tables/{stem}.{ext}").stat().st_size > 0
    # a figure whose study cases were not run says so in its caption
    assert "**not run**" in (paper_run / "figures/paper/fig-DT_CP_2500.rst").read_text()
    cap = (paper_run / "figures/paper/fig-DT_CP_300.rst").read_text()
    assert "dt-292: fracpack DT, periodic BC, N = 600" in cap and "reduced N" in cap
    assert "dtcp-292" in cap and "**not run**" in cap


def test_reproduction_status_of_the_run(paper_run):
    status = pd.read_csv(paper_run / "tables/reproduction.csv")
    t1 = pd.read_csv(REPO / "workflow/data/study/table1.csv")
    t2 = pd.read_csv(REPO / "workflow/data/study/table2.csv")
    assert len(status) == 3 * len(t1) + 9 * len(t2)       # every row of Tables I and II
    # CP was not run here: "not run", and never a number
    cp = status[status.study_id.str.startswith("cp-")]
    assert (cp.verdict == rp.NOT_RUN).all() and cp.fracpack.isna().all()
    # the tiny cases are at other R/a than the study's: not run as well (matched by R/a)
    assert (status.verdict == rp.NOT_RUN).all()
    md = (paper_run / "tables/reproduction.md").read_text()
    assert sum(ln.endswith("| not run |") for ln in md.splitlines()) == len(status)
    assert "fracpack has dt-292" in md           # the near miss is named


def test_paper_quick_plans_every_paper_output(tmp_path):
    """configs/paper-quick.yaml parses and plans the whole chain (a dry run, no job run)."""
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
         str(tmp_path), "-n", "--quiet", "rules", "--configfile",
         str(REPO / "configs/paper-quick.yaml")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    counts = {}
    for line in proc.stdout.splitlines():
        words = line.split()
        if len(words) == 2 and words[1].isdigit():
            counts[words[0]] = int(words[1])
    assert all(counts[f"paper_figure_{n}"] == 1 for n in rp.PAPER_FIGURES)
    assert counts["reproduction"] == 1 and counts["study_tables"] == 1
    cfg = yaml.safe_load((REPO / "configs/paper-quick.yaml").read_text())
    study = pd.read_csv(REPO / "workflow/data/study/table1.csv")
    assert {c["id"] for c in cfg["cases"]} == set(study["id"])     # every study case
    assert counts["cp_packing"] == 2 * 7                           # 7 CP/DT+CP cases x 2
