"""GAP at R/a 1575 cut at a construction depth: N, phi, alpha and D_f of each reading
(docs/results.md section 4, "Exponents of each window reading").

The strip is generated to the cut-off R/1575 (fracpack.gap.generate_strip), then only the
circles of breadth-first level <= L are kept and the default window cut from them
(wholly inside, side 1, centred); L = all is the packing `fracpack pack gap --ratio 1575`
makes. Each packing's curves are made by `fracpack structure --sigma-r 0.25` and its
exponents by `fracpack average` and `fracpack table` over the study's gap-1575 fit ranges, one packing each.

    python benchmarks/gap_depth_readings.py --work DIR [--levels 4 5 6 7]
"""

import argparse
import subprocess
from pathlib import Path

import numpy as np
import pandas

from fracpack import gap
from fracpack.io.layouts import write_packing

RATIO = 1575.0
FIT_Q, FIT_R = (15.2, 85.1), (0.00397, 0.0366)      # the study's gap-1575 ranges (Table I)


def sh(*cmd):
    subprocess.run([str(c) for c in cmd], check=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--work", type=Path, required=True)
    p.add_argument("--levels", type=int, nargs="*", default=[4, 5, 6, 7])
    args = p.parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    full = gap.gap_packing(RATIO)
    strip = gap.generate_strip(full.attrs["r_min_strip"])
    print(f"levels in the strip: {int(strip.level.min())}-{int(strip.level.max())}")
    print("| levels kept | N | phi | alpha | D_f |")
    print("|---|---|---|---|---|")
    for lev in [*args.levels, None]:
        if lev is None:
            packing, name = full, "all"
        else:
            keep = strip.level <= lev
            sub = gap.StripPacking(x=strip.x[keep], y=strip.y[keep], r=strip.r[keep],
                                   level=strip.level[keep], geometry=strip.geometry,
                                   r_min=strip.r_min)
            pos, rad = gap.cut_window(sub, gap.Window(), full.attrs["r_min_strip"])
            packing = type(full)(positions=pos, radii=rad, attrs=dict(full.attrs))
            name = f"<= {lev}"
        d = args.work / f"levels-{'all' if lev is None else lev}"
        (d / "case").mkdir(parents=True, exist_ok=True)
        write_packing(d / "packing.h5", packing)
        sh("fracpack", "structure", d / "packing.h5", "--sigma-r", "0.25", "--out",
           d / "curves.h5", "--no-progress")
        sh("fracpack", "average", d / "curves.h5", "--fit-q", *FIT_Q, "--fit-r", *FIT_R,
           "--out", d / "case" / "curves.h5", "--no-progress")
        sh("fracpack", "table", d / "case" / "curves.h5", "--out", d / "exponents",
           "--no-progress")
        a = pandas.read_csv(d / "exponents.csv").iloc[0]
        print(f"| {name} | {len(packing.radii)} | {np.pi * np.sum(packing.radii ** 2):.4f} | "
              f"{a['alpha']:.3f} ± {a['alpha_err']:.3f} | {a['D_f']:.3f} ± {a['D_f_err']:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
