"""A CP job killed with its whole Snakemake run resumes from its restart file on the rerun."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from fracpack.cp import parse, render, restart
from fracpack.io.layouts import read_packing

#: LAMMPS through the workflow (tests/conftest.py adds workflow and slow)
pytestmark = pytest.mark.lammps

REPO = Path(__file__).resolve().parents[2]

SCENE = {
    "results": "results-resume",   # not the default scene's results (issue 26)
    "cases": [{"id": "resume-cp", "protocol": "cp", "D": 1.5, "N": 300, "m": 3,
               "bc": "periodic", "phi": 0.66, "trials": 1, "seed": 5,
               "fit": {"q": [5.0, 30.0], "r": [0.1, 0.5]}}],
    "cp": {"ke_threshold": 1.0e-8, "restart_every": 5000},
    "structure": {"nq": 60, "nr": 60},
}
PACKING = "results-resume/resume-cp/trial-0/packing.h5"


def _snakemake(workdir, *extra, **popen):
    return subprocess.Popen(
        [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
         str(workdir), "--configfile", str(workdir / "scene.yaml"), "--cores", "1", PACKING,
         *extra], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **popen)


def test_killed_snakemake_run_resumes_the_cp_job(tmp_path):
    (tmp_path / "scene.yaml").write_text(yaml.safe_dump(SCENE))
    work = tmp_path / "results-resume/resume-cp/trial-0/packing.lammps"
    # the whole run killed at once, as by a node failure or a lost login: Snakemake, the
    # job's shell, fracpack and LAMMPS
    proc = _snakemake(tmp_path, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and not (work.exists() and restart.checked_restarts(work)):
        assert proc.poll() is None, proc.stderr.read()[-2000:]
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    newest = restart.checked_restarts(work)[0][0]
    assert not (tmp_path / PACKING).exists()
    # a killed Snakemake leaves its lock: `snakemake --unlock`, then the plain rerun (the
    # output is missing, the work directory with its restart files is kept)
    unlock = _snakemake(tmp_path, "--unlock")
    assert unlock.wait(timeout=120) == 0
    rerun = _snakemake(tmp_path)
    _, err = rerun.communicate(timeout=600)
    assert rerun.returncode == 0, err[-3000:]
    p = read_packing(tmp_path / PACKING)
    assert p.attrs["cp_resumed_from_step"] >= newest
    log = (tmp_path / "results-resume/logs/cp/resume-cp/trial-0.log").read_text()
    assert "CP: resuming from results-resume/resume-cp/trial-0/packing.lammps/restart." in log
    steps = parse.read_thermo(work / render.THERMO_NAME)[:, 0]
    np.testing.assert_array_equal(steps, np.arange(0, p.attrs["cp_steps"] + 1, 1000))
