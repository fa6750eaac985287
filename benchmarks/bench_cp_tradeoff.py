"""CP run time against error (issue 23): which of the CP settings' savings keep the physics.

Every setting runs on the same DT starts (phi 0.66, periodic; the starts of
configs/cp-292-n10k.yaml and one R/a = 100 case). One LAMMPS trajectory per *run*
(timestep, stop measure, barostat, neighbour skin) writes a snapshot of the state each time
its stop criterion is first met for a kinetic-energy threshold of THRESHOLDS, tightest last;
a *setting* is a run and a threshold. The first-hit steps of one stop measure are nested
(KE < 1e-7 implies KE < 1e-6), so the snapshots of one trajectory are the final states of
the runs that would have stopped there: each later threshold continues the same trajectory
with a new ``run ... upto`` (LAMMPS rebuilds its neighbour lists between runs, a change at
rounding level, like a resume; cp.py's docstring measures its effect on the run length).

Cost: steps to the snapshot and CPU seconds (the LAMMPS child's CPU time, read from /proc
every SAMPLE_EVERY s beside the thermo table's last step: :func:`cpu_to` says how the
segments run before those samples share theirs out). Error: phi, alpha and D_f (fit ranges
of the study's cp-292 case as fractions of the log range, the same fractions at every R/a), and the
exact-pore S_pcov and D_c, each as the difference from the reference setting on the same
start (dt_fraction 1/50, KE < 1e-9), against the spread between starts of the reference.

    python benchmarks/bench_cp_tradeoff.py --runs DIR --run          # run what is left, resumably
    python benchmarks/bench_cp_tradeoff.py --table benchmarks/results/cp-tradeoff.md  # from the ledger

Runs are resumable: LAMMPS writes restart files every RESTART_EVERY steps and an interrupted
run resumes from the newest complete one when ``--run`` is given again; finished snapshots
are kept. One LAMMPS process at a time (one core).

What outlives the runs directory is the ledger (``--ledger``, by default
benchmarks/results/cp-tradeoff-runs.jsonl, committed): a finished trajectory's four settings
are measured at once and appended there, one JSON line each, with one line that closes the
trajectory. ``--run`` skips what the ledger holds and ``--table`` reads it, so a fresh clone
continues the measurement where the last committed ledger ends (the development machine's
disk does not outlive a session).

A trajectory longer than a session (N = 125000: several CPU-hours) is carried over:
stop the worker (SIGTERM: it records its CPU time) and ``--carry`` packs each unfinished
trajectory's newest restart file, thermo, log and state into
benchmarks/results/cp-tradeoff-carry/<case>-<start>-<run>.tar.xz (3.6 MB at N = 125000);
commit it, and ``--run`` on a fresh clone unpacks it and resumes from that restart file.
The carry file is removed once its trajectory is in the ledger.

    python benchmarks/bench_cp_tradeoff.py --runs DIR --carry   # after stopping the worker

A finished trajectory's snapshot is also a CP packing: ``--export CASE:START:RUN:KE OUT.h5``
writes it as the CP stage would have stored the final state of a run with that setting and
stop (its checks, attributes and layout, :func:`fracpack.cp.run.final_packing`), for the
workflow's analysis stages.
"""

from __future__ import annotations

import argparse
import fcntl
import functools
import hashlib
import json
import math
import os
import re
import resource
import shlex
import subprocess
import sys
import tarfile
import threading
import time
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from fracpack.cp.checks import granular_pressure
from fracpack.cp.parse import read_dump, read_thermo
from fracpack.cp.process import lammps_command, run_lammps
from fracpack.cp.render import (DATA_NAME, INPUT_NAME, LOG_NAME, THERMO_NAME, data_text,
                                render_input)
from fracpack.cp.restart import restart_files, truncate_thermo
from fracpack.cp.run import final_packing
from fracpack.errors import CPError, CPInterrupted
from fracpack.geometry import contact_pairs
from fracpack.io.layouts import read_packing, write_packing
from fracpack.packing import Packing, overlap_bounds
from fracpack.settings import CPParams

#: kinetic-energy thresholds (kn a^2 per disk) at which each trajectory leaves a snapshot
THRESHOLDS = (1e-6, 1e-7, 1e-8, 1e-9)
RESTART_EVERY = int(os.environ.get("CP_TRADEOFF_RESTART_EVERY", 20_000))
#: seconds between two readings of the LAMMPS processes' CPU time and the step they reached
SAMPLE_EVERY = 20.0
#: an invocation whose loop times add up to more than this many times its CPU time was
#: paused (SIGSTOP) or shared its core: its loop times do not say where its CPU time went
#: (every run of the queue has one rank of one thread, so CPU time is at most wall time)
PAUSED = 1.15
D = 1.5
PHI_START = 0.66
#: the study's cp-292 fit ranges (q R, r / R) as fractions of the log ranges 2 pi/R..2 pi/a
#: and a..R, so that R/a = 100 gets the same shape
FIT_Q_292 = (6.74, 114.65)
FIT_R_292 = (0.0101, 0.148)


def fit_ranges(ratio: float):
    """The cp-292 fit ranges moved to ``ratio`` at the same fractions of the log ranges."""
    lq = math.log(292.0)
    fq = [math.log(q / (2 * math.pi)) / lq for q in FIT_Q_292]
    fr = [math.log(r * 292.0) / lq for r in FIT_R_292]
    lr = math.log(ratio)
    return ([2 * math.pi * math.exp(f * lr) for f in fq], [math.exp(f * lr) / ratio for f in fr])


#: the study's cases
PAPER = Path(__file__).resolve().parents[1] / "configs" / "paper.yaml"


class Case(NamedTuple):
    """Where a case's starts come from and how its snapshots are read."""
    dt_argv: Callable[[int], list]   #: trial k -> the `fracpack pack dt` options of start k
    fit: tuple                       #: (qR range, r/R range) of alpha and D_f
    structure: tuple = ()            #: `fracpack structure` options beyond the defaults
    protocol: str = "cp"             #: the protocol the exported packing is stored as


def own_case(n: int, m: int, seed: int) -> Case:
    """A start set of this benchmark: D, phi 0.66, periodic, the boxes sampler (the sampler
    of the first starts' bits), the cp-292 fit ranges moved to its R/a."""
    return Case(lambda k: ["--D", D, "--N", n, "--m", m, "--bc", "periodic", "--phi",
                           PHI_START, "--seed", seed, "--trial", k, "--sampler", "boxes"],
                fit_ranges((n // m) ** (1 / D)))


@functools.cache
def study_case(case_id: str) -> Case:
    """A study case of configs/paper.yaml as the workflow runs it: its own DT start options
    (trial k), fit ranges, structure options and stored protocol (read once a process)."""
    import yaml

    from fracpack.packing import STORED_PROTOCOL
    from fracpack.scene import read_scene

    case = read_scene(yaml.safe_load(PAPER.read_text())).cases[case_id]
    return Case(lambda k: shlex.split(case.dt_argv(k)), (case.fit.q, case.fit.r),
                tuple(shlex.split(case.structure.to_argv())), STORED_PROTOCOL[case.protocol])


#: case id -> its Case: the starts are `fracpack pack dt ... --trial k`
CASES = {"R292": lambda: own_case(9980, 2, 2921), "R100": lambda: own_case(10000, 10, 2921),
         # the study's size (configs/paper.yaml cp-292: m = 25, seed 1001), the start set of
         # its first trial (`--only R292N125k:0:dt8-skin2`; the boxes sampler, as that trial's)
         "R292N125k": lambda: own_case(125000, 25, 1001),
         # the study's other CP rows at its N, the workflow's own starts; with --only
         "R292N125kDT": lambda: study_case("dtcp-292"),
         "R1575N125k": lambda: study_case("cp-1575"),
         "D17R292N124k": lambda: study_case("cp-d17-292"),
         "D19R292N145k": lambda: study_case("cp-d19-292"),
         # a seconds-long check of the machinery, not in QUEUE
         "T21": lambda: own_case(500, 5, 7)}
STARTS = (0, 1, 2)
#: further starts for the second reading (the bias over starts), on the reference, t_c/8
#: and (R100) the default: three starts leave a bias of one 20-trial standard error unresolved
BIAS_STARTS = (3, 4, 5)
#: run id -> CPParams overrides; the reference is dt50
RUNS = {
    "dt50": {"dt_fraction": 1 / 50},
    "dt25": {"dt_fraction": 1 / 25},
    "dt12": {"dt_fraction": 1 / 12},
    "dt8": {"dt_fraction": 1 / 8},
    "dt8.1": {"dt_fraction": 1 / 8.1},     # the step twin of dt8 (TWINS)
    "dt6": {"dt_fraction": 1 / 6},
    "dt8-contacts": {"dt_fraction": 1 / 8, "stop_on": "contacts"},
    "dt8-pm20": {"dt_fraction": 1 / 8, "pdamp": 20.0},
    "dt8-pm1.25": {"dt_fraction": 1 / 8, "pdamp": 1.25},
    "dt8-skin0.2": {"dt_fraction": 1 / 8, "skin": 0.2},
    # the skin changes the forces at rounding level only; at N = 124750 the neighbour builds
    # are 71% of a compression step at skin 0.5 (benchmarks/results/cp-skin.md)
    "dt8-skin2": {"dt_fraction": 1 / 8, "skin": 2.0},
    "dt100": {"dt_fraction": 1 / 100},
}
REFERENCE = ("dt50", 1e-9)

#: the order runs are made in: the cheapest candidate on every start first, and the same
#: with the larger skin (its cost against dt8's on the same start needs no reference), then
#: the default and the reference start by start, so that every finished block already
#: answers something; then the reference's own check at half its timestep (on the cheaper
#: case), and dt8's step twin, the floor of trajectories that part from the first step;
#: then the bias starts of R100, where a start's final state scatters
#: under a rerun by half the spread between starts or more (the rerun floor of --table), so
#: that a bias reading needs the most starts there, and they are cheapest (with the default
#: and the larger skin: the fallback and the candidate of the study-size trial); then the
#: candidates that may be cheaper than dt8 (and dt12), R292's bias starts, and last the
#: axes that only fill in the table
_BOTH = ("R100", "R292")
QUEUE = ([(c, k, "dt8") for k in STARTS for c in _BOTH]
         + [(c, k, "dt8-skin2") for k in STARTS for c in _BOTH]
         + [(c, k, r) for k in STARTS for r in ("dt25", "dt50") for c in _BOTH]
         # the reference against half its timestep, once, on the cheaper case
         + [("R100", 0, "dt100")]
         # dt8's step twin: is a rerun's scatter larger when the trajectories part from the
         # first step (as those of two timesteps do) than when they share the compression?
         + [(c, k, "dt8.1") for c in ("R292", "R100") for k in STARTS]
         + [("R100", k, r) for k in BIAS_STARTS for r in ("dt8", "dt8-skin2", "dt25", "dt50")]
         + [(c, k, r) for r in ("dt6", "dt8-contacts", "dt12") for k in STARTS for c in _BOTH]
         + [("R292", k, r) for k in BIAS_STARTS for r in ("dt8", "dt50")]
         + [(c, k, r) for r in ("dt8-pm20", "dt8-pm1.25", "dt8-skin0.2") for k in STARTS
            for c in _BOTH]
         # the same on R292 (about 10000 CPU s), where R292 start 2's reference ended up to
         # 0.023 from the other timesteps' alpha on the same start
         + [("R292", 0, "dt100")])
LEDGER = Path(__file__).resolve().parent / "results" / "cp-tradeoff-runs.jsonl"
CARRY = Path(__file__).resolve().parent / "results" / "cp-tradeoff-carry"
#: what a carried trajectory keeps besides its newest restart file (and that file's hash)
CARRIED = ("state.json", THERMO_NAME, LOG_NAME)
#: the choice: phi within this of the reference; the other errors below half the spread
PHI_TOL = 1e-3
#: the second reading's scale: the standard error of a mean over the study's 20 trials
TRIAL_MEAN = 20


def sh(*cmd):
    subprocess.run([str(c) for c in cmd], check=True)


def start_file(runs: Path, case: str, k: int) -> Path:
    path = runs / case / f"start-{k}.h5"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        sh("fracpack", "pack", "dt", *CASES[case]().dt_argv(k), "--out", path, "--no-gsd",
           "--no-progress")
    return path


def snapshot_name(t: float) -> str:
    return f"snap-{t:.0e}.dump"


def snapshot_input(text: str, params: CPParams, done: set) -> str:
    """The rendered input with its one stop and run replaced by one run per threshold."""
    head = text[:text.index("fix             stop all halt")]
    restart = next(line for line in text.splitlines() if line.startswith(("restart ", "# no restart")))
    head += restart + "\n"
    measure = "ke_all" if params.stop_on == "all" else "ke_contact"
    body = []
    for t in THRESHOLDS:
        name = snapshot_name(t)
        if name in done:
            continue
        tag = f"{t:.0e}".replace("-", "m")
        body += [f"variable        done_{tag} equal (v_{measure}<{t:.10g})&&(v_prel<"
                 f"{params.pressure_tol:.10g})",
                 f"fix             stop all halt {params.check_every} v_done_{tag} == 1 "
                 "error continue",
                 f"run             {params.max_steps} upto",
                 f"write_dump      all custom {name} id radius mass x y vx vy modify sort id "
                 "format float %.17g",
                 "unfix           stop"]
    return head + "\n".join(body) + "\n"


def lammps_cpu(wd: Path) -> float | None:
    """CPU seconds (user + system) so far of the LAMMPS processes working in ``wd`` (None
    where none is)."""
    where, total, found = str(wd.resolve()), 0.0, False
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            if "lmp" not in (proc / "comm").read_text() or os.readlink(proc / "cwd") != where:
                continue
            # the fields after the command's closing bracket: state is the first, utime and
            # stime the 12th and 13th (proc(5))
            fields = (proc / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:     # ended, or not ours to read
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        found = True
    return total if found else None


def sample_cpu(wd: Path, samples: list, stop: threading.Event) -> None:
    """Append (step, CPU s) to ``samples`` every SAMPLE_EVERY s until ``stop``: the thermo
    table's last step and the CPU time of the LAMMPS processes in ``wd`` read after it (so
    the CPU time is that step's or a little more; a step already sampled keeps its first,
    nearest reading). A paused process adds no CPU time, where the loop times of its log
    count the pause."""
    while not stop.wait(SAMPLE_EVERY):
        try:
            rows = read_thermo(wd / THERMO_NAME) if (wd / THERMO_NAME).exists() else []
        except ValueError:  # a line being written: the next reading
            continue
        cpu = lammps_cpu(wd)
        if len(rows) and cpu is not None and (not samples or samples[-1][0] < rows[-1, 0]):
            samples.append((int(rows[-1, 0]), cpu))


def loop_times(log: Path) -> list[tuple[float, int]]:
    """(seconds, steps) of every ``run`` in a LAMMPS log."""
    text = log.read_text(errors="replace") if log.exists() else ""
    return [(float(s), int(n)) for s, n in
            re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", text)]


def read_ledger(ledger: Path) -> list[dict]:
    """The ledger's lines: settings' results (with a ``threshold``) and closed trajectories."""
    if not ledger.exists():
        return []
    return [json.loads(line) for line in ledger.read_text().splitlines() if line.strip()]


def append_ledger(ledger: Path, entries: list[dict]) -> None:
    """Add ``entries`` to the ledger (the whole file rewritten under a temporary name)."""
    lines = [json.dumps(e, sort_keys=True) for e in read_ledger(ledger) + entries]
    tmp = ledger.with_name(ledger.name + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(ledger)


def closed(ledger: Path) -> set[tuple[str, int, str]]:
    """The trajectories the ledger holds to their end."""
    return {(e["case"], e["start"], e["run"]) for e in read_ledger(ledger)
            if e.get("closed")}


def run_one(runs: Path, case: str, k: int, run: str, ledger: Path,
            carry_dir: Path = CARRY) -> None:
    """Make (or resume) the trajectory of ``run`` on start ``k`` of ``case`` and measure its
    settings into the ledger, unless the ledger holds it or another worker does (two
    workers may share a queue: each trajectory is locked while it runs)."""
    carried = carry_dir / f"{case}-{k}-{run}.tar.xz"
    if (case, k, run) in closed(ledger):
        carried.unlink(missing_ok=True)
        return
    wd = runs / case / f"start-{k}" / run
    if carried.exists() and not (wd / "state.json").exists():
        wd.mkdir(parents=True, exist_ok=True)
        with tarfile.open(carried) as tar:
            tar.extractall(wd, filter="data")
        print(f"{case} start {k} {run}: carried over from {carried.name}", flush=True)
    wd.mkdir(parents=True, exist_ok=True)
    with open(wd / "worker.lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(f"{case} start {k} {run}: another worker has it; skipped", flush=True)
            return
        _run_locked(runs, case, k, run, wd)
        if (case, k, run) not in closed(ledger):
            results = [r for t in THRESHOLDS if (r := analyse(runs, case, k, run, t))]
            state = json.loads((wd / "state.json").read_text())
            append_ledger(ledger, results + [{
                "case": case, "start": k, "run": run, "closed": True,
                "error": state.get("error"), "settings": RUNS[run],
                "segments": state["segments"]}])
            carried.unlink(missing_ok=True)


def carry(runs: Path, carry_dir: Path = CARRY) -> None:
    """Pack every unfinished trajectory's newest restart file, with its hash, thermo, log
    and state, into ``carry_dir`` (under a temporary name, then renamed)."""
    carry_dir.mkdir(parents=True, exist_ok=True)
    for state_path in sorted(runs.glob("*/start-*/*/state.json")):
        wd = state_path.parent
        state = json.loads(state_path.read_text())
        restarts = restart_files(wd)
        if state.get("finished") or not restarts:
            continue
        step, restart = restarts[0]
        case, k, run = wd.parent.parent.name, wd.parent.name.removeprefix("start-"), wd.name
        out = carry_dir / f"{case}-{k}-{run}.tar.xz"
        tmp = out.with_name(out.name + ".tmp")
        with tarfile.open(tmp, "w:xz") as tar:
            for path in [wd / n for n in CARRIED] + [restart, restart.with_name(
                    restart.name + ".sha256")]:
                if path.exists():
                    tar.add(path, arcname=path.name)
        tmp.replace(out)
        print(f"carried {case} start {k} {run} at step {step}: {out} "
              f"({out.stat().st_size / 1e6:.1f} MB)", flush=True)


def _run_locked(runs: Path, case: str, k: int, run: str, wd: Path) -> None:
    state_path = wd / "state.json"
    state = json.loads(state_path.read_text()) if state_path.exists() else {"segments": []}
    if state.get("finished"):
        return
    start = read_packing(start_file(runs, case, k))
    params = CPParams(restart_every=RESTART_EVERY, **RUNS[run])
    rad = np.asarray(start.radii)
    a = float(rad.min())
    ratio = float(rad.max() / a)
    data = data_text(np.mod(start.positions, 1.0) / a, rad / a, 1.0 / a)
    fresh = render_input(params, ratio)
    # the start and the run's settings (not the rendered text, which a new CPParams field
    # changes without changing the physics of these runs)
    fingerprint = hashlib.sha256((data + json.dumps([RUNS[run], RESTART_EVERY], sort_keys=True)
                                  ).encode()).hexdigest()
    if state.get("fingerprint") and state.get("key", fingerprint) != fingerprint:
        raise SystemExit(f"{wd}: made with other settings or another start; remove it")
    state["key"] = fingerprint
    done = {p.name for p in wd.glob("snap-*.dump")}
    restarts = restart_files(wd) if state.get("fingerprint") else []
    if restarts:
        step0, restart = restarts[0]
        truncate_thermo(wd / THERMO_NAME, step0)
        text = render_input(params, ratio, restart_file=restart.name)
        print(f"{case} start {k} {run}: resuming from step {step0}", flush=True)
    else:
        for p in wd.iterdir():
            if p.name.startswith(("restart.", "snap-")) or p.name in (THERMO_NAME, LOG_NAME):
                p.unlink()
        done = set()
        (wd / DATA_NAME).write_text(data)
        text = fresh
        state = {"segments": [], "fingerprint": fingerprint, "key": fingerprint}
        state_path.write_text(json.dumps(state))
        print(f"{case} start {k} {run}: starting", flush=True)
    (wd / INPUT_NAME).write_text(snapshot_input(text, params, done))
    cmd, env = lammps_command(params)
    first = int(restarts[0][0]) if restarts else 0
    if state["segments"] and state["segments"][-1]["cpu_s"] is None:
        # the last invocation died without recording (the session was killed): its steps
        # up to the restart this one resumes from are counted at the run's measured rate
        state["segments"][-1]["to_step"] = first
    state["segments"].append({"cpu_s": None, "from_step": first, "to_step": first})
    state_path.write_text(json.dumps(state, indent=1))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    error = None
    samples, sampled = [], threading.Event()
    threading.Thread(target=sample_cpu, args=(wd, samples, sampled), daemon=True).start()

    def record():
        sampled.set()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        rows = read_thermo(wd / THERMO_NAME)
        state["segments"][-1] = ({
            "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "wall_s": time.time() - t0, "from_step": first,
            "to_step": int(rows[-1, 0]) if len(rows) else first,
            "loops": loop_times(wd / LOG_NAME), "cpu_samples": list(samples),
            "load": os.getloadavg()[0]})
        state_path.write_text(json.dumps(state, indent=1))

    try:
        run_lammps(cmd, env, wd, params.max_steps, progress=False)
    except CPInterrupted:        # SIGTERM: resumable; its CPU time counts
        record()
        raise
    except CPError as err:       # an unstable timestep: recorded as such
        error = str(err)
    finally:
        sampled.set()
    record()
    cpu = state["segments"][-1]["cpu_s"]
    state["finished"] = True
    state["error"] = error
    for _, path in restart_files(wd):
        path.unlink()
    (wd / DATA_NAME).unlink(missing_ok=True)
    state_path.write_text(json.dumps(state, indent=1))
    print(f"{case} start {k} {run}: {'failed: ' + error if error else 'done'} "
          f"({cpu:.0f} CPU s)", flush=True)


# ---------------------------------------------------------------------------------------
# analysis


def snapshot_packing(dump: Path, start: Packing) -> tuple[Packing, dict]:
    """A snapshot on the unit square with what the CP stage's checks measure."""
    step, box, cols = read_dump(dump)
    lx = box[0, 1] - box[0, 0]
    pos = np.stack([np.mod(cols["x"] - box[0, 0], lx), np.mod(cols["y"] - box[1, 0], lx)], 1)
    rad_a = cols["radius"]
    p = granular_pressure(pos, rad_a, lx, np.stack([cols["vx"], cols["vy"]], 1), cols["mass"])
    unit_pos, unit_rad = np.mod(pos / lx, 1.0), rad_a / lx
    i, j, gap = contact_pairs(unit_pos, unit_rad, "periodic")
    overlap = float(max(0.0, -gap.min()) * lx) if len(gap) else 0.0
    # what the CP stage's final-state check (default bounds) would say of this state
    defaults = CPParams()
    excess = -gap * lx - overlap_bounds(rad_a[i], rad_a[j], 1.0, defaults.max_overlap,
                                        defaults.max_overlap_load, defaults.pressure)
    worst = int(np.argmax(excess)) if len(gap) else 0
    attrs = {key: start.attrs[key] for key in ("D", "ratio", "m", "seed", "trial", "N0")}
    # measured whatever its overlaps (an unrelaxed snapshot is reported, flagged, not refused)
    attrs.update(protocol="cp", bc="periodic", cp_max_overlap=1.0, cp_max_overlap_load=1e6,
                 cp_pressure=defaults.pressure)
    packing = Packing(positions=unit_pos, radii=unit_rad, attrs=attrs)
    return packing, {"step": step, "P": p, "max_overlap_a": overlap,
                     "refused": bool(len(gap) and excess[worst] > 0),
                     "worst_load": float(-gap[worst] * lx / (defaults.pressure * min(
                         rad_a[i[worst]], rad_a[j[worst]])) if len(gap) else 0.0)}


def export(runs: Path, case: str, k: int, run: str, t: float, out: Path) -> None:
    """Write a finished trajectory's snapshot at KE < ``t`` as the CP stage's packing."""
    wd = runs / case / f"start-{k}" / run
    state = json.loads((wd / "state.json").read_text())
    dump = wd / snapshot_name(t)
    if not state.get("finished") or not dump.exists():
        raise SystemExit(f"{wd}: no finished trajectory with a snapshot at KE < {t:g}")
    step = read_dump(dump)[0]
    thermo = read_thermo(wd / THERMO_NAME)
    resumed_from = max([0] + [s["from_step"] for s in state["segments"] if s["from_step"] < step])
    packing = final_packing(dump, thermo[thermo[:, 0] <= step], read_packing(
        start_file(runs, case, k)), CPParams(restart_every=RESTART_EVERY, ke_threshold=t,
                                             **RUNS[run]), wd / LOG_NAME,
        protocol=CASES[case]().protocol, resumed_from=resumed_from)
    write_packing(out, packing)
    print(f"wrote {out}: {case} start {k} {run} at KE < {t:g}, step {step}, "
          f"phi {packing.phi:.5f}")


def analyse(runs: Path, case: str, k: int, run: str, t: float) -> dict | None:
    """phi, alpha, D_f, S_pcov, D_c and cost of one setting (cached in result-<t>.json)."""
    import h5py
    import pandas

    wd = runs / case / f"start-{k}" / run
    dump = wd / snapshot_name(t)
    state_path = wd / "state.json"
    if not dump.exists() or not state_path.exists() or not json.loads(
            state_path.read_text()).get("finished"):
        return None
    cache = wd / f"result-{t:.0e}.json"
    if cache.exists():
        return json.loads(cache.read_text())
    start = read_packing(start_file(runs, case, k))
    packing, checks = snapshot_packing(dump, start)
    tmp = wd / "analysis"
    tmp.mkdir(exist_ok=True)
    write_packing(tmp / "packing.h5", packing)
    spec = CASES[case]()
    fq, fr = spec.fit
    sh("fracpack", "structure", tmp / "packing.h5", "--out", tmp / "curves.h5", *spec.structure,
       "--no-progress")
    sh("fracpack", "average", tmp / "curves.h5", "--fit-q", *fq, "--fit-r", *fr,
       "--out", tmp / "case" / "curves.h5", "--no-progress")
    sh("fracpack", "table", tmp / "case" / "curves.h5", "--out", tmp / "exponents",
       "--no-progress")
    sh("fracpack", "pores", tmp / "packing.h5", "--exact", "--out", tmp / "pores.h5",
       "--no-progress")
    exponents = pandas.read_csv(tmp / "exponents.csv").iloc[0]
    alpha, d_f = float(exponents["alpha"]), float(exponents["D_f"])
    with h5py.File(tmp / "pores.h5", "r") as f:
        s_pcov, d_c = float(f.attrs["S_pcov"]), float(f.attrs["D_c"])
    state = json.loads(state_path.read_text())
    thermo = read_thermo(wd / THERMO_NAME)
    row = thermo[np.flatnonzero(thermo[:, 0] == checks["step"])[-1]]
    measure = row[3] if RUNS[run].get("stop_on", "all") == "all" else row[4]
    result = {"case": case, "start": k, "run": run, "threshold": t, "steps": checks["step"],
              "error": state.get("error"),
              "met": bool(measure < t and abs(row[2] / 1e-4 - 1) < CPParams().pressure_tol),
              "cpu_s": cpu_to(state, checks["step"]), "phi": float(packing.phi),
              "alpha": alpha, "D_f": d_f, "S_pcov": s_pcov, "D_c": d_c,
              "P_over_pa": checks["P"] / 1e-4, "P_lammps_over_pa": float(row[2]) / 1e-4,
              "max_overlap_a": checks["max_overlap_a"], "refused": checks["refused"],
              "worst_pair_load": checks["worst_load"],
              "rattlers": 1.0 - float(row[5]) / len(packing.radii)}
    cache.write_text(json.dumps(result))
    for p in tmp.rglob("*"):
        if p.is_file():
            p.unlink()
    return result


def cpu_to(state: dict, step: int) -> float:
    """CPU seconds of the trajectory up to ``step``.

    An invocation with CPU samples (:func:`sample_cpu`) is read off them, linearly between
    two (from 0 at its first step to its CPU time at its last). One without that ran to its
    end shares its CPU time out over its ``run`` commands by LAMMPS's loop times (wall
    times), unless they add up to more than PAUSED times its CPU time (a loop during which
    the process was paused would get too large a share). Any other counts its CPU time
    uniformly over the steps it covered (so does one interrupted: no loop time for its
    last run). The steps an interrupted invocation made after its last restart file are
    paid twice (at most RESTART_EVERY of them), as they were. An invocation killed before it could record its CPU time (a session's end)
    is counted at the mean CPU time per step of the others.
    """
    measured = [g for g in state["segments"] if g["cpu_s"] is not None and g["to_step"] > g["from_step"]]
    rate = (sum(g["cpu_s"] for g in measured) / sum(g["to_step"] - g["from_step"] for g in measured)
            if measured else math.nan)
    total = 0.0
    for seg in state["segments"]:
        lo, hi, cpu = seg["from_step"], seg["to_step"], seg["cpu_s"]
        if cpu is None:
            cpu = rate * (hi - lo)
        loops = seg.get("loops")     # none for an invocation killed before it recorded
        # the first reading of each step (sample_cpu's rule; older segments kept repeats)
        samples = [(k, c) for i, (k, c) in enumerate(seg.get("cpu_samples", []))
                   if lo < k < hi and c <= cpu and (i == 0 or seg["cpu_samples"][i - 1][0] < k)]
        if samples and hi > lo:
            steps, cpus = zip(*samples)
            total += float(np.interp(step, [lo, *steps, hi], [0.0, *cpus, cpu]))
        elif (loops and sum(n for _, n in loops) == hi - lo
              and sum(s for s, _ in loops) <= PAUSED * cpu):
            wall = sum(s for s, _ in loops) or 1.0
            reached = lo
            for seconds, n in loops:
                if n and reached < step:
                    total += cpu * seconds / wall * min(1.0, (step - reached) / n)
                reached += n
        elif hi > lo:
            total += cpu * min(1.0, max(0.0, (step - lo) / (hi - lo)))
    return total


KEYS = ("phi", "alpha", "D_f", "S_pcov", "D_c")
#: the quantities the second reading decides on. The exact-pore S_pcov and D_c of one
#: start scatter between final states by more than a 20-trial mean's standard error
#: (about 250 starts would bound their bias below it), so they are reported, not decisive
DECIDING = ("phi", "alpha", "D_f")
#: the second reading's two scales for a bias: "half", the issue's bounds (phi: PHI_TOL; the
#: others: half the spread between starts) applied to the mean over starts, and "trial", the
#: standard error of a TRIAL_MEAN-trial mean (phi: PHI_TOL)
SCALES = ("half", "trial")
#: pairs of runs of one start that differ in what does not change the physics, by kind:
#: "rounding", the neighbour skin (the two trajectories agree to 12 digits for the first
#: few thousand steps and part only as the rounding difference grows, so they share the
#: start of the compression); "step", a timestep 1.25% apart (the trajectories part from
#: the first step on, by far less than any setting of RUNS changes the integration). How
#: far their final states lie apart is the floor of every paired difference
TWINS = {"rounding": (("dt8", "dt8-skin2"), ("dt8", "dt8-skin0.2")),
         "step": (("dt8", "dt8.1"),)}


def tolerance(key: str, spread: dict, case: str) -> float:
    """The choice's bound on |setting - reference| for ``key`` in ``case``."""
    return PHI_TOL if key == "phi" else 0.5 * spread[case][key]


def table(ledger: Path, out: Path) -> None:
    entries = read_ledger(ledger)
    # the CPU time to each snapshot from its trajectory's segments, by cpu_to as it is now
    # (the ledger's own cpu_s is cpu_to's when the trajectory closed)
    trajectories = {(e["case"], e["start"], e["run"]): e for e in entries if e.get("closed")}
    every = [dict(e, cpu_s=cpu_to(trajectories[e["case"], e["start"], e["run"]], e["steps"]))
             if (e["case"], e["start"], e["run"]) in trajectories else e
             for e in entries if "threshold" in e]
    # the readings compare the N = 10000 cases' starts; the study-size trial is listed only
    rows = [r for r in every if r["case"] in _BOTH]
    ref = {(r["case"], r["start"]): r for r in rows if (r["run"], r["threshold"]) == REFERENCE}
    spread = {}
    for case in _BOTH:
        refs = [r for (c, _), r in ref.items() if c == case]
        if len(refs) >= 2:
            spread[case] = {key: float(np.std([r[key] for r in refs], ddof=1)) for key in KEYS}
    lines = [
        "# CP run time against error (issue 23)", "",
        "Generated by `benchmarks/bench_cp_tradeoff.py --table` from the runs it made "
        "(2-core shared machine, LAMMPS processes at nice 10-19 beside other work: CPU "
        "seconds are the cost; wall time is inflated by the load).", "",
        "Reference: dt_fraction 1/50, KE < 1e-9 (stop on all disks) on the same start. "
        "Differences are setting minus reference; `spread` is the standard deviation of the "
        "reference over the starts. First reading (this table): a setting passes when on "
        f"every start of both cases |d phi| <= {PHI_TOL:g} and |d alpha|, |d D_f|, "
        "|d S_pcov|, |d D_c| are below half the spread of its case, and the CP stage would "
        "accept its final state. The choice rests on the second reading (below), because "
        "the reference misses the first against half its own timestep.", "",
        *summary(rows, ref, spread), "",
        "Spread between starts (reference setting):", ""]
    for case, sp in spread.items():
        lines.append(f"- {case}: " + ", ".join(f"{key} {v:.4g}" for key, v in sp.items()))
    if not spread:
        lines.append("- not yet: the reference has run on fewer than 2 starts of each case")
    lines += ["", *choice(rows, ref, spread), "", *floor_lines(rows, ref, spread), "",
              *bias_lines(rows, ref, spread), "", "## Every run", "",
              "| case | start | run | KE < | steps | CPU s | phi | d phi | d alpha | d D_f | "
              "d S_pcov | d D_c | P/p_a | max overlap / a |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    # a row ending in "refused" is a state the CP stage's final-state check refuses (an
    # overlap above the pair bound of docs/methods.md section 3): measured, never chosen
    for r in every:
        base = ref.get((r["case"], r["start"]))
        diff = ({key: r[key] - base[key] for key in KEYS} if base
                else {key: math.nan for key in KEYS})
        lines.append(f"| {r['case']} | {r['start']} | {r['run']} | {r['threshold']:.0e} | "
                     f"{r['steps']} | {r['cpu_s']:.0f} | {r['phi']:.5f} | {diff['phi']:+.5f} | "
                     f"{diff['alpha']:+.3f} | {diff['D_f']:+.3f} | {diff['S_pcov']:+.4f} | "
                     f"{diff['D_c']:+.3f} | {r['P_over_pa']:.3f} | {r['max_overlap_a']:.3f} |"
                     + (" refused: worst pair at %.0f p_a r / kn |" % r["worst_pair_load"]
                        if r["refused"] else "")
                     + ("" if r["met"] and not r["error"] else " not met or failed |"))
    out.write_text("\n".join(lines) + "\n")
    figure(rows, ref, spread, out.with_suffix(".png"))


def by_setting(rows) -> dict:
    """(run, threshold) -> its rows, in the order of RUNS and THRESHOLDS."""
    out = {}
    for r in sorted(rows, key=lambda r: (list(RUNS).index(r["run"]), -r["threshold"])):
        out.setdefault((r["run"], r["threshold"]), []).append(r)
    return out


def verdict(rs, ref, spread) -> str:
    """pass, fail (and why), or incomplete for one setting's rows."""
    if any(r["error"] for r in rs):
        return "fail: unstable"
    if any(r["refused"] for r in rs):
        return "fail: final state refused"
    if any(not r["met"] for r in rs):
        return "fail: stop not met"
    needed = {(c, k) for c in _BOTH for k in STARTS}
    if not needed <= {(r["case"], r["start"]) for r in rs} or not needed <= set(ref) \
            or len(spread) < len(_BOTH):
        return "incomplete"
    # every start with a reference counts (the bias starts too, once theirs has run)
    bad = sorted({key for r in rs if (r["case"], r["start"]) in ref for key in KEYS
                  if abs(r[key] - ref[r["case"], r["start"]][key])
                  > tolerance(key, spread, r["case"])}, key=KEYS.index)
    return "fail: " + ", ".join(bad) if bad else "pass"


def summary(rows, ref, spread) -> list[str]:
    """One line a setting: mean cost a trial and the largest |difference| over the starts."""
    lines = ["| run | KE < | case | starts | steps (mean) | CPU s (mean) | CPU / reference | "
             + " | ".join(f"max abs d {key}" for key in KEYS) + " | verdict |",
             "|---|---|---|---|---|---|---|" + "---|" * len(KEYS) + "---|"]
    for (run, t), rs in by_setting(rows).items():
        word = verdict(rs, ref, spread)
        for case in _BOTH:
            cs = [r for r in rs if r["case"] == case]
            if not cs:
                continue
            refs = [ref[case, r["start"]] for r in cs if (case, r["start"]) in ref]
            cost = (f"{np.mean([r['cpu_s'] for r in cs]) / np.mean([b['cpu_s'] for b in refs]):.2f}"
                    if len(refs) == len(cs) else "")
            worst = [max((abs(r[key] - ref[case, r["start"]][key]) for r in cs
                          if (case, r["start"]) in ref), default=math.nan) for key in KEYS]
            lines.append(f"| {run} | {t:.0e} | {case} | {len(cs)} | "
                         f"{np.mean([r['steps'] for r in cs]):.0f} | "
                         f"{np.mean([r['cpu_s'] for r in cs]):.0f} | {cost} | "
                         + " | ".join(f"{w:.2g}" for w in worst) + f" | {word} |")
    return lines


def choice(rows, ref, spread) -> list[str]:
    """The cheapest setting that passes the second reading (:func:`bias_verdict`) on both
    cases, on each scale of SCALES. The first reading (every start's final state within
    half the spread of the reference's) is not what decides: one start's final state
    scatters under a rerun (:func:`floor_lines`), so it asks for a repeatability the
    dynamics lacks; "half" asks its bounds of the bias over starts instead."""
    settings = by_setting(rows)
    controls = {b for _, b in TWINS["step"]}   # a step twin is a control, not a candidate
    lines = []
    for scale, name in zip(SCALES, ("the issue's bounds on the bias over starts",
                                    f"a {TRIAL_MEAN}-trial mean's standard error")):
        words = {setting: bias_verdict(rs, ref, spread, scale)[0]
                 for setting, rs in settings.items()
                 if setting != REFERENCE and setting[0] not in controls}
        ok = sorted((np.mean([r["cpu_s"] for r in settings[setting]]), setting)
                    for setting, word in words.items() if word == "pass")
        if not ok:
            count = {w: sum(v == w for v in words.values()) for w in ("fail", "unresolved")}
            lines.append(f"- **Choice on {name}:** not yet: of {len(words)} settings none "
                         f"passes on both cases ({count['fail']} fail, {count['unresolved']} "
                         "unresolved, the others incomplete).")
            continue
        cpu, (run, t) = ok[0]
        open_ = [f"{r} KE < {k:.0e} ({words[r, k]})" for (r, k), rs in settings.items()
                 if (r, k) in words and words[r, k] in ("unresolved", "incomplete")
                 and np.mean([x["cpu_s"] for x in rs]) < cpu]
        lines.append(f"- **Choice on {name}:** {run} with KE < {t:.0e} ({RUNS[run]}), the "
                     f"cheapest setting that passes on both cases ({cpu:.0f} CPU s a trial, "
                     "mean over its runs)." + (" Not final: cheaper settings are still open, "
                                               + ", ".join(open_) + "." if open_ else ""))
    return lines


def rerun_scatter(rows, twins) -> dict:
    """case -> (key -> sigma, pairs): the scatter of one start's final state (KE < 1e-9)
    between the runs of ``twins`` (pairs of RUNS), sigma^2 = mean d^2 / 2 over the pairs."""
    final = {(r["case"], r["start"], r["run"]): r for r in rows
             if r["threshold"] == REFERENCE[1]}
    pairs = [(final[c, k, a], final[c, k, b]) for a, b in twins for (c, k, run) in final
             if run == a and (c, k, b) in final]
    out = {}
    for case in _BOTH:
        d = np.array([[y[key] - x[key] for key in KEYS] for x, y in pairs if x["case"] == case])
        if len(d):
            out[case] = (dict(zip(KEYS, np.sqrt(np.mean(d**2, axis=0) / 2))), len(d))
    return out


def floor_lines(rows, ref, spread) -> list[str]:
    """How far two final states of one start lie apart when only what does not change the
    physics differs (TWINS), and when the reference's step is halved."""
    lines = ["**The rerun floor.** Two runs of one start that differ in nothing physical end "
             "in different jammed states: sigma = rms difference / sqrt 2 (KE < 1e-9) is the "
             "scatter of one start's final state under such a rerun. Twins: " + "; ".join(
                 f"{kind}, " + ", ".join(f"{a} and {b}" for a, b in pairs)
                 for kind, pairs in TWINS.items()) + " (rounding twins share the first part "
             "of the compression, step twins part from the first step). A setting's "
             "difference from the reference on one start scatters by about sqrt 2 sigma even "
             "without a bias, so resolving a bias of size s takes about (2 sqrt 2 sigma / s)^2 "
             "starts; the last two columns give that number for the second reading's two "
             "scales (the worst of alpha and D_f).", "",
             "| twins | case | pairs | " + " | ".join(f"sigma {k} (/ spread)" for k in KEYS)
             + " | starts for half the spread | starts for a trial mean's SE |",
             "|---|---|---|" + "---|" * len(KEYS) + "---|---|"]
    for kind, twins in TWINS.items():
        for case, (sigma, n) in rerun_scatter(rows, twins).items():
            cells = [f"{sigma[k]:.2g}" + (f" ({sigma[k] / spread[case][k]:.2f})"
                                          if case in spread else "") for k in KEYS]
            need = [max(math.ceil((2 * math.sqrt(2) * sigma[k]
                                   / bias_scale(k, spread, case, scale)) ** 2)
                        for k in ("alpha", "D_f")) if case in spread else ""
                    for scale in SCALES]
            lines.append(f"| {kind} | {case} | {n} | " + " | ".join(cells)
                         + f" | {need[0]} | {need[1]} |")
    half = [r for r in rows if (r["run"], r["threshold"]) == ("dt100", REFERENCE[1])
            and (r["case"], r["start"]) in ref]
    lines += ["", "The reference against half its timestep (dt_fraction 1/100 against 1/50, "
              "KE < 1e-9, same start): " + ("" if half else "not yet run.")]
    for r in half:
        base = ref[r["case"], r["start"]]
        lines.append(f"- {r['case']} start {r['start']}: " + ", ".join(
            f"d {key} {r[key] - base[key]:+.3g}" for key in KEYS))
    return lines


def bias_scale(key: str, spread: dict, case: str, scale: str) -> float:
    """The bias ``key`` may have in ``case`` on the scale ``scale`` (one of SCALES)."""
    if key == "phi":
        return PHI_TOL
    if case not in spread:
        return math.nan
    return spread[case][key] * (0.5 if scale == "half" else 1 / math.sqrt(TRIAL_MEAN))


def bias_stats(rs, ref, spread, case, scale: str = "trial") -> dict:
    """key -> (mean m of setting - reference over the starts of ``case``, its standard error,
    the scale it is read against, the number of starts); empty below two starts."""
    ds = {key: [r[key] - ref[case, r["start"]][key] for r in rs
                if r["case"] == case and (case, r["start"]) in ref] for key in KEYS}
    n = len(ds["phi"])
    if n < 2:
        return {}
    return {key: (float(np.mean(ds[key])), float(np.std(ds[key], ddof=1) / math.sqrt(n)),
                  bias_scale(key, spread, case, scale), n) for key in KEYS}


def bias_verdict(rs, ref, spread, scale: str = "trial") -> tuple[str, list[str]]:
    """The second reading of one setting's rows: its verdict and one table row a case.

    Per case and quantity, the mean m of (setting - reference) over the starts and its
    standard error; against the scale (:func:`bias_scale`): *fail* where a bias at least the
    scale is detected (|m| - 2 SE above it) or |m d phi| > PHI_TOL, *pass* where every
    bound |m| + 2 SE is below it on both cases, *unresolved* otherwise (a bias of that size
    is neither shown nor ruled out), each on the DECIDING quantities; a run that did not
    end in an accepted state fails as in :func:`verdict`."""
    cells, bounded, detected, complete = [], True, False, True
    for case in _BOTH:
        stats = bias_stats(rs, ref, spread, case, scale)
        n = next(iter(stats.values()))[3] if stats else 0
        complete &= n >= len(STARTS) and case in spread
        if not stats:
            continue
        row = []
        for key, (m, se, scale, _) in stats.items():
            if key in DECIDING:
                bounded &= abs(m) + 2 * se <= scale
                detected |= abs(m) - 2 * se > scale or (key == "phi" and abs(m) > PHI_TOL)
            row.append(f"{m:+.2g} ± {se:.2g} ({abs(m) + 2 * se:.2g})")
        cells.append(f"| {rs[0]['run']} | {rs[0]['threshold']:.0e} | {case} | {n} | "
                     + " | ".join(row))
    word = ("incomplete" if not complete else verdict(rs, ref, spread).split(":")[0]
            if any(r["error"] or r["refused"] or not r["met"] for r in rs)
            else "fail" if detected else "pass" if bounded else "unresolved")
    return word, cells


def bias_lines(rows, ref, spread) -> list[str]:
    """The second reading's table (:func:`bias_verdict`), one row a setting and case."""
    lines = ["**Second reading: the bias over starts.** Per setting and case, the mean "
             "of (setting - reference) over the starts ± its standard error; `bound` is "
             "|mean| + 2 SE, the largest bias the starts leave possible. It is read on two "
             "scales: the issue's bounds (half the spread between starts; phi "
             f"{PHI_TOL:g}), now on the bias instead of on each start, and the standard "
             f"error of a {TRIAL_MEAN}-trial mean, spread / sqrt({TRIAL_MEAN}) (phi "
             f"{PHI_TOL:g}), what the study's means could feel. Verdict on each: *fail* "
             "where the starts show a bias at least the scale (|mean| - 2 SE above it) or "
             f"|mean d phi| > {PHI_TOL:g}; *pass* where every bound is below it, on both "
             "cases; *unresolved* where neither; on phi, alpha and D_f (S_pcov and D_c are "
             "reported: the final states of one start scatter in them by more than a trial "
             "mean's standard error, so no affordable number of starts bounds their bias "
             "that tightly). Unlike the first reading it does not ask each start's final "
             "state to repeat the reference's, which no rerun does (the rerun floor above).",
             "", "| run | KE < | case | starts | "
             + " | ".join(f"mean d {k} (bound)" for k in KEYS)
             + " | verdict: half the spread | verdict: trial mean's SE |",
             "|---|---|---|---|" + "---|" * len(KEYS) + "---|---|"]
    for setting, rs in by_setting(rows).items():
        if setting == REFERENCE:
            continue
        words = [bias_verdict(rs, ref, spread, scale)[0] for scale in SCALES]
        lines += [c + f" | {words[0]} | {words[1]} |"
                  for c in bias_verdict(rs, ref, spread)[1]]
    for case, sp in spread.items():
        lines.append(f"\n{case}: spread / sqrt({TRIAL_MEAN}) = " + ", ".join(
            f"{key} {v / math.sqrt(TRIAL_MEAN):.2g}" for key, v in sp.items()))
    return lines


def figure(rows, ref, spread, path: Path) -> None:
    """The second reading against cost: per setting and case, |mean difference| from the
    reference over the starts with its 2 SE bar, against the mean CPU time a trial; the
    shaded band is the stricter scale it is read against (a 20-trial mean's standard error;
    1e-3 for phi), the dashed line the issue's (half the spread between starts). A bar
    wholly below a scale passes on it, wholly above fails."""
    from fracpack.plots import STYLE, pyplot, save

    plt = pyplot()
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, len(KEYS), figsize=(3.3 * len(KEYS), 3.4))
        for ax, key in zip(axes, KEYS):
            for case, marker, colour in zip(_BOTH, "os", ("tab:blue", "tab:orange")):
                points = []
                for (run, t), rs in by_setting(rows).items():
                    stats = bias_stats(rs, ref, spread, case)
                    if stats and (run, t) != REFERENCE:
                        m, se, scale, _ = stats[key]
                        cpu = np.mean([r["cpu_s"] for r in rs if r["case"] == case])
                        points.append((cpu, abs(m), 2 * se, scale))
                if points:
                    x, y, bar, _ = map(np.array, zip(*points))
                    ax.errorbar(x, y, yerr=[np.minimum(bar, y), bar], fmt=marker, ms=4,
                                color=colour, label=case, lw=0.8, capsize=2)
                    ax.axhspan(0.0, points[0][3], color=colour, alpha=0.15, lw=0)
                    if key != "phi" and case in spread:
                        ax.axhline(bias_scale(key, spread, case, "half"), color=colour,
                                   ls="--", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("symlog", linthresh=1e-4 if key == "phi" else 1e-3)
            ax.set_ylim(bottom=0.0)
            ax.set_xlabel("CPU s a trial (mean over starts)")
            ax.set_title(f"|mean d {key}| ± 2 SE")
        axes[0].legend(title="band: a trial mean's SE\ndashed: half the spread",
                       fontsize="small", title_fontsize="small")
        save(fig, [path])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--runs", type=Path, help="where the trajectories run (needed with --run)")
    p.add_argument("--ledger", type=Path, default=LEDGER,
                   help="the measured settings, appended as runs finish (default: %(default)s)")
    p.add_argument("--run", action="store_true", help="make or resume the runs of the queue")
    p.add_argument("--carry", action="store_true",
                   help="pack the unfinished trajectories for the next machine (stop the "
                        "worker first)")
    p.add_argument("--carry-dir", type=Path, default=CARRY,
                   help="where carried trajectories go and come from (default: %(default)s)")
    p.add_argument("--only", nargs="*", help="queue entries CASE:START:RUN to make, in order")
    p.add_argument("--table", type=Path, metavar="OUT.md")
    p.add_argument("--export", nargs=2, metavar=("CASE:START:RUN:KE", "OUT.h5"),
                   help="write a finished trajectory's snapshot as a CP packing")
    args = p.parse_args(argv)
    if (args.run or args.carry or args.export) and args.runs is None:
        p.error("--run, --carry and --export need --runs DIR")
    if args.carry:
        carry(args.runs, args.carry_dir)
    if args.run:
        args.runs.mkdir(parents=True, exist_ok=True)
        queue = ([(c, int(k), r) for c, k, r in (s.split(":") for s in args.only)]
                 if args.only else QUEUE)
        for case, k, run in queue:
            run_one(args.runs, case, k, run, args.ledger, args.carry_dir)
    if args.export:
        case, k, run, t = args.export[0].split(":")
        export(args.runs, case, int(k), run, float(t), Path(args.export[1]))
    if args.table:
        table(args.ledger, args.table)
        print(args.table.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
