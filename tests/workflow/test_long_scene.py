"""scripts/long-scene.sh on a tiny sweep: a run whose results are lost continues from the
trial store alone, and makes the same sweep table without making a packing; a run killed
with its Snakemake lock in place is resumed, and a second long-scene beside one is refused."""

import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
SCENE = {"results": "results/tiny",
         "sweeps": [{"name": "tiny", "base": {"protocol": "dt", "phi": 0.8, "trials": 2,
                                              "seed": 5, "N_min": 300, "D": 1.3, "bc": "zero",
                                              "fit": {"q_frac": [0.15, 0.85],
                                                      "r_frac": [0.2, 0.9]}},
                     "product": {"ratio": [10, 12]}}],
         "structure": {"nq": 60, "nr": 60}}


# the script calls python, snakemake and (through the rules) fracpack: this interpreter's
ENV = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}


def long_scene(workdir, *args):
    return subprocess.run(["bash", "scripts/long-scene.sh", "tiny.yaml", "store", "2", *args],
                          cwd=workdir, capture_output=True, text=True, env=ENV)


def scene_dir(tmp_path):
    work = tmp_path / "repo"
    work.mkdir()
    for name in ("Snakefile", "config.yaml", "workflow", "scripts"):
        (work / name).symlink_to(REPO / name)
    (work / "tiny.yaml").write_text(yaml.safe_dump(SCENE))
    return work


def test_a_lost_run_continues_from_the_store(tmp_path):
    work = scene_dir(tmp_path)
    first = long_scene(work, "3")           # batches of 3 of the 4 trials: two batches
    assert first.returncode == 0, first.stderr[-3000:]
    assert first.stdout.count("this batch") == 2
    results = work / "results/tiny"
    table = (results / "tables/sweep-tiny.csv").read_bytes()
    stored = sorted(p.relative_to(work / "store") for p in (work / "store").rglob("curves.h5"))
    assert [str(p) for p in stored] == [f"tiny-R{r}/trial-{k}/curves.h5"
                                        for r in (10, 12) for k in (0, 1)]
    for p in stored:
        assert (work / "store" / p).read_bytes() == (results / p).read_bytes()
    assert set(json.loads((work / "store/MANIFEST.json").read_text())) == {
        str(p.parent) for p in stored}
    # the machine is gone: only the store is left
    shutil.rmtree(results)
    shutil.rmtree(work / ".snakemake")
    second = long_scene(work)
    assert second.returncode == 0, second.stderr[-3000:]
    assert "this batch" not in second.stdout
    assert not list(results.rglob("packing.h5"))
    assert (results / "tables/sweep-tiny.csv").read_bytes() == table


def test_a_killed_run_leaves_a_lock_that_the_next_run_removes(tmp_path):
    work = scene_dir(tmp_path)
    # a run killed as a session's end kills it: Snakemake has no time to remove its lock
    run = subprocess.Popen(["snakemake", "results/tiny/tiny-R10/trial-0/curves.h5", "--cores",
                            "1", "--configfile", "tiny.yaml"], cwd=work, env=ENV,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    locks = work / ".snakemake/locks"
    deadline = time.monotonic() + 120
    while not (locks.is_dir() and any(locks.iterdir())):
        assert run.poll() is None and time.monotonic() < deadline, "Snakemake took no lock"
        time.sleep(0.05)
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    assert any(locks.iterdir())
    # while another long-scene holds the directory, a second one is refused at once
    with open(work / ".snakemake/long-scene.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        refused = long_scene(work)
    assert refused.returncode != 0
    assert "another long-scene.sh runs" in refused.stderr
    assert not (work / "store").exists()
    resumed = long_scene(work)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "removing the Snakemake lock" in resumed.stdout
    assert (work / "results/tiny/tables/sweep-tiny.csv").is_file()
