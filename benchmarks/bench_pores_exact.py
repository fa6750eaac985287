"""Speed and memory of the exact continuum pores -> benchmarks/results/pores-exact.md.

    nice -n 5 python benchmarks/bench_pores_exact.py [--packing p.h5 ...] [--pixels 16384]

Packings default to the study's dt-292 and a dt-1575 (D = 1.5, N = 125000,
periodic, phi 0.955 and 0.983: `fracpack pack dt --D 1.5 --N 125000 --ratio
292 --bc periodic --phi 0.955 --seed 292`, and ratio 1575, phi 0.983, seed
1575), made if absent. Each packing is measured in a fresh subprocess on one
core (NUMBA_NUM_THREADS=1), numba's cache warm (a small call first): first
fracpack.pores.exact_pores (its peak RSS is read right after it), then, in
the same process as the reference, the pixel method find_pores at P (8
neighbours, count pixels). The ratio is exact / pixel time. Wall and CPU
time are both given: the machine is shared, and the CPU time is what one
core spends. Then `fracpack pores --exact` end to end (process start to
file written) with its peak RSS.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "pores-exact.md"
TMP = Path(tempfile.gettempdir())
#: (file stem, ratio, phi, seed) of the default packings
CASES = (("dt-292", 292, 0.955, 292), ("dt-1575", 1575, 0.983, 1575))

CHILD = r"""
import json, resource, sys, time
from fracpack import pores
from fracpack.io.layouts import read_packing
path, P = sys.argv[1], int(sys.argv[2])
pk = read_packing(path)
pores.exact_pores(pk.positions[:200], pk.radii[:200] * 0.3, pk.bc)        # warm numba's cache
pores.find_pores(pk.positions[:50], pk.radii[:50] * 0.1, pk.bc, 64)
out = {}
w, c = time.perf_counter(), time.process_time()
ex = pores.exact_pores(pk.positions, pk.radii, pk.bc)
out.update(exact_wall=time.perf_counter() - w, exact_cpu=time.process_time() - c,
           exact_peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
           vertices=len(ex.radii), expected=ex.expected, complete=ex.complete,
           maxima=int(ex.is_max.sum()))
w, c = time.perf_counter(), time.process_time()
ps = pores.find_pores(pk.positions, pk.radii, pk.bc, P)
out.update(pixel_wall=time.perf_counter() - w, pixel_cpu=time.process_time() - c,
           K=len(ps.radii), peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
print(json.dumps(out))
"""


def one_core_env():
    return dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1",
                OPENBLAS_NUM_THREADS="1")


def measure(path, P):
    res = subprocess.run([sys.executable, "-c", CHILD, str(path), str(P)], capture_output=True,
                         text=True, env=one_core_env())
    if res.returncode:
        raise RuntimeError(res.stderr.strip()[-2000:])
    return json.loads(res.stdout.strip().splitlines()[-1])


def end_to_end(path):
    """`fracpack pores --exact` as a user runs it: wall time and the child's peak RSS."""
    out = TMP / f"bench-pores-exact-{os.getpid()}.h5"
    code = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
            "r = subprocess.run(sys.argv[1:], capture_output=True); "
            "print(time.perf_counter() - t, r.returncode, "
            "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
    res = subprocess.run([sys.executable, "-c", code, "fracpack", "pores", str(path), "--exact",
                          "--threads", "1", "--out", str(out), "--no-progress"],
                         capture_output=True, text=True, env=one_core_env())
    out.unlink(missing_ok=True)
    wall, rc, mb = res.stdout.split()
    return float(wall), int(rc), float(mb)


def default_packing(stem, ratio, phi, seed):
    path = TMP / f"fracpack-bench-{stem}-periodic.h5"
    if not path.exists():
        subprocess.run(["fracpack", "pack", "dt", "--D", "1.5", "--N", "125000", "--ratio",
                        str(ratio), "--bc", "periodic", "--phi", str(phi), "--seed", str(seed),
                        "--out", str(path), "--no-gsd", "--no-progress"], check=True)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packing", type=Path, nargs="+")
    ap.add_argument("--pixels", type=int, default=16384, help="P of the pixel reference")
    args = ap.parse_args()
    paths = args.packing or [default_packing(*c) for c in CASES]
    lines = ["# Exact pores: speed and memory", "",
             f"{time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores shared with other jobs "
             f"(load average in the table), one core per run (NUMBA_NUM_THREADS=1); "
             f"`{' '.join(sys.argv)}`.", "",
             "| packing | N | vertices (2N) | complete | maxima | exact wall s | exact CPU s "
             f"| exact peak MB | pixels P={args.pixels} wall s | CPU s | K | exact/pixel CPU "
             "| exact/pixel wall | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    e2e = []
    for path in paths:
        ld = os.getloadavg()[0]
        r = measure(path, args.pixels)
        N = r["expected"] // 2
        lines.append(f"| {path.name} | {N} | {r['vertices']} | {r['complete']} | {r['maxima']} | "
                     f"{r['exact_wall']:.2f} | {r['exact_cpu']:.2f} | {r['exact_peak_mb']:.0f} | "
                     f"{r['pixel_wall']:.2f} | {r['pixel_cpu']:.2f} | {r['K']} | "
                     f"{r['exact_cpu'] / r['pixel_cpu']:.2f} | "
                     f"{r['exact_wall'] / r['pixel_wall']:.2f} | {ld:.1f} |")
        print(lines[-1], flush=True)
        ld = os.getloadavg()[0]
        wall, rc, mb = end_to_end(path)
        e2e.append(f"| {path.name} | {wall:.1f} | {mb:.0f} | {rc} | {ld:.1f} |")
    lines += ["", "exact peak MB: the process's peak RSS right after exact_pores (imports and "
              "the packing included). Pixel reference: find_pores, 8 neighbours, count pixels, "
              "in the same process after it.", "",
              "## End to end", "",
              "`fracpack pores <packing> --exact --threads 1 --out pores.h5` (process start, "
              "imports, numba cache load, read, analysis, parameters, write).", "",
              "| packing | wall s | peak MB | exit | load |", "|---|---|---|---|---|"] + e2e
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    tmp = RESULTS.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(RESULTS)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
