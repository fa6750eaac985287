"""A committed store of a long scene's per-trial curves, so that its run continues on another
machine (a fresh clone) where the last one stopped. No physics here.

A sweep of hundreds of packings outlives the machine it started on when that machine's
disk does not outlive a session (the development sessions here). What a sweep's tables need
of a trial is its ``curves.h5`` (30 kB; the packing is 3 MB), so the store keeps those, with
the jobs' benchmark files (their CPU seconds), under ``STORE/<case>/trial-<k>/``, keyed by
case id and trial: trial k of a case is the same packing whatever the config's trial count,
so a 3-trial and a 10-trial config share a store.

    python scripts/trial_store.py save    --config C --store S   # results -> store
    python scripts/trial_store.py restore --config C --store S   # store -> results
    python scripts/trial_store.py missing --config C --store S   # the trials still to make
    python scripts/trial_store.py sweep-outputs --config C --store S  # the sweeps' tables, figures

``scripts/long-scene.sh`` runs a scene through the store: restore, make the missing trials
in batches (saving after each), then the tables and figures from the stored curves alone.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

from fracpack import configfile, scene as fscene

#: the per-trial files kept: the trial's curves and its jobs' benchmark files
KEPT = ("curves.h5",)
BENCHMARK_RULES = ("dt", "cp_start", "cp", "gap", "structure")


def read(config: Path) -> fscene.Scene:
    """The scene of one config file, checked as the workflow checks it; one with pores is
    refused (the store keeps curves, so the pore tables could not be made from it)."""
    cfg = configfile.numbers_from_yaml(configfile.check_config_file(config))
    scene = fscene.read_scene(cfg, default_results=fscene.default_results([str(config)]))
    if scene.pore_case_ids():
        raise SystemExit(f"{config}: cases {', '.join(scene.pore_case_ids()[:3])} have pores; "
                         "the trial store keeps curves only (run this scene with snakemake)")
    return scene


def trials(scene: fscene.Scene):
    """(case id, trial) of every trial of the scene's cases, trial by trial (trial 0 of every
    case first), so that a run cut short has the first trials of every point."""
    return sorted(((cid, k) for cid in scene.cases for k in range(scene.n_trials(cid))),
                  key=lambda ck: (ck[1], list(scene.cases).index(ck[0])))


def files(results: Path, cid: str, k: int) -> dict[Path, Path]:
    """A trial's kept files: results path -> path under its store folder."""
    out = {results / cid / f"trial-{k}" / name: Path(name) for name in KEPT}
    for rule in BENCHMARK_RULES:
        out[results / "benchmarks" / rule / cid / f"trial-{k}.tsv"] = Path(f"benchmark-{rule}.tsv")
    return out


def copy(src: Path, dst: Path) -> None:
    """``src`` to ``dst`` under a temporary name, then renamed: never half a file."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copy2(src, tmp)
    tmp.replace(dst)


def save(scene, store: Path) -> int:
    """Copy every finished trial (its curves exist: fracpack writes them whole) that the store
    lacks to the store; MANIFEST.json names the commit that made each."""
    results = Path(scene.results)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    manifest = store / "MANIFEST.json"
    made_by = json.loads(manifest.read_text()) if manifest.exists() else {}
    saved = 0
    for cid, k in trials(scene):
        folder = store / cid / f"trial-{k}"
        if not (results / cid / f"trial-{k}" / "curves.h5").exists() \
                or (folder / "curves.h5").exists():
            continue
        for src, name in files(results, cid, k).items():
            if src.exists():
                copy(src, folder / name)
        made_by[f"{cid}/trial-{k}"] = commit
        saved += 1
    if saved:
        tmp = manifest.with_name(manifest.name + ".tmp")
        tmp.write_text(json.dumps(made_by, indent=1, sort_keys=True) + "\n")
        tmp.replace(manifest)
    return saved


def restore(scene, store: Path) -> int:
    """Copy the store's trials of this scene into its results (what is there is kept)."""
    results, restored = Path(scene.results), 0
    for cid, k in trials(scene):
        folder = store / cid / f"trial-{k}"
        if not (folder / "curves.h5").exists():
            continue
        for dst, name in files(results, cid, k).items():
            if (folder / name).exists() and not dst.exists():
                copy(folder / name, dst)
        restored += 1
    return restored


def missing(scene, store: Path) -> list[str]:
    """The curves files of the trials neither the store nor the results hold."""
    results = Path(scene.results)
    return [str(results / cid / f"trial-{k}" / "curves.h5") for cid, k in trials(scene)
            if not (store / cid / f"trial-{k}" / "curves.h5").exists()
            and not (results / cid / f"trial-{k}" / "curves.h5").exists()]


def sweep_outputs(scene) -> list[str]:
    """The sweeps' tables and figures (what the stored curves alone make)."""
    return [f"{scene.results}/{kind}/sweep-{name}.{ext}" for name in scene.sweeps
            for kind, ext in (("tables", "csv"), ("figures", "png"))]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("action", choices=("save", "restore", "missing", "sweep-outputs"))
    p.add_argument("--config", type=Path, required=True, help="the scene's config file")
    p.add_argument("--store", type=Path, required=True, help="the store's folder")
    args = p.parse_args(argv)
    scene = read(args.config)
    if args.action in ("missing", "sweep-outputs"):
        paths = missing(scene, args.store) if args.action == "missing" else sweep_outputs(scene)
        for path in paths:
            print(path)
    elif args.action == "save":
        print(f"saved {save(scene, args.store)} trials to {args.store}", file=sys.stderr)
    else:
        print(f"restored {restore(scene, args.store)} trials into {scene.results}",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
