"""phi_policy highest: the search of fracpack.dt against stepping down one phi_step at a time.

For each case, in the same process: the old search (pack at phi, phi - step, ... from
scratch until every disk fits, as fracpack did before) and the new one
(:func:`fracpack.dt.highest.pack_power_law`: a guess by continuing the failed packing,
galloped and bisected over the steps, confirmed from scratch). Reported: the reached
phi of both, whether the packings are bit-identical, the packings each made, the
times and their ratio (new / old).

    python benchmarks/bench_phi_highest.py            # -> benchmarks/results/phi-highest.md
    python benchmarks/bench_phi_highest.py --quick    # the small cases only
    python benchmarks/bench_phi_highest.py --samplers # the search with the box and the cell
                                                      # sampler: its section of the results
    python benchmarks/bench_phi_highest.py --sweep-shapes  # the cell sampler's search on
                                                      # sweep-dt's shapes: its section
    python benchmarks/bench_phi_highest.py --guesses  # sweep-dt's shapes: the extrapolated
                                                      # guess against the gallop: its section
    python benchmarks/bench_phi_highest.py --failure-curve  # sweep-dt's shapes: how far a
                                                      # packing from scratch gets, each step
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import time
from pathlib import Path

import numpy as np

from fracpack.disks import power_law_disks, trial_rng
from fracpack.dt import cell_sampler, highest, place
from fracpack.errors import PackingFailed

HERE = Path(__file__).resolve().parent

#: (label, D, N, m, bc, phi, phi_step, seed, trials, quick)
CASES = [
    ("default scene dtcp-34", 1.5, 2000, 10, "periodic", 0.955, 0.005, 4, 3, True),
    ("dtcp-34, phi_step 0.0005", 1.5, 2000, 10, "periodic", 0.955, 0.0005, 4, 1, True),
    ("D = 1.7, R/a = 99", 1.7, 20000, 8, "periodic", 0.95, 0.005, 1, 1, False),
    ("D = 1.99, R/a = 102", 1.99, 20000, 2, "zero", 0.95, 0.005, 1, 1, False),
    # configs/sweep-dt.yaml's start (phi 0.98) at a point that reaches only 0.89
    ("sweep-dt shape, D = 1.8, R/a = 50", 1.8, 19431, 17, "zero", 0.98, 0.005, 1301, 1,
     False),
]


def old_highest(disks, bc, make_rng, phi_step):
    """The search as it was: step phi down one phi_step at a time, from scratch each time."""
    packings = 0
    for phi in highest.phi_steps(disks.phi, phi_step):
        packings += 1
        try:
            packing, _ = place.pack(disks.radii * np.sqrt(phi / disks.phi), bc, make_rng())
            return packing, phi, packings
        except PackingFailed:
            continue
    raise RuntimeError("no phi reached")


class Counter:
    """Candidates drawn by every placement batch of either sampler (place._place,
    cell_sampler.place_batch), failed packings included."""

    def __init__(self):
        self.candidates = 0
        self._place, self._batch = place._place, cell_sampler.place_batch

    def __enter__(self):
        def counting(*args):
            status, placed, attempts = self._place(*args)
            self.candidates += int(attempts)
            return status, placed, attempts

        def counting_cells(*args):
            status, placed, attempts, made = self._batch(*args)
            self.candidates += int(attempts)
            return status, placed, attempts, made

        place._place, cell_sampler.place_batch = counting, counting_cells
        return self

    def __exit__(self, *exc):
        place._place, cell_sampler.place_batch = self._place, self._batch


def run(case):
    label, D, N, m, bc, phi, step, seed, trials, _ = case
    disks = power_law_disks(D, N, phi, m=m)
    rows = []
    for trial in range(trials):
        make = (lambda t=trial: trial_rng(seed, t))
        t0 = time.perf_counter()
        with Counter() as c_old:
            old, old_phi, old_n = old_highest(disks, bc, make, step)
        t1 = time.perf_counter()
        fresh = []  # per pack call of the search: from scratch (True) or a continuation
        pack = highest.pack

        def counting(*a, **k):
            fresh.append(k.get("placed_positions") is None)
            return pack(*a, **k)

        highest.pack = counting
        try:
            with Counter() as c_new:
                new = highest.pack_power_law(disks, bc, make, policy="highest", phi_step=step)
        finally:
            highest.pack = pack
        t2 = time.perf_counter()
        same = (old.positions.tobytes() == new.positions.tobytes()
                and old.radii.tobytes() == new.radii.tobytes())
        rows.append((label, f"{D:g}", N, f"{disks.ratio:.0f}", bc, f"{phi:g}", f"{step:g}",
                     trial, f"{old_phi:.4f}", f"{new.phi:.4f}", "yes" if same else "NO",
                     old_n, f"{sum(fresh)} + {len(fresh) - sum(fresh)}",
                     f"{c_old.candidates / 1e6:.1f}", f"{c_new.candidates / 1e6:.1f}",
                     f"{c_new.candidates / c_old.candidates:.2f}", f"{t1 - t0:.1f}",
                     f"{t2 - t1:.1f}", f"{(t2 - t1) / (t1 - t0):.2f}"))
        print(" | ".join(map(str, rows[-1])), flush=True)
    return rows


STEPPING_HEAD = ("## The search as it is against stepping down one phi_step at a time from "
                 "scratch: the same phi and bits")
SAMPLER_HEAD = "## The search with the box sampler and with the cell sampler (issue 28)"
SWEEP_HEAD = "## The search with the cell sampler on sweep-dt's shapes, N about 125000 (issue 28)"
#: (label, D, N, m, bc, phi, phi_step, seed)
SAMPLER_CASES = [
    ("default scene dtcp-34", 1.5, 2000, 10, "periodic", 0.955, 0.005, 4),
    ("D = 1.5, R/a = 100", 1.5, 20000, 20, "periodic", 0.98, 0.005, 1301),
    ("sweep-dt shape, D = 1.8, R/a = 50", 1.8, 19431, 17, "zero", 0.98, 0.005, 1301),
]


#: sweep-dt's shapes at N >= 125000 (its N_min; N = m round((R/a)^D)), its start and step
SWEEP_SHAPES = [(f"sweep-dt D = {D:g}, R/a = {ratio}", D,
                 m * round(ratio**D), m, bc, 0.995, 0.005, 1301)
                for D, ratio, bc in ((1.5, 50, "zero"), (1.5, 292, "periodic"),
                                     (1.8, 50, "zero"), (1.8, 292, "periodic"))
                for m in [-(-125000 // round(ratio**D))]]


def run_samplers(case, samplers=("boxes", "cells"), options=None):
    """pack_power_law(policy="highest") with each sampler, same process, and one packing of
    the same disks at phi 0.955 with each (the yardstick of issue 28); ``options``: more
    arguments of every ``dt.pack``."""
    options = options or {}
    label, D, N, m, bc, phi, step, seed = case
    disks = power_law_disks(D, N, phi, m=m)
    make = (lambda: trial_rng(seed, 0))
    rows = []
    for sampler in samplers:
        cpu, found, fresh, wall = _search(disks, bc, make, step, sampler=sampler, **options)
        # the yardstick (not every shape reaches 0.955) and one packing at the phi
        # found: the median of YARDSTICK_RUNS each (the CPU time of one packing varies by
        # a third between runs on this shared machine)
        one_955, reached = _median_cpu(disks.radii * np.sqrt(0.955 / phi), bc, make,
                                       dict(options, sampler=sampler))
        one_955_text = f"{one_955:.2f}" if reached else f"fails ({one_955:.2f})"
        one_found, _ = _median_cpu(disks.radii * np.sqrt(found / phi), bc, make,
                                   dict(options, sampler=sampler))
        rows.append((label, f"{D:g}", N, f"{disks.ratio:.0f}", bc, f"{phi:g}", sampler,
                     f"{found:.4f}", f"{sum(fresh)} + {len(fresh) - sum(fresh)}",
                     f"{wall:.1f}", f"{cpu:.1f}", one_955_text, f"{one_found:.2f}",
                     f"{cpu / one_found:.1f}", f"{cpu / one_955:.1f}",
                     f"{one_found / one_955:.2f}", f"{os.getloadavg()[0]:.1f}"))
        print(" | ".join(map(str, rows[-1])), flush=True)
    return rows


#: packings timed for each yardstick of run_samplers (their median CPU time)
YARDSTICK_RUNS = 3


def _median_cpu(radii, bc, make_rng, options):
    """(median CPU s, reached): YARDSTICK_RUNS packings of ``radii`` from ``make_rng()``."""
    times = []
    for _ in range(YARDSTICK_RUNS):
        c0 = time.process_time()
        try:
            place.pack(radii, bc, make_rng(), **options)
            reached = True
        except PackingFailed:
            reached = False
        times.append(time.process_time() - c0)
    return float(np.median(times)), reached


def samplers_section(out, cases=SAMPLER_CASES, samplers=("boxes", "cells"),
                     section=SAMPLER_HEAD, flag="--samplers", options=None):
    head = ("case", "D", "N", "R/a", "bc", "phi target", "sampler", "phi found",
            "packings (from scratch + continued)", "search s", "search CPU s",
            "one packing at 0.955, CPU s", "one packing at the phi found, CPU s",
            "search CPU / one at the phi found", "search CPU / one at 0.955 (goal <= 10)",
            "one at the phi found / one at 0.955 (goal <= 2)", "load")
    rows = []
    for case in cases:
        rows += run_samplers(case, samplers, options)
        # the section as it stands after each case: a run stopped part way keeps its rows
        _write_section(out, section, flag, head, rows)
    print("wrote", out)


GUESS_HEAD = ("## The guess of the search: extrapolated from the failures against the gallop, "
              "on sweep-dt's shapes (issue 28)")


def gallop_continued_step(disks, bc, steps, failure, rng, options):
    """The guess as it was before the extrapolation (main at 8ef96c6): continuations galloped 1, 3,
    7, 15, ... steps below step 0 to one that places every disk, then bisected between it
    and the last failure, each continuing from the latest failure."""
    positions = failure.positions
    options = dict(options, max_failures=max(1, int(options.get(
        "max_failures", place.MAX_FAILURES) * highest.CONTINUED_FAILURES)))

    def places_all(k):
        nonlocal positions
        try:
            highest.pack(disks.radii * np.sqrt(steps[k] / disks.phi), bc, rng,
                         placed_positions=positions, **options)
            return True
        except PackingFailed as err:
            positions = err.positions
            return None

    failed, k, placed = highest._gallop(places_all, 0, 1, len(steps), d=2)
    return k if placed is None else highest._bisect(places_all, failed, k, True)[0]


def _guesses():
    """name -> the attributes of ``dt.highest`` that make each guess compared: fracpack's
    (the line or parabola through the failures; a try predicted to cost about a packing
    from scratch made from scratch), the same continued only (before the tries from
    scratch) and the gallop (the guess before the extrapolation)."""
    return {"extrapolated": {},
            "continued only": {"SCRATCH_PAST": np.inf},
            "gallop": {"_continued_step": lambda disks, bc, steps, failure, rng, options,
                       scratch: gallop_continued_step(disks, bc, steps, failure, rng,
                                                      options)}}


def _search(disks, bc, make, step, guess=None, **options):
    """(CPU s, phi found, from scratch per pack call, wall s) of the search with ``guess``
    (one of :func:`_guesses`; None: fracpack's), ``options`` passed to every ``dt.pack``."""
    fresh = []
    guess = dict(guess or {})
    kept = {name: getattr(highest, name) for name in [*guess, "pack"]}
    pack = highest.pack

    def counting(*a, **k):
        fresh.append(k.get("placed_positions") is None)
        return pack(*a, **options, **k)

    for name, value in {**guess, "pack": counting}.items():
        setattr(highest, name, value)
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        got = highest.pack_power_law(disks, bc, make, policy="highest", phi_step=step)
        return time.process_time() - c0, got.phi, fresh, time.perf_counter() - t0
    finally:
        for name, value in kept.items():
            setattr(highest, name, value)


def guesses_section(out, cases, repeats=3, flag="--guesses", heading=""):
    """Each case's search with each of :func:`_guesses`, in turn, ``repeats`` times each;
    the medians against the yardsticks."""
    guesses = _guesses()
    head = ("case", "D", "N", "R/a", "bc", "guess", "phi found",
            "packings (from scratch + continued)", "search CPU s (median)",
            f"search CPU s ({repeats} runs)", "one packing at 0.955, CPU s",
            "one packing at the phi found, CPU s", "search CPU / one at the phi found",
            "search CPU / one at 0.955 (goal <= 10)", "load")
    rows = []
    for label, D, N, m, bc, phi, step, seed in cases:
        disks = power_law_disks(D, N, phi, m=m)
        make = (lambda: trial_rng(seed, 0))
        runs = {name: [] for name in guesses}
        for _ in range(repeats):
            for name, guess in guesses.items():
                runs[name].append(_search(disks, bc, make, step, guess))
        one_955, reached = _median_cpu(disks.radii * np.sqrt(0.955 / phi), bc, make, {})
        found = runs["extrapolated"][0][1]
        one_found, _ = _median_cpu(disks.radii * np.sqrt(found / phi), bc, make, {})
        for name, got in runs.items():
            cpu = float(np.median([r[0] for r in got]))
            fresh = got[0][2]
            # all should find the same phi (a monotone case); a difference is a row's news
            phis = ", ".join(sorted({f"{r[1]:.4f}" for r in got}))
            rows.append((label, f"{D:g}", N, f"{disks.ratio:.0f}", bc, name, phis,
                         f"{sum(fresh)} + {len(fresh) - sum(fresh)}", f"{cpu:.1f}",
                         ", ".join(f"{r[0]:.1f}" for r in got),
                         f"{one_955:.2f}" if reached else f"fails ({one_955:.2f})",
                         f"{one_found:.2f}", f"{cpu / one_found:.1f}", f"{cpu / one_955:.1f}",
                         f"{os.getloadavg()[0]:.1f}"))
            print(" | ".join(map(str, rows[-1])), flush=True)
        _write_section(out, GUESS_HEAD + heading, flag, head, rows,
                       f"Trial 0 of each case, trial_rng({seed}, 0), from {phi:g} in steps "
                       f"of {step:g}, the cell sampler. The searches with the three guesses "
                       f"take turns, {repeats} runs each (CPU s varies by a third between "
                       f"runs on this shared machine); each yardstick is the median of "
                       f"{YARDSTICK_RUNS} packings; the ratio to one packing at the phi found uses "
                       f"the extrapolated guess's phi.")
    print("wrote", out)


GUESS_TRIALS_HEAD = ("## The guess over trials: packings from scratch and CPU s, sweep-dt's "
                     "shapes at N about {n_min} (issue 28)")


def guess_trials_section(out, cases, trials, n_min, flag, heading=""):
    """Each case at N about ``n_min`` (m raised to reach it), trials 0..trials-1, the search
    with each of :func:`_guesses` once: the packings from scratch each made (3 where the
    guess was right: step 0, the guess, the step above) and the CPU s, over the trials."""
    guesses = _guesses()
    head = ("case", "D", "N", "R/a", "bc", "guess", "phi found (per trial)",
            "packings from scratch (per trial)", "continued (per trial)",
            "trials with 3 from scratch", "search CPU s (sum over trials)")
    rows = []
    for label, D, N, m, bc, phi, step, seed in cases:
        per_m = N // m  # disks a unit of m: round((R/a)^D)
        m = -(-n_min // per_m)
        disks = power_law_disks(D, m * per_m, phi, m=m)
        runs = {name: [] for name in guesses}
        for trial in range(trials):
            for name, guess in guesses.items():
                runs[name].append(_search(disks, bc, lambda t=trial: trial_rng(seed, t),
                                          step, guess))
        for name, got in runs.items():
            rows.append((label, f"{D:g}", disks.N, f"{disks.ratio:.0f}", bc, name,
                         ", ".join(f"{r[1]:.3f}" for r in got),
                         ", ".join(str(sum(r[2])) for r in got),
                         ", ".join(str(len(r[2]) - sum(r[2])) for r in got),
                         f"{sum(sum(r[2]) == 3 for r in got)} of {trials}",
                         f"{sum(r[0] for r in got):.1f}"))
            print(" | ".join(map(str, rows[-1])), flush=True)
        _write_section(out, GUESS_TRIALS_HEAD.format(n_min=n_min) + heading, flag, head, rows,
                       f"trial_rng({seed}, trial), from {phi:g} in steps of {step:g}, the "
                       f"cell sampler; the three guesses take turns on each trial.")
    print("wrote", out)


CURVE_HEAD = ("## How far a failed packing gets: g against phi from scratch, on sweep-dt's "
              "shapes (issue 28)")


def failure_curve_section(out, cases, flag="--failure-curve", heading=""):
    """Packings from scratch at every step from each case's start down to the first that
    places every disk: g, the log radius ratio of the failed disk to the smallest, and the
    fall of g from the step before (what the guess extrapolates)."""
    head = ("case", "phi", "placed", "g", "g fell by", "CPU s")
    rows = []
    for label, D, N, m, bc, phi, step, seed in cases:
        disks = power_law_disks(D, N, phi, m=m)
        log_ratio = np.log(disks.radii / disks.radii[-1])
        before = None
        for ph in highest.phi_steps(phi, step):
            c0 = time.process_time()
            try:
                place.pack(disks.radii * np.sqrt(ph / phi), bc, trial_rng(seed, 0))
                placed, g = N, 0.0
            except PackingFailed as err:
                placed, g = err.placed, float(log_ratio[err.placed])
            rows.append((label, f"{ph:.3f}", f"{placed} of {N}", f"{g:.3f}",
                         "" if before is None else f"{before - g:.3f}",
                         f"{time.process_time() - c0:.2f}"))
            print(" | ".join(map(str, rows[-1])), flush=True)
            before = g
            if placed == N:
                break
        _write_section(out, CURVE_HEAD + heading, flag, head, rows,
                       f"Trial 0 of each case, trial_rng({seed}, 0), the cell sampler: one "
                       f"packing from scratch at each step, down to the first that places "
                       f"every disk.")
    print("wrote", out)


def _write_section(out, section, flag, head, rows, what=None):
    text = [section, "",
            f"`{('python benchmarks/bench_phi_highest.py ' + flag).strip()}`, "
            f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} cores shared with other work, load average "
            f"{os.getloadavg()[0]:.1f} at the end. "
            + (what or
               "Trial 0 of each case (load average after each row); the search as it is "
               "(continued guess, confirmation from scratch), with `dt.pack(sampler=...)` "
               "for every packing it makes. The box "
               "sampler fails a disk after max_failures rejections in a row (fresh "
               "triangulation), the cell sampler where its admissible region is empty; each "
               f"yardstick packing is the median of {YARDSTICK_RUNS}."), "",
            "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    text += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    # the section replaces its earlier text (to the next heading of its level) in place,
    # notes written under its table included: a rerun's numbers need their own
    path = Path(out)
    lines = path.read_text().split("\n") if path.exists() else []
    at = next((i for i, line in enumerate(lines) if line == section), len(lines))
    end = next((i for i in range(at + 1, len(lines)) if lines[i].startswith("## ")),
               len(lines))
    before = "\n".join(lines[:at]).rstrip("\n")
    after = "\n".join(lines[end:]).strip("\n")
    path.write_text(before + "\n\n" + "\n".join(text) + "\n" + ("\n" + after + "\n" if after
                                                               else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small cases only")
    ap.add_argument("--samplers", action="store_true",
                    help="the search with each sampler: its section of --out")
    ap.add_argument("--sweep-shapes", action="store_true",
                    help="the search with the cell sampler on sweep-dt's shapes: its section")
    ap.add_argument("--guesses", action="store_true",
                    help="sweep-dt's shapes: the extrapolated guess against the gallop (its "
                    "section)")
    ap.add_argument("--trials", type=int,
                    help="with --guesses: this many trials of each shape, at N about "
                    "--n-min, one search each (a section of its own)")
    ap.add_argument("--n-min", type=int, default=20000, help="with --guesses --trials")
    ap.add_argument("--failure-curve", action="store_true",
                    help="sweep-dt's shapes: g of a packing from scratch at every step (its "
                    "section)")
    ap.add_argument("--rebuild-fraction", type=float,
                    help="with --sweep-shapes: dt.pack's rebuild_fraction (default: its own)")
    ap.add_argument("--only", type=int, nargs="*",
                    help="with --sweep-shapes, --guesses or --failure-curve: these shapes only "
                    "(0-3, in the table's order)")
    ap.add_argument("--heading-note", default="",
                    help="appended to --sweep-shapes's section heading (a new section)")
    ap.add_argument("--out", default=str(HERE / "results" / "phi-highest.md"))
    args = ap.parse_args()
    logging.basicConfig(level=logging.ERROR)
    if args.samplers:
        samplers_section(args.out)
        return
    only = [SWEEP_SHAPES[i] for i in args.only] if args.only else SWEEP_SHAPES
    only_flag = f" --only {' '.join(map(str, args.only))}" if args.only else ""
    only_head = f" ({only_flag.strip()})" if only_flag else ""  # a section of its own
    if args.failure_curve:
        failure_curve_section(args.out, only, "--failure-curve" + only_flag, only_head)
        return
    if args.trials is not None and (not args.guesses or args.trials < 1):
        ap.error("--trials T: with --guesses, T >= 1")
    if args.guesses and args.trials:
        guess_trials_section(args.out, only, args.trials, args.n_min,
                             f"--guesses --trials {args.trials} --n-min {args.n_min}"
                             + only_flag, only_head)
        return
    if args.guesses:
        guesses_section(args.out, only, flag="--guesses" + only_flag, heading=only_head)
        return
    if args.sweep_shapes:
        note = f" {args.heading_note}" if args.heading_note else ""
        options = ({} if args.rebuild_fraction is None else
                   dict(rebuild_fraction=args.rebuild_fraction))
        flags = "".join(f" --{k.replace('_', '-')} {v}" for k, v in options.items())
        flags += only_flag
        samplers_section(args.out, only, ("cells",), SWEEP_HEAD + note,
                         "--sweep-shapes" + flags + (f" --heading-note '{args.heading_note}'"
                                                     if note else ""), options)
        return
    head = ("case", "D", "N", "R/a", "bc", "phi target", "phi_step", "trial", "phi old",
            "phi new", "same bits", "packings old", "packings new (+ continued)",
            "candidates old (1e6)", "candidates new (1e6)", "candidates new / old", "old s",
            "new s",
            "new / old")
    rows = []
    for case in CASES:
        if case[-1] or not args.quick:
            rows += run(case)
    _write_section(args.out, STEPPING_HEAD, "--quick" if args.quick else "", head, rows,
                   "Wall times on a shared machine (the ratio is of the same process). "
                   "Packings new: from scratch + continuations of a failed one (each places "
                   "only the disks left). Candidates: the random candidate positions drawn, "
                   "failed packings included (the placement's work, independent of the "
                   "load).")
    print("wrote", args.out)


if __name__ == "__main__":
    main()
