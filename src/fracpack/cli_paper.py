"""The paper's commands of the ``fracpack`` command line: ``reproduction``, ``study-tables``
and ``plot-paper`` (parsing only; the work is in :mod:`fracpack.stages_paper`)."""

from __future__ import annotations


def _run_reproduction(args) -> int:
    from . import stages_paper

    stages_paper.reproduction(args.study, args.exponents, args.pores, args.out,
                              link_base=args.link_base or None)
    return 0


def _run_reproduction_readings(args) -> int:
    from . import stages_paper
    from .errors import ConfigError

    readings = {}
    for item in args.reading:
        name, sep, tables = item.partition("=")
        if not (sep and name and tables) or name in readings:
            raise ConfigError(f"--reading {item!r} must be NAME=TABLES_DIR with a new NAME")
        readings[name] = tables
    if len(readings) < 2:
        raise ConfigError(f"--reading is given {len(readings)} times; give it twice or more "
                          f"(the first is the reference)")
    stages_paper.reproduction_readings(args.study, readings, args.out,
                                       link_base=args.link_base or None)
    return 0


def _run_study_tables(args) -> int:
    from . import stages_paper
    from .errors import ConfigError

    if args.pores and not args.out_pores:
        raise ConfigError("--pores needs --out-pores (the stem of Table II in the study's layout)")
    stages_paper.study_tables(args.exponents, args.pores, args.out, args.out_pores)
    return 0


def _run_plot_paper(args) -> int:
    from . import stages_paper
    from .settings import ErosionSettings

    stages_paper.paper_figure(args.name, args.study, args.out, args.caption,
                              curves=args.curves, summaries=args.summaries,
                              packings=args.packings, pores=args.pores, trim=args.trim,
                              erosion=ErosionSettings.from_args(args))
    return 0


def add_paper_commands(sub, command, common) -> None:
    """Add the paper's subcommands to ``sub`` (``command``, ``common``: fracpack.cli's
    helpers that make a subcommand and add the logging options)."""
    p = command(sub, "reproduction", _run_reproduction,
                help="the reproduction status: the study's Tables I and II against a run's",
                description="Match each row of the study's Tables I and II (STUDY/table1.csv, "
                            "table2.csv) to the run's rows by protocol, BC, D and R/a and write "
                            "STEM.csv, STEM.md and STEM.tex: the study's value, fracpack's with "
                            "its error, N and trials, the difference in combined errors and a "
                            "verdict (reproduces within 2 combined errors, differs, not run at "
                            "the study's size, not run); src/fracpack/reproduction.py.")
    p.add_argument("--study", required=True, metavar="DIR",
                   help="directory of the study's table1.csv and table2.csv "
                        "(workflow/data/study)")
    p.add_argument("--exponents", required=True, metavar="EXPONENTS.csv", help="Table I (CSV)")
    p.add_argument("--pores", metavar="PORES.csv",
                   help="Table II (CSV); without it every Table II row is 'not run'")
    p.add_argument("--link-base", default="../../docs/results.md",
                   help="where a 'differs' verdict links to (docs/results.md seen from the "
                        "output; '' for no links)")
    p.add_argument("--out", required=True, metavar="STEM", help="output path without suffix")
    common(p)

    p = command(sub, "reproduction-readings", _run_reproduction_readings,
                help="the reproduction status of several readings side by side",
                description="The reproduction status (as `fracpack reproduction`) of two or more "
                            "runs that differ by one protocol variant applied to every case "
                            "(e.g. disks: {radii: random}), side by side, with what the second "
                            "moves against the first in combined standard errors; the rows where "
                            "a reading after the first ran.")
    p.add_argument("--study", required=True, metavar="DIR",
                   help="directory of the study's table1.csv and table2.csv")
    p.add_argument("--reading", action="append", required=True, metavar="NAME=TABLES_DIR",
                   help="a reading and its run's tables directory (exponents.csv, pores.csv); "
                        "repeat; the first is the reference")
    p.add_argument("--link-base", default="../../docs/results.md",
                   help="where a 'differs' verdict links to ('' for no links)")
    p.add_argument("--out", required=True, metavar="STEM", help="output path without suffix")
    common(p)

    p = command(sub, "study-tables", _run_study_tables,
                help="Tables I and II in the study's column order and units",
                description="Rewrite a run's Table I (and Table II) CSV in the column order and "
                            "units of the study's tables, as STEM.csv, STEM.md and STEM.tex.")
    p.add_argument("--exponents", required=True, metavar="EXPONENTS.csv", help="Table I (CSV)")
    p.add_argument("--pores", metavar="PORES.csv", help="Table II (CSV)")
    p.add_argument("--out", required=True, metavar="STEM", help="Table I's stem")
    p.add_argument("--out-pores", metavar="STEM", help="Table II's stem")
    common(p)

    from .reproduction import PAPER_FIGURES
    from .settings import ErosionSettings

    p = command(sub, "plot-paper", _run_plot_paper, help="one figure of the study, by name",
                description="Draw one of the study's figures (fig-NAME) from a run's files in "
                            "the study's composition, and its report caption (--caption, "
                            ".rst): what fracpack drew and where it differs from the study "
                            "(N, R/a, trials); a figure's study case without a file is named "
                            "as not run. src/fracpack/plots_paper.py.")
    p.add_argument("name", choices=PAPER_FIGURES, help="the figure")
    p.add_argument("--study", required=True, metavar="DIR",
                   help="directory of the study's table1.csv and table2.csv")
    p.add_argument("--curves", nargs="*", default=[], help="case curves files")
    p.add_argument("--summaries", nargs="*", default=[], help="pore summary files")
    p.add_argument("--packings", nargs="*", default=[], help="trial-0 packing files")
    p.add_argument("--pores", nargs="*", default=[], help="trial-0 pores files")
    p.add_argument("--trim", type=float, default=0.92,
                   help="fig-A1: edge of the kept square (default 0.92)")
    ErosionSettings.add_arguments(p, prefix="erosion-")
    p.add_argument("--caption", required=True, metavar="FILE.rst", help="caption to write")
    p.add_argument("--out", action="append", required=True, help="output file (repeatable)")
    common(p)
