"""The default scene's periodic DT pores, box sampler against cell sampler (issue 28).

Three seed sets of the default scene put the cell sampler's pixel pores of dt-100-periodic
below the box sampler's (benchmarks/results/dt-samplers-equiv.md). This repeats that case
on fresh streams with many trials: the disks of ``config.yaml``'s dt-100-periodic (D 1.5,
N 20000, R/a 100, periodic, phi 0.95, quantile radii), trial t of seed S packed from
``trial_rng(S, t)`` by each sampler (or by an exact RSA reference of
equiv_dt_available_area.py: ``pixeldarts``, ``brute``), and the Table II quantities of
its 8192-pixel pores (``pore_parameters``, fit ranges as the scene's). Each trial's row is appended to a JSON
lines file as it is made, so a run resumes where it stopped; the summary prints the
sampler means, their standard errors and the z of each difference from the first.

``--keep K`` places only the tail: the first K disks are fixed (exact RSA by
``pixeldarts`` from ``--head-seed``) and each trial places disks K..N-1 into them. The
pores' spread between trials then comes from the tail alone, so a difference in how the
samplers place the late, small disks (where the cell sampler uses its cells) shows with
far fewer trials.

    python benchmarks/equiv_dt_pores.py --seed 51 --trials 60 --samplers boxes,cells \\
        --rows /tmp/pores-51.jsonl
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from equiv_dt_available_area import pack_positions
from fracpack.disks import power_law_disks
from fracpack.pores import find_pores, pore_parameters

#: the Table II quantities compared
QUANTITIES = ("S_pcov", "Np_d", "mean_rp_over_d", "S_d")


def measure(radii, bc, seed, trial, sampler, pixels, head=None):
    """One trial (after the fixed centres ``head``, if given): its pore quantities, the CPU s
    of packing and of the pores, and how many disks the cell sampler placed from its
    cells (after a missed box phase)."""
    c0 = time.process_time()
    positions, stats = pack_positions(sampler, radii, bc, seed, trial, placed=head)
    c1 = time.process_time()
    pores = find_pores(positions, radii, bc, pixels, 8, "pixels")
    par = pore_parameters(pores, radii, p_range=(1, None), c_range=(1, None))
    row = {q: float(par[q]) for q in QUANTITIES}
    row.update(seed=seed, trial=trial, sampler=sampler, pack_cpu_s=c1 - c0,
               pores_cpu_s=time.process_time() - c1)
    if stats is not None and stats.cell_info is not None:
        row["from_cells"] = int(len(radii) - (0 if head is None else len(head))
                                - stats.cell_info[7])
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=20000)
    ap.add_argument("--ratio", type=float, default=100)
    ap.add_argument("--bc", default="periodic")
    ap.add_argument("--phi", type=float, default=0.95)
    ap.add_argument("--pixels", type=int, default=8192)
    ap.add_argument("--seed", type=int, default=51)
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--samplers", default="boxes,cells")
    ap.add_argument("--keep", type=int, default=0, help="disks fixed before each trial")
    ap.add_argument("--head-seed", type=int, default=50)
    ap.add_argument("--rows", type=Path, required=True, help="JSON lines, appended (resumes)")
    args = ap.parse_args()
    radii = power_law_disks(1.5, args.N, args.phi, ratio=args.ratio).radii
    head = (pack_positions("pixeldarts", radii, args.bc, args.head_seed, 0)[0][:args.keep]
            if args.keep else None)
    names = args.samplers.split(",")
    # a row counts for this run where it was made on the same disks, box and head
    setup = {"N": args.N, "ratio": args.ratio, "bc": args.bc, "phi": args.phi,
             "pixels": args.pixels, "keep": args.keep,
             "head_seed": args.head_seed if args.keep else None, "seed": args.seed}
    rows = [json.loads(s) for s in args.rows.read_text().splitlines()] if args.rows.exists() else []
    rows = [r for r in rows if all(r.get(k) == v for k, v in setup.items())]
    done = {(r["trial"], r["sampler"]) for r in rows}
    with args.rows.open("a") as out:
        for t in range(args.trials):
            for name in names:
                if (t, name) in done:
                    continue
                row = measure(radii, args.bc, args.seed, t, name, args.pixels, head)
                row.update(setup)
                out.write(json.dumps(row) + "\n")
                out.flush()
                rows.append(row)
    rows = [r for r in rows if r["trial"] < args.trials]
    by = {n: [r for r in rows if r["sampler"] == n] for n in names}
    print(f"D = 1.5, N = {args.N}, R/a = {args.ratio:.0f}, {args.bc}, phi = {args.phi}, "
          f"{args.pixels} pixels, trial_rng({args.seed}, t), t < {args.trials}"
          + (f", disks 0-{args.keep - 1} fixed (pixeldarts, seed {args.head_seed})"
             if args.keep else "") + "; CPU s a trial "
          "(pack + pores): " + ", ".join(
              f"{n} {np.mean([r['pack_cpu_s'] for r in by[n]]):.1f} + "
              f"{np.mean([r['pores_cpu_s'] for r in by[n]]):.1f}" for n in names), "",
          "| quantity | " + " | ".join(f"{n} (mean ± SE)" for n in names) + " | "
          + " | ".join(f"z {n} - {names[0]}" for n in names[1:]) + " |",
          "|---|" + "---|" * (2 * len(names) - 1), sep="\n")
    for q in QUANTITIES:
        v = {n: np.array([r[q] for r in by[n]]) for n in names}
        mean = {n: v[n].mean() for n in names}
        se = {n: v[n].std(ddof=1) / np.sqrt(len(v[n])) for n in names}
        print(f"| {q} | " + " | ".join(f"{mean[n]:.5g} ± {se[n]:.2g}" for n in names) + " | "
              + " | ".join(f"{(mean[n] - mean[names[0]]) / np.hypot(se[n], se[names[0]]):+.2f}"
                           for n in names[1:]) + " |")
    cells = [r["from_cells"] for r in rows if "from_cells" in r]
    if cells:
        print(f"\ndisks placed from the cells (cell sampler): {np.mean(cells):.0f} of "
              f"{args.N - args.keep} a trial (mean)")


if __name__ == "__main__":
    main()
