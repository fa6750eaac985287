"""The ``fracpack`` command line: parsing only; the work is in :mod:`fracpack.stages`.

The options of every subcommand are generated from its settings class
(:mod:`fracpack.settings`); a subcommand builds the settings, which validate every
field, and calls its stage. Bad input exits 2 with a message naming the field; a
packing that cannot be made (DT target not reached, LAMMPS failure) exits 1.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from . import __version__, stages
from .errors import ConfigError, WriteFailed
from .io.atomic import check_outputs
from .settings import (DiskSettings, DTSettings, ErosionSettings, FitSettings, GapSettings,
                       PoreSettings, StructureSettings, TrimSettings)

log = logging.getLogger("fracpack")


class _Parser(argparse.ArgumentParser):
    """No abbreviated options: a config key like ``press`` must not pass for ``--pressure``."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)


class _LogFile(logging.FileHandler):
    """The --log file; a record it cannot write (a full disk) fails the command at its end
    instead of leaving an empty log behind an exit status 0."""

    failure: OSError | None = None

    def handleError(self, record) -> None:
        self.failure = self.failure or sys.exc_info()[1]


def setup_logging(logfile: str | None, verbose: bool) -> None:
    """Log to stderr and, if ``logfile`` is given, to that file."""
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if logfile:
        Path(logfile).parent.mkdir(parents=True, exist_ok=True)
        if Path(logfile).is_symlink():
            Path(logfile).unlink()      # a new log, not the link's target overwritten
        handlers.append(_LogFile(logfile, mode="w"))
    logging.basicConfig(level=logging.DEBUG if verbose else logging.INFO, handlers=handlers,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s", force=True)
    logging.getLogger("gsd").setLevel(logging.WARNING)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--log", metavar="FILE", help="also write the log to FILE")
    p.add_argument("--verbose", action="store_true", help="debug-level logging")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar")


def _packing_output(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="FILE.h5", help="packing file to write")
    p.add_argument("--gsd", metavar="FILE.gsd",
                   help="GSD copy for OVITO (default: beside --out, suffix .gsd)")
    p.add_argument("--no-gsd", action="store_true", help="do not write the GSD copy")


def _gsd(args) -> Path | None:
    return stages.gsd_path(args.out, args.gsd, no_gsd=args.no_gsd)


def _threads_option(p: argparse.ArgumentParser, what: str, default: int | None = 1) -> None:
    shown = default if default is not None else "numba's, NUMBA_NUM_THREADS: every core"
    p.add_argument("--threads", type=int, default=default,
                   help=f"threads of {what} (default {shown})")


def _command(sub, name: str, func, **kwargs) -> argparse.ArgumentParser:
    p = sub.add_parser(name, **kwargs)
    p.set_defaults(func=func)
    return p


# ------------------------------------------------------------------ packings


def _run_pack_dt(args) -> int:
    from .errors import PackingFailed

    settings = DTSettings.from_args(args)
    trim = TrimSettings.from_args(args) if args.trim_trim is not None else None
    try:
        stages.pack_dt(settings, args.out, gsd=_gsd(args), trim=trim,
                       disks=DiskSettings.from_args(args), progress=args.progress)
    except PackingFailed as err:
        fix = ("; lower phi, or take the highest phi reached in steps of phi_step: "
               "--phi-policy highest (config: phi_policy: highest)"
               if settings.phi_policy == "target" else "")
        log.error("%s%s", err, fix)
        return 1
    return 0


def _run_pack_cp(args) -> int:
    from .settings import CPParams
    from .errors import CPError

    try:
        stages.pack_cp(args.start, args.out, CPParams.from_args(args), protocol=args.protocol,
                       workdir=args.workdir, gsd=_gsd(args), keep_state=args.keep_state,
                       progress=args.progress, others={"--log": args.log})
    except CPError as err:
        log.error("%s", err)
        return 1
    except KeyboardInterrupt:
        # Ctrl-C outside the LAMMPS run (which raises CPError for it): nothing was written
        log.error("CP interrupted by SIGINT before or after LAMMPS ran; no output written. "
                  "Run the same command again (it resumes from the newest restart file)")
        return 1
    return 0


def _run_pack_gap(args) -> int:
    stages.pack_gap(GapSettings.from_args(args), args.out, gsd=_gsd(args), progress=args.progress)
    return 0


def _run_trim(args) -> int:
    stages.trim(args.packing, args.out, TrimSettings.from_args(args), gsd=_gsd(args))
    return 0


def _add_packings(sub) -> None:
    from .settings import CPParams
    from .packing import CP_PROTOCOLS

    pack = sub.add_parser("pack", help="make a packing (dt, cp, gap)",
                          description="Make a packing and store it in the packing layout.")
    pack_sub = pack.add_subparsers(dest="protocol", required=True, metavar="PROTOCOL")

    p = _command(pack_sub, "dt", _run_pack_dt,
                 help="random sequential addition, largest first, Delaunay gap finder",
                 description="Pack a power-law disk set (docs/methods.md sections 1-2) by random "
                             "sequential addition with a triangulation gap finder.")
    DTSettings.add_arguments(p)
    DiskSettings.add_arguments(p)
    TrimSettings.add_arguments(p, optional=("trim",))
    _packing_output(p)
    _common(p)

    p = _command(pack_sub, "cp", _run_pack_cp,
                 help="constant-pressure compression of a periodic packing in LAMMPS",
                 description="Compress a periodic start packing (e.g. `fracpack pack dt --bc "
                             "periodic --phi 0.66`) to the pressure p_a in LAMMPS (docs/methods.md "
                             "section 3) and store the result on the unit square. The rendered "
                             "LAMMPS input, its log and the thermo table (step, phi, P, KE) "
                             "are kept in --workdir.")
    p.add_argument("--from", dest="start", required=True, metavar="START.h5",
                   help="periodic start packing (HDF5)")
    p.add_argument("--protocol", choices=CP_PROTOCOLS, default="cp",
                   help="label stored with the packing: cp, or dt+cp for a DT(0.955) start")
    p.add_argument("--workdir", help="LAMMPS run directory (default: beside --out, "
                                     "<out without suffix>.lammps/)")
    p.add_argument("--keep-state", action="store_true",
                   help="keep the LAMMPS data file of the start (large); the final dump "
                        "is always kept, for a rerun to take")
    CPParams.add_arguments(p)
    _packing_output(p)
    _common(p)

    p = _command(pack_sub, "gap", _run_pack_gap,
                 help="the space-filling bearing (generalized Apollonian packing), windowed",
                 description="Generate the Oron-Herrmann F2 bearing (base loop l = 4) down to "
                             "r = R/ratio and cut a square window of the strip with zero BC "
                             "(docs/methods.md section 4). Window lengths are in strip units (strip "
                             "height 1, R = 1/4 for n1 = n2 = 0).")
    GapSettings.add_arguments(p)
    _packing_output(p)
    _common(p)

    p = _command(sub, "trim", _run_trim, help="boundary-trimmed construction of a packing",
                 description="Keep the disks whose centres lie in the centred square of edge "
                             "--trim and rescale them to the unit square (docs/methods.md section "
                             "2). It repairs nothing: the input must be a valid zero-BC packing, "
                             "and a result that is not one (no disks left, phi > 1 from "
                             "overhanging disks) is refused and nothing is written.")
    p.add_argument("packing", help="packing file (HDF5)")
    TrimSettings.add_arguments(p)
    _packing_output(p)
    _common(p)


# ------------------------------------------------------------------ structure and Table I


def _run_structure(args) -> int:
    stages.structure(args.packing, args.out, StructureSettings.from_args(args),
                     threads=args.threads)
    return 0


def _run_average(args) -> int:
    stages.average(args.curves, args.out, FitSettings.from_args(args), case=args.case)
    return 0


def _run_table(args) -> int:
    stages.exponents_table(args.cases, args.out)
    return 0


def _add_structure(sub) -> None:
    p = _command(sub, "structure", _run_structure,
                 help="S(q), smoothed S(q) and M(r) of one packing",
                 description="Structure factor of the disk centres (zero BC: exact angular mean "
                             "by NUFFT on a polar grid; periodic: reciprocal-lattice shells) "
                             "with log-normal smoothing, and the mass-radius relation M(r) by "
                             "exact pair counts (docs/methods.md section 5). Grids are log-spaced "
                             "in units of the largest radius R: q*R and r/R. Writes the curves "
                             "layout (q in 1/box, r in box units).")
    p.add_argument("packing", help="packing file (HDF5)")
    p.add_argument("--out", required=True, metavar="FILE.h5", help="curves file to write")
    StructureSettings.add_arguments(p)
    _threads_option(p, "the pair counter and the NUFFT")
    _common(p)

    p = _command(sub, "average", _run_average,
                 help="trial means and standard errors of a case's curves",
                 description="Average per-trial curves files of one case: means, standard "
                             "errors of the mean and the per-trial curves (S, S_smooth, M), "
                             "with the packings' description and the case's fit ranges as "
                             "attributes.")
    p.add_argument("curves", nargs="+", help="per-trial curves files")
    p.add_argument("--out", required=True, metavar="FILE.h5", help="case curves file to write")
    p.add_argument("--case", help="case id (default: the output's directory name)")
    FitSettings.add_arguments(p, prefix="fit-")
    _common(p)

    p = _command(sub, "table", _run_table, help="Table I: exponents alpha and D_f of the cases",
                 description="Fit alpha (S_smooth ~ q^-alpha) and D_f (M ~ r^D_f) over each "
                             "case's fit ranges (stored in its case curves file by `fracpack "
                             "average`) and write STEM.csv, STEM.md and STEM.tex.")
    p.add_argument("cases", nargs="+", help="case curves files")
    p.add_argument("--out", required=True, metavar="STEM",
                   help="output path without suffix, e.g. results/tables/exponents")
    _common(p)


# ------------------------------------------------------------------ pores and Table II


def _run_pores(args) -> int:
    stages.pores(args.packing, args.out, PoreSettings.from_args(args), threads=args.threads)
    return 0


def _run_pores_summary(args) -> int:
    if len(args.pores) != len(args.packings):
        raise ConfigError(f"give one packing per pores file: {len(args.pores)} pores files, "
                          f"{len(args.packings)} packings")
    stages.pores_summary(args.pores, args.packings, args.out,
                         case=args.case or Path(args.out).resolve().parent.name)
    return 0


def _run_pores_table(args) -> int:
    stages.pores_table(args.summaries, args.alpha, args.out)
    return 0


def _add_pores(sub) -> None:
    p = _command(sub, "pores", _run_pores,
                 help="pore-size analysis of a packing (erosion on pixels, or exact)",
                 description="Rasterise a packing on P x P pixels and find the erosion pores "
                             "(docs/methods.md section 6) as local maxima of the chessboard (8) or "
                             "city-block (4) distance transform; store the pore disks and the "
                             "parameters S_pcov, F_p, d, N_p(d), <r>_p/d, S_d, D_p, D_c.")
    p.add_argument("packing", help="packing file (HDF5)")
    PoreSettings.add_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE.h5", help="pores file to write")
    _threads_option(p, "the rasterisation and the pore search", default=None)
    _common(p)

    p = _command(sub, "pores-summary", _run_pores_summary,
                 help="trial means and standard errors of a case's pore parameters",
                 description="Summarise the pores files of one case's trials (with their "
                             "packings, in the same order): per-trial parameters, their means "
                             "and standard errors, and the distributions N_p and N + N_p.")
    p.add_argument("pores", nargs="+", help="per-trial pores files")
    p.add_argument("--packings", nargs="+", required=True, help="the trials' packing files")
    p.add_argument("--out", required=True, metavar="FILE.h5", help="summary file to write")
    p.add_argument("--case", help="case id (default: the output's directory name)")
    _common(p)

    p = _command(sub, "pores-table", _run_pores_table, help="Table II: pore parameters of cases",
                 description="Write Table II (STEM.csv, STEM.md, STEM.tex) from the cases' "
                             "pore summaries, with alpha from Table I's CSV.")
    p.add_argument("summaries", nargs="+", help="pore summary files")
    p.add_argument("--alpha", required=True, metavar="EXPONENTS.csv", help="Table I (CSV)")
    p.add_argument("--out", required=True, metavar="STEM", help="output path without suffix")
    _common(p)


def _points(texts, n_axes: int, option: str) -> list[tuple]:
    points = [tuple(t.split(",")) for t in texts]
    bad = [t for t, p in zip(texts, points) if len(p) != n_axes]
    if bad:
        raise ConfigError(f"{option} {bad[0]!r}: give {n_axes} comma-separated axis values")
    return points


def _run_sweep_table(args) -> int:
    skipped = []
    for text in args.skipped:
        values, sep, why = text.partition("=")
        if not sep:
            raise ConfigError(f"--skipped {text!r}: give VALUES=WHY")
        skipped.append((_points([values], len(args.axes), "--skipped")[0], why))
    stages.sweep_table(args.cases, args.out, sweep=args.sweep, axes=args.axes,
                       values=_points(args.point, len(args.axes), "--point"),
                       pore_summaries=args.pores, pores_per_point=args.pores_per_point,
                       skipped=skipped)
    return 0


def _add_sweep(sub) -> None:
    p = _command(sub, "sweep-table", _run_sweep_table, help="the table of a sweep",
                 description="Write a sweep's table (STEM.csv, STEM.md, STEM.tex): one row per "
                             "point with its axis values, Table I's columns and, with --pores, "
                             "Table II's (docs/methods.md section 8).")
    p.add_argument("cases", nargs="+", help="the points' case curves files")
    p.add_argument("--sweep", required=True, help="sweep name")
    p.add_argument("--axes", nargs="+", required=True, help="the sweep's axes")
    p.add_argument("--point", action="append", required=True, metavar="V1,V2,...",
                   help="axis values of one point, once per curves file, in their order")
    p.add_argument("--pores", nargs="+", metavar="SUMMARY.h5",
                   help="the points' pore summaries (same order; K per point with "
                        "--pores-per-point K: one per reading)")
    p.add_argument("--pores-per-point", type=int, default=1, metavar="K",
                   help="pore summaries per point, its readings (default 1): a row each")
    p.add_argument("--skipped", action="append", default=[], metavar="V1,V2,...=WHY",
                   help="a point left out and why (repeatable)")
    p.add_argument("--out", required=True, metavar="STEM", help="output path without suffix")
    _common(p)


# ------------------------------------------------------------------ figures


def _run_plot_curves(args) -> int:
    stages.figure_curves(args.cases, args.kind, args.out)
    return 0


def _run_plot_packing(args) -> int:
    stages.figure_packing(args.packing, args.out, window=args.window, pores_path=args.pores,
                          case=args.case)
    return 0


def _run_plot_pores(args) -> int:
    stages.figure_pore_distributions(args.summaries, args.out)
    return 0


def _run_plot_erosion(args) -> int:
    stages.figure_erosion(args.packing, args.out, ErosionSettings.from_args(args),
                          neighbourhood=args.pores_neighbourhood, count=args.pores_count,
                          case=args.case)
    return 0


def _run_plot_sweep(args) -> int:
    stages.figure_sweep(args.table, args.out, x=args.x, series=args.series, panels=args.panels)
    return 0


def _figure_outputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", action="append", required=True, help="output file (repeatable)")
    _common(p)


def _case_name(p: argparse.ArgumentParser) -> None:
    p.add_argument("--case", metavar="NAME", help="case id in the title (default: the "
                                                  "directory above trial-<k>)")


def _add_plot(sub) -> None:
    p = sub.add_parser("plot", help="figures: curves of cases, a packing, pores",
                       description="Figures as PNG and PDF (give --out once per format).")
    ps = p.add_subparsers(dest="figure", required=True, metavar="FIGURE")
    c = _command(ps, "curves", _run_plot_curves, help="S_smooth vs qR or M vs r/R of cases",
                 description="Cases shifted apart by powers of 10 (none crossing), error "
                             "bands of the trial mean; "
                             "each fit range a thick segment on its curve with the fitted "
                             "power law and its exponent in the legend. A trial's own "
                             "curves file is drawn bare (no band, no fit range).")
    c.add_argument("cases", nargs="+", help="case curves files")
    c.add_argument("--kind", choices=("S", "M"), required=True, help="S(q) or M(r)")
    _figure_outputs(c)
    k = _command(ps, "packing", _run_plot_packing, help="a packing with its disks drawn",
                 description="Disks to scale in the unit square on the pore space in colour; "
                             "at N >= 5000 a second panel zooms into the square where the "
                             "pores (of --pores, else the disks) are densest; the pore disks "
                             "of radius >= a are drawn.")
    k.add_argument("packing", help="packing file (HDF5)")
    k.add_argument("--window", nargs=3, type=float, metavar=("X0", "Y0", "SIDE"),
                   help="show only this square (box units)")
    k.add_argument("--pores", metavar="PORES.h5", help="also draw the pore disks of this file")
    _case_name(k)
    _figure_outputs(k)
    d = _command(ps, "pores", _run_plot_pores, help="pore distributions of cases",
                 description="N_p(r) and N(r) + N_p(r) against r/a of the cases' summaries.")
    d.add_argument("summaries", nargs="+", help="pore summary files")
    _figure_outputs(d)
    e = _command(ps, "erosion", _run_plot_erosion, help="the erosion picture of a packing",
                 description="Steps of the erosion in the window with the most pore disks "
                             "(found on the picture's raster), the pore disks' centres marked.")
    e.add_argument("packing", help="packing file (HDF5)")
    ErosionSettings.add_arguments(e, prefix="erosion-")
    PoreSettings.add_arguments(e, skip=[n for n in PoreSettings.__dataclass_fields__
                                        if n not in ("neighbourhood", "count")])
    _case_name(e)
    _figure_outputs(e)
    w = _command(ps, "sweep", _run_plot_sweep, help="alpha and D_f of a sweep against an axis",
                 description="From a sweep table: alpha (top) and D_f (bottom) against X, a "
                             "series per value of the series axes, a panel per value of the "
                             "panel axes, dashed lines at D, shaded bands D ± 0.03.")
    w.add_argument("table", help="sweep table (CSV)")
    w.add_argument("--x", required=True, help="axis on the x axis")
    w.add_argument("--series", nargs="*", default=[], help="axes of the series")
    w.add_argument("--panels", nargs="*", default=[], help="axes of the panels")
    _figure_outputs(w)


# ------------------------------------------------------------------ main


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="fracpack",
        description="Dense random packings of power-law polydisperse disks and their fractal "
                    "exponents. Box: the unit square; radii and positions in box units.",
        epilog="Every input file is checked against its layout (datasets, types, shapes, "
               "values; a packing also for centres in [0, 1), phi <= 1 and overlaps) and "
               "refused, never repaired, with exit status 2; so is an output path that is an "
               "input, another output, a directory or a device. The outputs of one command are "
               "written as a set: all of them or none.")
    parser.add_argument("--version", action="version", version=f"fracpack {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_packings(sub)
    _add_pores(sub)
    _add_structure(sub)
    _add_sweep(sub)
    _add_plot(sub)
    from .cli_paper import add_paper_commands

    add_paper_commands(sub, _command, _common)
    return parser


#: the arguments that name input files, over all commands
INPUT_ARGS = ("packing", "curves", "cases", "pores", "packings", "summaries", "start", "alpha",
              "table")


def _check_log(args) -> None:
    """--log is opened first: it must be none of the command's files (each stage checks
    its own outputs against its inputs)."""
    if not getattr(args, "log", None):
        return
    inputs = {name: getattr(args, name) for name in INPUT_ARGS if getattr(args, name, None)}
    outputs = {"--out": args.out}
    if hasattr(args, "no_gsd"):
        outputs[stages.GSD_OPTION] = _gsd(args)
    check_outputs(inputs, {"--log": args.log}, others=outputs)


def main(argv=None) -> int:
    from . import ENVIRONMENT_ERROR

    parser = build_parser()
    if ENVIRONMENT_ERROR:
        parser.exit(2, f"fracpack: error: {ENVIRONMENT_ERROR}\n")
    args = parser.parse_args(argv)
    try:
        _check_log(args)
        setup_logging(getattr(args, "log", None), getattr(args, "verbose", False))
        status = args.func(args)
    except ConfigError as err:
        parser.exit(2, f"fracpack: error: {err}\n")
    except WriteFailed as err:
        if not isinstance(err.__cause__, RuntimeError):
            parser.exit(1, f"fracpack: error: {err}\n")
        # HDF5 failed to write (h5py's RuntimeError): h5py's objects of that file crash the
        # interpreter's exit (SIGSEGV), so end here, the message and the log written
        sys.stderr.write(f"fracpack: error: {err}\n")
        logging.shutdown()
        os._exit(1)
    except OSError as err:      # a read-only or missing directory, a full disk elsewhere
        parser.exit(1, f"fracpack: error: {err}\n")
    failed = [h for h in logging.getLogger().handlers if getattr(h, "failure", None)]
    if failed:
        parser.exit(1, f"fracpack: error: the log {failed[0].baseFilename} could not be "
                       f"written: {failed[0].failure}\n")
    return status


if __name__ == "__main__":
    sys.exit(main())
