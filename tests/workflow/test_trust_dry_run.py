"""Issues 26 and 27 through `snakemake -n` (about 20 s each on an idle core): what the config
check refuses at parse time, and an integral float given to the jobs as an int. The rest of
the refusals are the same code, tested in tests/unit/test_trust_config.py."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
CASE = {"id": "z", "protocol": "dt", "D": 1.5, "N": 600, "m": 1, "bc": "zero", "phi": 0.8,
        "fit": {"q": [5.0, 30.0], "r": [0.05, 0.5]}}


def dry_run(workdir, text, *extra):
    cfg = workdir / "scene.yaml"
    cfg.write_text(text)
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory",
         str(workdir), "--configfile", str(cfg), "--cores", "1", "-n", *extra],
        capture_output=True, text=True)


@pytest.mark.parametrize("config,message", [
    # 27.1: `> {log}` of a results path with a space truncated the unrelated file `out`
    ({"results": "{tmp}/out space/r", "cases": [CASE]}, "holds ' '"),
    # 27.11: passed -n, then phi_steps never ended
    ({"cases": [dict(CASE, phi_policy="highest", dt={"phi_step": 1e-17})]}, "dt.phi_step = 1e-17"),
])
def test_the_dry_run_refuses(tmp_path, config, message):
    (tmp_path / "out").write_text("a user's file")
    text = yaml.safe_dump(config).replace("{tmp}", str(tmp_path))
    proc = dry_run(tmp_path, text)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr
    assert (tmp_path / "out").read_text() == "a user's file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "scene.yaml"]


def test_a_key_given_twice_is_refused_in_the_dry_run(tmp_path):
    """27.10: the last `phi` won silently."""
    text = yaml.safe_dump({"cases": [CASE]}).replace("phi: 0.8", "phi: 0.8\n  phi: 0.7")
    proc = dry_run(tmp_path, text)
    assert proc.returncode != 0
    assert "key 'phi' is given twice" in proc.stdout + proc.stderr


def test_an_integral_float_reaches_the_jobs_as_an_int(tmp_path):
    """27.13 / 26: `N: 6e2` passed -n and every job failed with `invalid int value: '600.0'`."""
    text = yaml.safe_dump({"cases": [CASE]}).replace("N: 600", "N: 6e2")
    proc = dry_run(tmp_path, text, "-p")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "--N 600 " in out and "600.0" not in out
