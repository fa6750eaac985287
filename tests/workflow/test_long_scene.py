"""scripts/long-scene.sh on a tiny sweep: a run whose results are lost continues from the
trial store alone, and makes the same sweep table without making a packing."""

import json
import os
import shutil
import subprocess
import sys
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


def long_scene(workdir, *args):
    # the script calls python, snakemake and (through the rules) fracpack: this interpreter's
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run(["bash", "scripts/long-scene.sh", "tiny.yaml", "store", "2", *args],
                          cwd=workdir, capture_output=True, text=True, env=env)


def test_a_lost_run_continues_from_the_store(tmp_path):
    work = tmp_path / "repo"
    work.mkdir()
    for name in ("Snakefile", "config.yaml", "workflow", "scripts"):
        (work / name).symlink_to(REPO / name)
    (work / "tiny.yaml").write_text(yaml.safe_dump(SCENE))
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
