"""Speed, memory and convergence of the pore analysis -> benchmarks/results/pores.md.

    nice -n 10 python benchmarks/bench_pores.py [--packing p.h5] [--pixels 4096 8192 16384]
                                               [--skip-convergence] [--only-zero-convergence]

The packing defaults to a dt-292-like one (`fracpack pack dt --D 1.5 --N 125000
--ratio 292 --bc periodic --phi 0.955 --seed 7`), made if absent. Every
measurement runs in a fresh subprocess that reports its own peak RSS, with
numba's cache warm (a small call first), so times are compute, not compile.

References run in the same script: scipy.ndimage.distance_transform_cdt
(chessboard, int32 output; plus a 3x3 maximum filter for the local maxima)
and distance_transform_edt (Euclidean, float64) where they fit. PoreSpy's
local thickness is not run: installing it pulls about 30 packages (vtk,
pyvista, dask, scikit-image) into the shared environment.

The convergence part compares the pixel pores at P = 2048 ... 16384 with the
exact continuum pores (fracpack.pores.exact_pores) on the same packing; a
second, smaller group does the same with walls, on a zero-BC DT packing
(N = 20000, R/a = 100, phi = 0.90, P = 2048 ... 8192).
`--only-zero-convergence` reruns just that group and replaces its section in
an existing results file, leaving the other sections as they are.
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
RESULTS = HERE / "results" / "pores.md"

CHILD = r"""
import json, resource, sys, time
import numpy as np
from fracpack import pores
from fracpack.io.layouts import read_packing
task, path, P = sys.argv[1], sys.argv[2], int(sys.argv[3])
pk = read_packing(path)
pos, rad, bc = pk.positions, pk.radii, pk.bc
pores.find_pores(pos[:50], rad[:50] * 0.1, bc, 64)          # warm the numba cache
out = {}
t0 = time.perf_counter()
if task == "fracpack":
    eight = True
    dt = np.full((P, P), 65535, dtype=np.uint16)
    pores._raster_kernel(dt, pos, rad, bc == "periodic")
    t1 = time.perf_counter()
    pores._transform_checked(dt, eight, bc)
    t2 = time.perf_counter()
    ys, xs, ns = pores._local_maxima(dt, eight, bc == "periodic")
    t3 = time.perf_counter()
    out.update(raster=t1 - t0, transform=t2 - t1, maxima=t3 - t2, K=int(len(ns)))
elif task == "fracpack_islands":
    ps = pores.find_pores(pos, rad, bc, P, 8, "islands")
    out.update(K=int(len(ps.radii)))
elif task in ("scipy_cdt", "scipy_edt"):
    from scipy import ndimage
    img = pores.rasterize(pos, rad, P, bc)
    t1 = time.perf_counter()
    if task == "scipy_cdt":
        dt = ndimage.distance_transform_cdt(img, metric="chessboard")
    else:
        dt = ndimage.distance_transform_edt(img)
    t2 = time.perf_counter()
    mx = (ndimage.maximum_filter(dt, size=3, mode="wrap") == dt) & (dt > 0)
    K = int(np.count_nonzero(mx))
    t3 = time.perf_counter()
    out.update(raster=t1 - t0, transform=t2 - t1, maxima=t3 - t2, K=K)
out["total"] = time.perf_counter() - t0
out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""


def child(task, path, P):
    res = subprocess.run([sys.executable, "-c", CHILD, task, str(path), str(P)],
                         capture_output=True, text=True)
    if res.returncode:
        return {"error": res.stderr.strip().splitlines()[-1] if res.stderr else "failed"}
    return json.loads(res.stdout.strip().splitlines()[-1])


def end_to_end(path, P, out):
    """`fracpack pores` as a user runs it: wall time and the child's peak RSS."""
    code = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
            "r = subprocess.run(sys.argv[1:], capture_output=True); "
            "print(time.perf_counter() - t, r.returncode, "
            "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
    res = subprocess.run([sys.executable, "-c", code, "fracpack", "pores", str(path),
                          "--pixels", str(P), "--out", str(out), "--no-progress"],
                         capture_output=True, text=True)
    wall, rc, mb = res.stdout.split()
    return float(wall), int(rc), float(mb)


def load():
    return os.getloadavg()[0]


def speed_section(path, pixels):
    lines = ["## Speed and peak memory", "",
             f"Packing: `{path.name}`. Load average before each run in the last column "
             "(2 cores shared with other jobs: timings are noisy).", "",
             "| P | method | raster s | transform s | maxima s | total s | peak MB | K | ratio "
             "| load |", "|---|---|---|---|---|---|---|---|---|---|"]
    for P in pixels:
        ref_total = None
        for task in ("fracpack", "fracpack_islands", "scipy_cdt", "scipy_edt"):
            if task == "scipy_edt" and P > 8192:
                lines.append(f"| {P} | {task} | | | | not run: float64 map + feature arrays "
                             f"(~{P * P * 16 / 2**30:.0f} GiB) | | | | |")
                continue
            ld = load()
            r = child(task, path, P)
            if "error" in r:
                lines.append(f"| {P} | {task} | error: {r['error']} | | | | | | | {ld:.1f} |")
                continue
            if task == "fracpack":
                ref_total = r["total"]
            ratio = r["total"] / ref_total if ref_total else float("nan")
            f = lambda k: f"{r[k]:.2f}" if k in r else ""  # noqa: E731
            lines.append(f"| {P} | {task} | {f('raster')} | {f('transform')} | {f('maxima')} | "
                         f"{r['total']:.2f} | {r['peak_mb']:.0f} | {r['K']} | {ratio:.2f} | "
                         f"{ld:.1f} |")
            print(lines[-1], flush=True)
    lines += ["", "ratio: total time / fracpack's at the same P. fracpack: uint16 map "
              "rasterised in place, two-pass chamfer (periodic: repeated until stable), "
              "local maxima by rows; scipy: uint8 image, int32 (cdt) or float64 (edt) "
              "map, maximum filter. scipy cdt ignores the periodic wrap (speed reference "
              "only); edt is the Euclidean transform, another quantity."]
    return lines


def e2e_section(path, P):
    ld = load()
    wall, rc, mb = end_to_end(path, P, Path("/tmp") / f"bench-pores-{os.getpid()}.h5")
    Path(f"/tmp/bench-pores-{os.getpid()}.h5").unlink(missing_ok=True)
    ok = "yes" if rc == 0 and wall < 60 and mb < 4096 else "no"
    return ["## End to end", "",
            f"`fracpack pores {path.name} --pixels {P} --out pores.h5` (process start, imports, "
            f"numba cache load, read, analysis, write): **{wall:.1f} s, peak {mb:.0f} MB** "
            f"(exit {rc}; load {ld:.1f}). Bar (< 60 s, < 4 GB): {ok}."]


def convergence_section(path, pixels, title="Convergence: pixels vs the exact continuum pores"):
    import numpy as np
    from scipy.spatial import cKDTree

    from fracpack import pores
    from fracpack.io.layouts import read_packing

    pk = read_packing(path)
    t = time.perf_counter()
    ex = pores.exact_pores(pk.positions, pk.radii, pk.bc)
    t_exact = time.perf_counter() - t
    c, rho = ex.pores()
    exact_set = pores.pore_set(c, rho, pk.radii, bc=pk.bc, reading="exact")
    a = pk.radii.min()
    rows = [("exact", "", exact_set, None)]
    for P in pixels:
        for nb, count in ((8, "pixels"), (8, "islands"), (4, "pixels")):
            ps = pores.find_pores(pk.positions, pk.radii, pk.bc, P, nb, count)
            ratio = None
            if count == "pixels":
                # the largest pixel pore near each exact pore of >= 5 pixels
                big = rho * P >= 5
                tree = cKDTree(ps.centers, boxsize=1.0 if pk.bc == "periodic" else None)
                near = tree.query_ball_point(c[big], 0.5 * rho[big] + 2.0 / P)
                ratio = np.array([ps.radii[i].max() / r if i else np.nan
                                  for i, r in zip(near, rho[big])])
            rows.append((f"{P}", f"{nb}/{count}", ps, ratio))
            print(P, nb, count, len(ps.radii), flush=True)
    rule = "2N" if pk.bc == "periodic" else "2N + 2"
    lines = [f"## {title}", "",
             f"Packing: `{path.name}`, bc {pk.bc}, N = {pk.N}, R/a = {pk.radii.max() / a:.4g}. "
             f"Exact pores: {len(ex.radii)} empty tangent circles ({rule} = {ex.expected}, "
             f"complete: {ex.complete}), {len(rho)} local maxima, {t_exact:.1f} s "
             f"(load {load():.1f}). "
             "Fits with the default ranges (D_p: a to the 10th largest pore; D_c: a to R).", "",
             "| P | nbhd/count | K | F_p | S_pcov | N_p(d)/1e3 | <r>_p/d | S_d | D_p | D_c "
             "| r_pix/rho (median, 5-95%) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for P, mode, ps, ratio in rows:
        par = pores.pore_parameters(ps, pk.radii)
        rtxt = ""
        if ratio is not None and np.isfinite(ratio).any():
            q = np.nanpercentile(ratio, [50, 5, 95])
            rtxt = f"{q[0]:.3f} ({q[1]:.3f}-{q[2]:.3f}), n={np.isfinite(ratio).sum()}"
        lines.append(f"| {P} | {mode} | {par['K']} | {par['F_p']:.4g} | {par['S_pcov']:.4g} | "
                     f"{par['Np_d'] / 1e3:.4g} | {par['mean_rp_over_d']:.4g} | {par['S_d']:.4g} | "
                     f"{par['D_p']:.3f} | {par['D_c']:.3f} | {rtxt} |")
    lines += ["", f"d/a = {exact_set.d / a:.4g}, 1 - phi = {1 - exact_set.phi:.4g}. "
              "r_pix/rho: the largest pixel pore within rho/2 + 2 pixels of each exact pore of "
              "radius rho >= 5 pixels, over rho. The chessboard (8) value lies between 1/sqrt(2) "
              "and 1 times the Euclidean one, city-block (4) between 1 and sqrt(2): the pixel "
              "radii converge to those metrics' pores, not to the Euclidean ones."]
    if pk.bc == "zero":
        lines[-1] += (" Walls: the exact clearance is measured to the wall lines, the pixel "
                      "transform to the mass pixel centres half a pixel beyond them.")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packing", type=Path,
                    default=Path(tempfile.gettempdir()) / "fracpack-bench-dt292-periodic.h5")
    ap.add_argument("--pixels", type=int, nargs="+", default=[4096, 8192, 16384])
    ap.add_argument("--convergence-pixels", type=int, nargs="+",
                    default=[2048, 4096, 8192, 16384])
    ap.add_argument("--skip-convergence", action="store_true")
    ap.add_argument("--zero-packing", type=Path,
                    default=Path(tempfile.gettempdir()) / "fracpack-bench-dt100-zero.h5")
    ap.add_argument("--zero-pixels", type=int, nargs="+", default=[2048, 4096, 8192])
    ap.add_argument("--only-zero-convergence", action="store_true",
                    help="rerun only the zero-BC convergence group and splice it into the "
                         "existing results file")
    args = ap.parse_args()
    if not args.zero_packing.exists():
        subprocess.run(["fracpack", "pack", "dt", "--D", "1.5", "--N", "20000", "--ratio", "100",
                        "--bc", "zero", "--phi", "0.90", "--seed", "1", "--out",
                        str(args.zero_packing), "--no-gsd", "--no-progress"], check=True)
    zero = convergence_section(args.zero_packing, args.zero_pixels,
                               ZERO_TITLE) if not args.skip_convergence else []
    if args.only_zero_convergence:
        run = f"Run on its own: `{' '.join(sys.argv)}` ({os.cpu_count()} cores, shared)."
        lines = splice(RESULTS.read_text().split("\n"), zero[:2] + [run, ""] + zero[2:])
    else:
        if not args.packing.exists():
            subprocess.run(["fracpack", "pack", "dt", "--D", "1.5", "--N", "125000", "--ratio",
                            "292", "--bc", "periodic", "--phi", "0.955", "--seed", "7", "--out",
                            str(args.packing), "--no-gsd", "--no-progress"], check=True)
        lines = ["# Pore analysis benchmark", "",
                 f"Machine: {os.cpu_count()} cores, shared; `{' '.join(sys.argv)}`.", ""]
        lines += speed_section(args.packing, args.pixels) + [""]
        lines += e2e_section(args.packing, max(args.pixels)) + [""]
        if not args.skip_convergence:
            lines += convergence_section(args.packing, args.convergence_pixels) + [""]
            lines += zero + [""]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(lines))
    print("\n".join(lines))


ZERO_TITLE = "Convergence with walls (zero BC)"


def splice(old, section):
    """``old`` lines with the zero-BC section replaced by ``section`` (appended if absent)."""
    head = f"## {ZERO_TITLE}"
    if head in old:
        i = old.index(head)
        j = next((k for k in range(i + 1, len(old)) if old[k].startswith("## ")), len(old))
        old = old[:i] + old[j:]
    while old and not old[-1].strip():
        old = old[:-1]
    return old + [""] + section + [""]


if __name__ == "__main__":
    main()
