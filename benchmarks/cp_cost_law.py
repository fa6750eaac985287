"""CP cost law (issue 15): runs to the stop criterion over R/a and N at D = 1.5.

Each run is a DT start at phi = 0.66 (periodic) compressed by `fracpack pack cp` with the
default parameters; runs are resumable (LAMMPS restart files: rerun this script after an
interruption and each unfinished run continues from its newest restart). One line of JSON
per finished run goes to RUNS/summary.jsonl; `--table` prints the table and the fit.

    python benchmarks/cp_cost_law.py --runs DIR --only 292:9980:2 21.5:10000:100 ...
    python benchmarks/cp_cost_law.py --runs DIR --table

A run spec is RATIO:N:M (R/a is then N0^(1/D) with N0 = N/M). One core per run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

D = 1.5
PHI_START = 0.66
SEED = 11


def run(spec: str, runs: Path, extra: list[str]) -> None:
    ratio, n, m = spec.split(":")
    out = runs / f"R{ratio}-N{n}"
    out.mkdir(parents=True, exist_ok=True)
    packing = out / "packing.h5"
    if packing.exists():
        print(f"{spec}: done already", flush=True)
        return
    if not (out / "start.h5").exists():
        subprocess.run(["fracpack", "pack", "dt", "--D", str(D), "--N", n, "--m", m,
                        "--bc", "periodic", "--phi", str(PHI_START), "--seed", str(SEED),
                        "--out", str(out / "start.h5"), "--no-gsd", "--no-progress",
                        "--log", str(out / "start.log")], check=True)
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    rc = subprocess.run(["fracpack", "pack", "cp", "--from", str(out / "start.h5"),
                         "--out", str(packing), "--workdir", str(out / "run.lammps"),
                         "--no-gsd", "--no-progress", "--log", str(out / "cp.log"), *extra]).returncode
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if rc:
        print(f"{spec}: fracpack pack cp exited {rc}; see {out / 'cp.log'}", flush=True)
        return
    summary = summarize(out)
    summary.update(spec=spec, wall_s_last_invocation=time.time() - t0,
                   cpu_s_last_invocation=(cpu1.ru_utime - cpu0.ru_utime)
                   + (cpu1.ru_stime - cpu0.ru_stime), host=socket.gethostname(),
                   load_at_end=os.getloadavg()[0])
    with open(runs / "summary.jsonl", "a") as f:
        f.write(json.dumps(summary) + "\n")
    print(f"{spec}: {json.dumps(summary)}", flush=True)


def summarize(out: Path) -> dict:
    import h5py

    from fracpack.cp import read_thermo

    with h5py.File(out / "packing.h5", "r") as f:
        a = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
    th = read_thermo(out / "run.lammps" / "thermo.txt")
    pa = a["cp_pressure"]
    at_pa = th[np.abs(th[:, 2] / pa - 1) < 0.01]
    first = at_pa[0] if len(at_pa) else [math.nan] * 7
    return {"N": int(a["N"]), "ratio": float(a["ratio"]), "m": int(a["m"]),
            "steps_at_pa": int(first[0]), "phi_at_pa": float(first[1]),
            "steps": int(a["cp_steps"]), "phi": float(a["phi"]),
            "max_overlap_a": float(a["cp_max_overlap_a"]),
            "rattlers": float(a["cp_rattler_fraction"]),
            "resumed_from_step": int(a.get("cp_resumed_from_step", 0))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--runs", type=Path, required=True, help="directory of the runs")
    p.add_argument("--only", nargs="*", default=[], help="run specs RATIO:N:M, in order")
    p.add_argument("--cp", nargs=argparse.REMAINDER, default=[],
                   help="extra options of fracpack pack cp (last)")
    args = p.parse_args(argv)
    args.runs.mkdir(parents=True, exist_ok=True)
    for spec in args.only:
        run(spec, args.runs, args.cp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
