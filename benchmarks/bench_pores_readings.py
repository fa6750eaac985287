"""Three pixel readings of the erosion and the exact pores against P -> results/pores-readings.md.

    nice -n 5 python benchmarks/bench_pores_readings.py [--packing p.h5 ...]
                                                       [--pixels 4096 8192 16384 32768]

Packings: as benchmarks/bench_pores_exact.py (the study's dt-292 and a
dt-1575, N = 125000, periodic), made if absent. For each packing the exact
continuum pores, then for each P and each reading (`count` pixels,
islands, sequential; 8 neighbours) `find_pores` in a fresh subprocess that
reports its time and peak RSS (the uint16 map is 2 P^2 bytes: 2 GiB at
P = 32768). Parameters by `pore_parameters` with the default fit ranges
(D_p: a to the 10th largest pore; D_c: a to R); "no range" where a fit's
range spans less than FIT_MIN_SPAN or holds too few distinct radii.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_pores_exact import CASES, default_packing  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "pores-readings.md"
READINGS = ("pixels", "islands", "sequential")
PARAMS = ("K", "F_p", "S_pcov", "Np_d", "mean_rp_over_d", "S_d", "D_p", "D_c")

CHILD = r"""
import json, resource, sys, time
from fracpack import pores
from fracpack.io.layouts import read_packing
path, P, count = sys.argv[1], int(sys.argv[2]), sys.argv[3]
pk = read_packing(path)
pores.find_pores(pk.positions[:50], pk.radii[:50] * 0.1, pk.bc, 64, 8,
                 "pixels" if count == "exact" else count)          # warm the cache
w = time.perf_counter()
if count == "exact":
    c, r = pores.exact_pores(pk.positions, pk.radii, pk.bc).pores()
    ps = pores.pore_set(c, r, pk.radii, bc=pk.bc, reading="exact")
else:
    ps = pores.find_pores(pk.positions, pk.radii, pk.bc, P, 8, count)
out = {"wall": time.perf_counter() - w,
       "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
par = pores.pore_parameters(ps, pk.radii)
out.update({k: float(par[k]) for k in %r})
out["d_over_a"] = float(par["d_over_a"])
print(json.dumps(out))
""" % (PARAMS,)


def run(path, P, count):
    res = subprocess.run([sys.executable, "-c", CHILD, str(path), str(P), count],
                         capture_output=True, text=True)
    if res.returncode:
        return {"error": (res.stderr.strip().splitlines() or ["failed"])[-1]}
    return json.loads(res.stdout.strip().splitlines()[-1])


def fmt(v, spec):
    return "no range" if v != v else format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packing", type=Path, nargs="+")
    ap.add_argument("--pixels", type=int, nargs="+", default=[4096, 8192, 16384, 32768])
    args = ap.parse_args()
    paths = args.packing or [default_packing(*c) for c in CASES]
    lines = ["# Pore parameters against P: three pixel readings and the exact pores", "",
             f"{time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores shared with other jobs; "
             f"`{' '.join(sys.argv)}`. 8 neighbours, default fit ranges.", ""]
    for path in paths:
        from fracpack.io.layouts import read_packing
        pk = read_packing(path)
        a = float(pk.radii.min())
        lines += [f"## {path.name}: N = {pk.N}, bc {pk.bc}, R/a = {pk.radii.max() / a:.4g}, "
                  f"phi = {float(pk.attrs.get('phi', float('nan'))):.4g}", "",
                  "| P | reading | K | F_p | S_pcov | N_p(d)/1e3 | <r>_p/d | S_d | D_p | D_c "
                  "| s | peak MB | load |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        todo = [("exact", 0)] + [(c, P) for P in args.pixels for c in READINGS]
        for count, P in todo:
            ld = os.getloadavg()[0]
            r = run(path, P, count)
            label = "exact" if count == "exact" else str(P)
            if "error" in r:
                lines.append(f"| {label} | {count} | error: {r['error']} |||||||||| {ld:.1f} |")
            else:
                lines.append(
                    f"| {label} | {count if P else ''} | {r['K']:.0f} | {r['F_p']:.4g} | "
                    f"{r['S_pcov']:.4g} | {r['Np_d'] / 1e3:.4g} | {r['mean_rp_over_d']:.4g} | "
                    f"{r['S_d']:.4g} | {fmt(r['D_p'], '.3f')} | {fmt(r['D_c'], '.3f')} | "
                    f"{r['wall']:.1f} | {r['peak_mb']:.0f} | {ld:.1f} |")
                d_over_a = r["d_over_a"]
            print(lines[-1], flush=True)
        lines += ["", f"d/a = {d_over_a:.4g}. s: wall time of the pore finding (2 cores, "
                  "shared); peak MB: the subprocess's peak RSS.", ""]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    tmp = RESULTS.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(RESULTS)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
