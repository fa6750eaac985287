"""A tiny sweep through snakemake: its table equals the per-case tables it is built from;
pores of the first trial only, by two readings (the pixels and the exact pores)."""

import csv
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
FIT = {"q_frac": [0.15, 0.85], "r_frac": [0.2, 0.9]}
BASE = {"protocol": "dt", "phi": 0.8, "trials": 2, "seed": 5, "pores": True, "N_min": 300,
        "ratio": 10, "fit": FIT}
SCENE = {
    # the same computation as the sweep's point D = 1.3, bc = zero (N0 = 20, m = 15)
    "cases": [{"id": "hand", "protocol": "dt", "D": 1.3, "N": 300, "m": 15, "bc": "zero",
               "phi": 0.8, "trials": 2, "seed": 5, "pores": True, "fit": FIT}],
    "sweeps": [{"name": "tiny", "base": BASE, "product": {"D": [1.3, 1.5],
                                                          "bc": ["zero", "periodic"]},
                "max_N0": 25}],       # D = 1.5: N0 = round(10^1.5) = 32, left out
    "structure": {"nq": 60, "nr": 60},
    "pores": {"pixels": 512, "trials": 1, "readings": ["exact"],
              "erosion": {"pixels": 512, "size": 48}},
}


def md_head(path):
    return next(line for line in Path(path).read_text().splitlines() if line.startswith("|"))


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def sweep_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("sweep")
    cfg = workdir / "sw.yaml"
    cfg.write_text(yaml.safe_dump(SCENE))
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"),
                           "--directory", str(workdir), "--configfile", str(cfg),
                           "--cores", "2"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return workdir / "results-sw"


def test_the_sweep_table_equals_the_per_case_tables(sweep_run, tmp_path):
    table = rows(sweep_run / "tables/sweep-tiny.csv")
    assert [(r["case"], r["set_D"], r["set_bc"], r["count"]) for r in table] == \
        [("hand", "1.3", "zero", "pixels"), ("hand", "1.3", "zero", "exact"),
         ("tiny-D1.3-periodic", "1.3", "periodic", "pixels"),
         ("tiny-D1.3-periodic", "1.3", "periodic", "exact")]
    table = table[::2]          # the exponent columns, once per point
    # the shared point was computed once, under the listed case's id
    assert not (sweep_run / "tiny-D1.3-zero").exists()
    assert not any(sweep_run.glob("tiny-D1.5-*"))
    # Table I of each point, made by `fracpack table` from its curves alone
    for r in table:
        stem = tmp_path / r["case"]
        subprocess.run(["fracpack", "table", str(sweep_run / r["case"] / "curves.h5"),
                        "--out", str(stem), "--no-progress"], check=True)
        (one,) = rows(f"{stem}.csv")
        for key in ("N", "ratio", "phi", "alpha", "alpha_err", "D_f", "D_f_err", "Rq_min",
                    "Rq_max", "rR_min", "rR_max", "trials"):
            assert r[key] == one[key], (r["case"], key)
        assert int(r["N"]) == 300
        assert float(r["ratio"]) == pytest.approx(20 ** (1 / 1.3), rel=1e-5)   # CSV: 6 digits
    # the listed case's Table I and Table II rows are the sweep's
    (hand_i,) = [r for r in rows(sweep_run / "tables/exponents.csv") if r["case"] == "hand"]
    (hand_ii,) = [r for r in rows(sweep_run / "tables/pores.csv")
                  if (r["case"], r["count"]) == ("hand", "pixels")]
    for key in ("alpha", "D_f"):
        assert table[0][key] == hand_i[key]
    for key in ("S_pcov", "d_over_a", "Np_d", "D_c", "D_c_sem", "S_d"):
        assert table[0][key] == hand_ii[key]
    assert "| pores |" in md_head(sweep_run / "tables/sweep-tiny.md")
    assert "| pores |" in md_head(sweep_run / "tables/pores.md")
    md = (sweep_run / "tables/sweep-tiny.md").read_text()
    assert "Left out: D = 1.5, bc = zero: N0 = round((R/a)^D) = 32 > max_N0 = 25" in md
    assert (sweep_run / "figures/sweep-tiny.png").stat().st_size > 0


def test_each_reading_has_the_pores_of_the_first_trials_only(sweep_run):
    table = rows(sweep_run / "tables/sweep-tiny.csv")
    for case in ("hand", "tiny-D1.3-periodic"):
        assert (sweep_run / case / "trial-0/pores.h5").exists()
        assert not (sweep_run / case / "trial-1/pores.h5").exists()
        assert not (sweep_run / case / "trial-1/pores-exact.h5").exists()
        pix, exact = [r for r in table if r["case"] == case]
        assert pix["count"] == "pixels" and exact["count"] == "exact"
        # a one-trial summary is that trial's pore set, here the exact pores of trial 0
        with h5py.File(sweep_run / case / "trial-0/pores-exact.h5") as f:
            assert f.attrs["count"] == "exact"
            for key in ("S_pcov", "F_p", "d_over_a", "S_d"):
                assert float(exact[key]) == pytest.approx(float(f.attrs[key]), rel=1e-5), key
            assert int(exact["pore_trials"]) == 1 and int(exact["trials"]) == 2
        assert float(exact["S_pcov"]) != pytest.approx(float(pix["S_pcov"]), rel=1e-3)
    table_ii = rows(sweep_run / "tables/pores.csv")
    assert [(r["case"], r["count"]) for r in table_ii] == [("hand", "pixels"), ("hand", "exact")]


def test_pore_summaries_out_of_the_points_order_are_refused(sweep_run, tmp_path):
    from fracpack import stages
    from fracpack.errors import ConfigError

    cases = ["hand", "tiny-D1.3-periodic"]
    curves = [sweep_run / c / "curves.h5" for c in cases]
    summaries = [sweep_run / c / f"pores-summary{s}.h5" for c in reversed(cases)
                 for s in ("", "-exact")]
    with pytest.raises(ConfigError, match="pore summaries of point hand are of case tiny"):
        stages.sweep_table(curves, tmp_path / "t", sweep="tiny", axes=["D", "bc"],
                           values=[("1.3", "zero"), ("1.3", "periodic")],
                           pore_summaries=summaries, pores_per_point=2)
    with pytest.raises(ConfigError, match="give 2 pore summaries per curves file"):
        stages.sweep_table(curves, tmp_path / "t", sweep="tiny", axes=["D", "bc"],
                           values=[("1.3", "zero"), ("1.3", "periodic")],
                           pore_summaries=summaries[:3], pores_per_point=2)
    assert not list(tmp_path.iterdir())
