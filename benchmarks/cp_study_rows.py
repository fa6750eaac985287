"""Table I and II rows of one study case from CP packings made outside the workflow (issue 23).

The study-size trials of bench_cp_tradeoff.py (written by its ``--export``) are read by the
workflow's own analysis stages, with the case's options from configs/paper.yaml as the
workflow's rules pass them: ``fracpack structure`` (the case's structure block), ``average``
(its fit ranges), ``table``, ``pores`` (exact, and the scene's pixel reading),
``pores-summary`` and ``pores-table``. Outputs that exist are kept (a rerun adds packings).

    python benchmarks/cp_study_rows.py OUT CASE PACKING.h5 ...

writes OUT/exponents.* (Table I's row), OUT/pores-exact.* and OUT/pores-pixels.* (Table II's
rows), and OUT/<packing>/ with each packing's curves and pores.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

from fracpack.scene import read_scene

PAPER = Path(__file__).resolve().parents[1] / "configs" / "paper.yaml"


def fracpack(*argv, out: Path) -> Path:
    """Run ``fracpack ARGV --out OUT``."""
    subprocess.run(["fracpack", *map(str, argv), "--out", str(out), "--no-progress"],
                   check=True)
    return out


def stage(*argv, out: Path) -> Path:
    """Run ``fracpack ARGV --out OUT`` unless OUT exists."""
    return out if out.exists() else fracpack(*argv, out=out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", type=Path, help="output directory")
    p.add_argument("case", help="a cp or dtcp case id of configs/paper.yaml")
    p.add_argument("packings", type=Path, nargs="+", help="its CP packings (.h5)")
    args = p.parse_args(argv)
    scene = read_scene(yaml.safe_load(PAPER.read_text()))
    if args.case not in scene.cases:
        p.error(f"case: {args.case!r} is not a case of {PAPER}; one of {sorted(scene.cases)}")
    case = scene.cases[args.case]
    readings = {"exact": ["--exact"], "pixels": shlex.split(scene.pores.to_argv())}
    curves, pores = [], {name: [] for name in readings}
    for packing in args.packings:
        trial = args.out / packing.stem
        trial.mkdir(parents=True, exist_ok=True)
        curves.append(stage("structure", packing, *shlex.split(case.structure.to_argv()),
                            out=trial / "curves.h5"))
        for name, options in readings.items():
            pores[name].append(stage("pores", packing, *options, out=trial / f"pores-{name}.h5"))
    # the averages and tables always follow the packings given
    averaged = fracpack("average", *curves, "--case", args.case,
                        *shlex.split(case.fit.to_argv(prefix="fit-")),
                        out=args.out / "curves.h5")
    fracpack("table", averaged, out=args.out / "exponents")
    for name, files in pores.items():
        summary = fracpack("pores-summary", *files, "--packings", *args.packings,
                           "--case", args.case, out=args.out / f"pores-{name}-summary.h5")
        fracpack("pores-table", summary, "--alpha", args.out / "exponents.csv",
                 out=args.out / f"pores-{name}")
    for stem in ("exponents", "pores-exact", "pores-pixels"):
        print((args.out / f"{stem}.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
