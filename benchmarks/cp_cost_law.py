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
    summary.update(spec=spec, dir=str(out), wall_s_last_invocation=time.time() - t0,
                   cpu_s_last_invocation=(cpu1.ru_utime - cpu0.ru_utime)
                   + (cpu1.ru_stime - cpu0.ru_stime), host=socket.gethostname(),
                   load_at_end=os.getloadavg()[0])
    with open(runs / "summary.jsonl", "a") as f:
        f.write(json.dumps(summary) + "\n")
    print(f"{spec}: {json.dumps(summary)}", flush=True)


def summarize(out: Path) -> dict:
    import h5py

    from fracpack.cp.parse import read_thermo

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
    p.add_argument("--table", type=Path, metavar="OUT.md",
                   help="write the table of the finished runs, the fit and the projection")
    p.add_argument("--cp", nargs=argparse.REMAINDER, default=[],
                   help="extra options of fracpack pack cp (last)")
    args = p.parse_args(argv)
    args.runs.mkdir(parents=True, exist_ok=True)
    for spec in args.only:
        run(spec, args.runs, args.cp)
    if args.table:
        rows = [json.loads(line) for line in open(args.runs / "summary.jsonl")]
        for r in rows:    # runs written before the summary recorded its directory
            r.setdefault("dir", str(args.runs / f"R{r['spec'].split(':')[0]}-N{r['spec'].split(':')[1]}"))
        args.table.write_text(report(rows))
        print(args.table.read_text())
    return 0


#: the study's CP cases (docs/methods.md section 7) projected: (label, D, N, R/a)
PROJECTED = (("cp-292", 1.5, 125_000, 292), ("cp-1575", 1.5, 125_000, 1575),
             ("cp-d17-292", 1.7, 124_400, 292), ("cp-d17-1497", 1.7, 250_000, 1497),
             ("cp-d19-292", 1.9, 125_000, 292))


def power_fit(ratio, n, steps):
    """Least squares of ln steps = ln A + b ln(R/a) [+ c ln N]; (coefficients, covariance).

    The N term is fitted only when the runs span a factor of 1.5 or more in N (runs at
    "about 10000", e.g. 9980 and 10000, do not fix an exponent of N).
    """
    cols = [np.ones(len(steps)), np.log(ratio)]
    if max(n) / min(n) >= 1.5:
        cols.append(np.log(n))
    X = np.stack(cols, axis=1)
    y = np.log(steps)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    dof = len(y) - X.shape[1]
    resid = y - X @ coef
    s2 = float(resid @ resid / dof) if dof > 0 else math.nan
    return coef, s2 * np.linalg.inv(X.T @ X)


def projection(coef, cov, ratio, n):
    """Projected steps with a one-sigma factor from the fit's covariance."""
    x = np.array([1.0, math.log(ratio)] + ([math.log(n)] if len(coef) == 3 else []))
    mean = float(x @ coef)
    sigma = float(np.sqrt(x @ cov @ x)) if np.all(np.isfinite(cov)) else math.nan
    return math.exp(mean), math.exp(sigma)


def report(rows) -> str:
    rows = sorted(rows, key=lambda r: (r["ratio"], r["N"]))
    lines = ["# CP cost law (D = 1.5, DT start at phi 0.66, default parameters)", "",
             "Generated by `benchmarks/cp_cost_law.py --table`. One LAMMPS process per run at "
             "nice 19 on a 2-core machine shared with other work: wall times are inflated by "
             "the load; CPU time is the measure of cost.", "",
             "| N | m | R/a | steps at p_a | phi at p_a | steps to stop | final phi | CPU s | "
             "us CPU / atom-step | max overlap / a | rattlers | resumed from |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cost = 1e6 * r["cpu_s_last_invocation"] / (r["N"] * (r["steps"] - r["resumed_from_step"]))
        lines.append(f"| {r['N']} | {r['m']} | {r['ratio']:.1f} | {r['steps_at_pa']} | "
                     f"{r['phi_at_pa']:.4f} | {r['steps']} | {r['phi']:.4f} | "
                     f"{r['cpu_s_last_invocation']:.0f} | {cost:.3f} | "
                     f"{r['max_overlap_a']:.4f} | {r['rattlers']:.2f} | "
                     f"{r['resumed_from_step']} |")
    ratio = np.array([r["ratio"] for r in rows])
    n = np.array([r["N"] for r in rows], dtype=float)
    costs = [1e6 * r["cpu_s_last_invocation"] / (r["N"] * (r["steps"] - r["resumed_from_step"]))
             for r in rows]
    us = float(np.median(costs))
    lines += ["", f"Cost per atom-step: median {us:.3f} us CPU over the runs above "
                  f"(range {min(costs):.3f}-{max(costs):.3f}).", ""]
    for key, what in (("steps_at_pa", "steps to reach p_a"), ("steps", "steps to the stop")):
        steps = np.array([r[key] for r in rows], dtype=float)
        coef, cov = power_fit(ratio, n, steps)
        err = np.sqrt(np.diag(cov))
        law = f"{what} = {math.exp(coef[0]):.3g} (R/a)^({coef[1]:.2f} +- {err[1]:.2f})"
        if len(coef) == 3:
            law += f" N^({coef[2]:.2f} +- {err[2]:.2f})"
        else:
            law += (" (all runs at one N: the projection assumes the steps do not depend on N,"
                    " only the cost per step grows with N)")
        lines += [f"**Fit** ({len(rows)} runs): {law}.", "",
                  f"| case | D | N | R/a | {what} (x/÷ one sigma) | CPU hours a trial |",
                  "|---|---|---|---|---|---|"]
        for label, d, nn, rr in PROJECTED:
            mid, fac = projection(coef, cov, rr, nn)
            hours = mid * nn * us * 1e-6 / 3600
            lines.append(f"| {label} | {d} | {nn} | {rr} | {mid:.3g} (x/÷ {fac:.2f}) | "
                         f"{hours:.3g} ({hours / fac:.3g}-{hours * fac:.3g}) |")
        lines.append("")
    lines += ["The D = 1.7 and 1.9 rows assume the D = 1.5 law in R/a and N (no run at those D).",
              ""]
    return "\n".join(lines + stop_criteria(rows))


#: kinetic-energy thresholds (kn a^2 per disk) compared with the default stop
THRESHOLDS = (1e-6, 1e-7, 1e-8)


def stop_criteria(rows) -> list[str]:
    """Where cheaper stop criteria would have stopped each run, from its thermo table.

    The stop criterion is evaluated on the thermo rows (every cp.check_every steps), so a
    run with a looser threshold is exactly a prefix of the default run: its step and phi
    are read off the default run's table.
    """
    from fracpack.cp.parse import read_thermo

    lines = ["## Cheaper stop criteria, read off the same runs", "",
             "First thermo row with |P/p_a - 1| < 0.005 and KE per disk below the threshold "
             "(what `cp.ke_threshold` would stop at); `first p_a`: first row with P within 1% "
             "of p_a. phi difference against the default stop (KE < 1e-9).", "",
             "| N | R/a | criterion | steps | share of the default's steps | phi | phi - phi(1e-9) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        th = read_thermo(Path(r["dir"]) / "run.lammps" / "thermo.txt")
        rel = np.abs(th[:, 2] / 1e-4 - 1.0)
        picks = [("first p_a", th[np.argmax(rel < 0.01)])]
        for t in THRESHOLDS:
            hit = np.flatnonzero((rel < 0.005) & (th[:, 3] < t))
            picks.append((f"KE < {t:g}", th[hit[0]] if len(hit) else None))
        for label, row in picks:
            if row is None:
                continue
            lines.append(f"| {r['N']} | {r['ratio']:.1f} | {label} | {int(row[0])} | "
                         f"{row[0] / r['steps']:.2f} | {row[1]:.5f} | {row[1] - r['phi']:+.5f} |")
    return lines + [""]


if __name__ == "__main__":
    sys.exit(main())
