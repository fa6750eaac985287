"""File-to-file stages of the paper's outputs: study-layout tables, reproduction status,
paper figures. Each is what one ``fracpack`` command (:mod:`fracpack.cli_paper`) and one
rule (``workflow/rules/paper.smk``) runs."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from .errors import ConfigError, InvalidFile
from .io import layouts
from .io.atomic import check_outputs
from . import reproduction as rp
from . import tables_paper as tp
from .stages import table_paths
from .tables import write_table

log = logging.getLogger(__name__)


#: columns a run's table must have, with numbers in the numeric ones
_KEYS, _NUMERIC = ("case", "protocol", "bc"), ("D", "N", "ratio")


def _read_table(path) -> pd.DataFrame:
    """A run's Table I or II CSV, refused (naming the column) without its key columns."""
    path = Path(path)
    try:
        df = pd.read_csv(path)
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as err:
        raise InvalidFile(path, None, "", f"is not a readable table CSV: {err}") from None
    for col in _KEYS + _NUMERIC:
        if col not in df.columns:
            raise InvalidFile(path, None, "", f"has no column {col!r} (a fracpack Table I "
                                                 f"or II CSV has {', '.join(_KEYS + _NUMERIC)})")
    for col in _NUMERIC:
        bad = pd.to_numeric(df[col], errors="coerce").isna() & df[col].notna()
        if bad.any():
            raise InvalidFile(path, None, "", f"column {col!r} holds a non-number "
                                                 f"({df[col][bad].iloc[0]!r})")
    return df


def _study_paths(study_dir) -> tuple:
    study_dir = Path(study_dir)
    return study_dir / "table1.csv", study_dir / "table2.csv"


def _status(study_paths, exponents_csv, pores_csv) -> pd.DataFrame:
    t1, t2 = study_paths
    return rp.reproduction(rp.read_study(t1), rp.read_study(t2), _read_table(exponents_csv),
                           _read_table(pores_csv) if pores_csv else None)


def reproduction(study_dir, exponents_csv, pores_csv, stem, *,
                 link_base: str | None = "../../docs/results.md") -> pd.DataFrame:
    """The reproduction status, STEM.csv/.md/.tex, from the study's tables (``study_dir``:
    table1.csv, table2.csv) and a run's Table I (and Table II, optional); the DataFrame."""
    study = _study_paths(study_dir)
    outs = table_paths(stem)
    check_outputs({"study": list(study), "exponents": exponents_csv, "pores": pores_csv},
                  {"--out": outs})
    status = _status(study, exponents_csv, pores_csv)
    write_table(tp.reproduction_records(status), tp.reproduction_table(link_base), *outs)
    log.info("wrote %s (.md, .tex): %s", outs[0], ", ".join(
        f"{v} {n}" for v, n in rp.summary(status).items()))
    return status


def reproduction_readings(study_dir, readings: dict, stem, *,
                          link_base: str | None = "../../docs/results.md") -> pd.DataFrame:
    """The reproduction status of several readings side by side, STEM.csv/.md/.tex
    (:func:`fracpack.reproduction.side_by_side`); the DataFrame.

    ``readings``: reading name -> the ``tables`` directory of that reading's run (its
    exponents.csv, and pores.csv where it has one); the first is the reference.
    """
    study = _study_paths(study_dir)
    outs = table_paths(stem)
    tables = {name: (Path(d) / "exponents.csv", Path(d) / "pores.csv")
              for name, d in readings.items()}
    for name, (exponents, _) in tables.items():
        if not exponents.is_file():
            raise ConfigError(f"--reading {name}: {exponents} does not exist (a reading's "
                              f"directory is its run's tables/, with exponents.csv)")
    check_outputs({"study": list(study), **{f"--reading {n}": t[0] for n, t in tables.items()}},
                  {"--out": outs})
    statuses = {n: _status(study, e, p if p.exists() else None) for n, (e, p) in tables.items()}
    table = rp.side_by_side(statuses)
    write_table(tp.readings_records(table, list(readings)),
                tp.readings_table(list(readings), link_base), *outs)
    log.info("wrote %s (.md, .tex): %d rows where %s ran", outs[0], len(table),
             ", ".join(list(readings)[1:]))
    return table


def study_tables(exponents_csv, pores_csv, stem1, stem2=None) -> None:
    """Tables I (STEM1) and II (STEM2, with ``pores_csv``) in the study's layout."""
    outs1 = table_paths(stem1)
    outs2 = table_paths(stem2) if pores_csv else []
    check_outputs({"exponents": exponents_csv, "pores": pores_csv},
                     {"--out": outs1 + outs2})
    write_table(tp.study_table1_rows(_read_table(exponents_csv)), tp.STUDY_TABLE1, *outs1)
    log.info("wrote %s (.md, .tex)", outs1[0])
    if pores_csv:
        write_table(tp.study_table2_rows(_read_table(pores_csv)), tp.STUDY_TABLE2, *outs2)
        log.info("wrote %s (.md, .tex)", outs2[0])


# ----------------------------------------------------------------------------- figures

def _study_sizes(study_dir) -> dict:
    """Study id -> (N, R/a) from the study's tables (Table I first)."""
    t1, t2 = (rp.read_study(Path(study_dir) / f"table{k}.csv") for k in (1, 2))
    sizes = {r["id"]: (float(r["N_thousands"]) * 1e3, float(r["ratio"])) for _, r in t2.iterrows()}
    sizes.update({r["id"]: (float(r["N"]), float(r["ratio"])) for _, r in t1.iterrows()})
    return sizes


def _caption(name, members, drawn: dict, sizes: dict, extra=()) -> str:
    """The report caption of a paper figure: what fracpack drew against the study's setup."""
    from .plots_paper import protocol_of

    lines = [f"The study's figure {name} (arXiv:2504.10095), made by fracpack from this "
             f"run's files.", ""]
    for sid in members:
        N, ratio = sizes.get(sid, (float("nan"),) * 2)
        if sid not in drawn:
            lines.append(f"* {sid} (study: N = {N:.0f}, R/a = {ratio:.4g}): **not run** in this "
                         f"run (no case {sid}); named on the figure, not drawn.")
            continue
        at = drawn[sid]
        fN, fr = float(at.get("N", float("nan"))), float(at.get("ratio", float("nan")))
        diffs = []
        if N == N and fN == fN and fN < rp.SIZE_RTOL * N:
            diffs.append(f"reduced N: {fN:.0f} against the study's {N:.0f}")
        if ratio == ratio and fr == fr and abs(fr / ratio - 1) > rp.RATIO_RTOL:
            diffs.append(f"reduced R/a: {fr:.4g} against the study's {ratio:.4g}")
        trials = at.get("trials")
        lines.append(f"* {sid}: fracpack {protocol_of(at)}, {at.get('bc', '?')} BC, "
                     f"N = {fN:.0f}, R/a = {fr:.4g}"
                     + (f", {int(trials)} trial{'s' if int(trials) != 1 else ''}"
                        if trials is not None else "")
                     + (f" (study: N = {N:.0f}, R/a = {ratio:.4g})" if N == N else "")
                     + ("; " + "; ".join(diffs) if diffs else "") + ".")
    lines += ["", *extra]
    return "\n".join(lines).rstrip() + "\n"


def _error_words(drawn: dict) -> str:
    """The caption's words on the red error curves: which cases have one (two trials or
    more) and which not (one packing)."""
    one = [sid for sid, a in drawn.items() if int(a.get("trials", 1)) < 2]
    words = ""
    if len(one) < len(drawn):
        words += ("; red: the standard error of the trial mean (the error after averaging "
                  "over trials), shifted with its curve"
                  + (", each case's in its own shade of red and dash pattern (named in the "
                     "legend)" if len(drawn) - len(one) > 1 else ""))
    if one:
        words += f"; no error curve for {', '.join(one)} (one trial)"
    return words


def paper_figure(name, study_dir, outs, caption, *, curves=(), summaries=(), packings=(),
                 pores=(), trim: float = 0.92, erosion=None) -> None:
    """One study figure (:data:`fracpack.reproduction.PAPER_FIGURES`) to ``outs`` and its
    report caption to ``caption`` (.rst), from the run's files.

    Inputs are matched to the figure's study cases (:func:`fracpack.reproduction.
    figure_members`) by case id; a member without a file is named on the figure and in the
    caption as not run. ``curves``: case curves files; ``summaries``: pore summaries;
    ``packings``/``pores``: trial packings and their pores files (trial 0 is drawn).
    """
    from . import plots_paper as pp
    from .plots import ZOOM_N
    from .stages import FITTED_CURVES, _read_cases, trial_case

    if name not in rp.PAPER_FIGURES:
        from .errors import ConfigError
        raise ConfigError(f"figure {name!r}: choose one of {', '.join(rp.PAPER_FIGURES)}")
    study_dir = Path(study_dir)
    t1, t2 = rp.read_study(study_dir / "table1.csv"), rp.read_study(study_dir / "table2.csv")
    members = rp.figure_members(t1, t2)[name]
    kind = rp.FIGURE_KINDS[name]
    outs = [Path(p) for p in outs]
    check_outputs({"curves": list(curves), "summaries": list(summaries),
                      "packings": list(packings), "pores": list(pores)},
                     {"--out": outs + [Path(caption)]})
    sizes = _study_sizes(study_dir)
    cur = {cid: (d, a) for cid, d, a in _read_cases(curves, FITTED_CURVES)}
    summ = {cid: (d, a) for cid, d, a in _read_cases(summaries, layouts.PORE_SUMMARY)}
    packs = {trial_case(p): p for p in packings}
    pore_files = {trial_case(p): p for p in pores}
    title = f"fig-{name} (arXiv:2504.10095), made by fracpack"
    extra = []
    if kind == "structure":
        cases = [(sid, *cur[sid]) for sid in members if sid in cur]
        drawn = {sid: a for sid, _, a in cases}
        missing = [s for s in members if s not in cur]
        pp.draw(pp.structure_figure, outs, cases, missing=missing, title=title)
        extra = ["(a) smoothed S(q) against qR, (b) M(r) against r/R; "
                 + ("curve k multiplied by 10^k; " if len(cases) > 1 else "")
                 + "dotted vertical lines: the case's fit range" + _error_words(drawn)
                 + (f". {pp.style_key(list(drawn.values()))}." if drawn else ".")]
        Ns = [float(a["N"]) for a in drawn.values() if "N" in a]
        if len(Ns) > 1 and max(Ns) > 2 * min(Ns):
            extra.append(f"The cases' N differ ({min(Ns):.0f} to {max(Ns):.0f}; M(r) counts "
                         "disks): the study's shift by 10 need not keep their curves apart.")
    elif kind == "pores":
        cases = [(sid, *summ[sid]) for sid in members if sid in summ]
        drawn = {sid: a for sid, _, a in cases}
        missing = [s for s in members if s not in summ]
        colours = pp.sequence_colours(len(cases)) if name == "pores_comp" else None
        pp.draw(pp.pores_figure, outs, cases, colours=colours, missing=missing, title=title)
        extra = ["(a) the cumulative pore-size distribution N_p(r) for r >= a, (b) N(r) + "
                 "N_p(r), the trial means of the pore summaries; case k multiplied by 10^k."
                 + (" CP red, DT black, GAP blue." if name == "pores" else
                    " One colour per size ratio, dark to light in the legend's order.")]
        if drawn:       # the raster's resolution decides how far N_p(r) reaches in r/a
            extra.append("Pores on a P x P raster of pixel eps = 1/P (the study states P = "
                         "16384 and a/eps 5 to 7; packings of its N, R/a and phi have a "
                         "smaller a/eps at that P: docs/results.md section 7): " + "; ".join(
                             f"{sid} P = {int(a['pixels'])}, a/eps = "
                             f"{float(a['a']) * int(a['pixels']):.2g}"
                             for sid, a in drawn.items() if "pixels" in a and "a" in a) + ".")
        gaps = [sid for sid, a in drawn.items() if a.get("protocol") == "gap"]
        if gaps:        # a referee's first question about GAP's long N_p(r)
            extra.append(f"{', '.join(gaps)}: the window keeps the circles wholly inside it, "
                         "so its walls leave holes where the circles they cut were, and the "
                         "long tail of its N_p(r) is the pores of those holes, not of the "
                         "gaps between circles (docs/results.md section 7, GAP's pores).")
    elif kind == "supplement":
        rows, drawn = [], {}
        for sid in members:
            pk = None
            if sid in packs:
                p = layouts.read_packing(packs[sid])
                pk = (p.positions, p.radii, p.bc)
            if sid in cur:
                drawn[sid] = cur[sid][1]
            rows.append((sid, cur.get(sid), pk))
        pp.draw(pp.supplement_figure, outs, rows, title=title)
        extra = ["Rows: the study's cases; columns: the packing (trial 0), smoothed S(q) with "
                 "its fit borders (dotted), M(r) likewise" + _error_words(drawn) + "."]
    elif kind == "methods":
        panels, drawn = [], {}
        for sid in members:
            if sid not in packs:
                panels.append((f"{sid}: not run", None, None, None, None))
                continue
            p = layouts.read_packing(packs[sid])
            pr_ = None
            if sid in pore_files:
                d, _ = layouts.read_h5(pore_files[sid], layouts.PORES)
                pr_ = (d["centers"], d["radii"])
            at = dict(p.attrs, N=p.N)
            drawn[sid] = at
            panels.append((pp.case_label(sid, at), p.positions, p.radii, p.bc, pr_))
        pp.draw(pp.methods_figure, outs, panels, title=title)
        extra = ["(a) DT with zero BC, (b) CP periodic, (c) GAP, trial 0 of each: disks dark "
                 "with light borders on the pore space (yellow), the pore disks of radius >= a "
                 "in translucent purple (those too small to see at the scale of a view marked "
                 f"by a dot). A packing of at least {ZOOM_N} disks gets a second panel below "
                 "it: the square marked red on it, where the pore disks are densest, zoomed so "
                 "that the disks' borders can be told apart."]
    elif kind == "trim":
        drawn = {}
        sid = members[0] if members else None
        if sid in packs:
            p = layouts.read_packing(packs[sid])
            drawn[sid] = dict(p.attrs, N=p.N)
            kept = pp.draw(pp.trim_figure, outs, p.positions, p.radii, trim, title=None)
            extra = [f"The boundary-trimmed construction of {sid} (trial 0): the disks whose "
                     f"centres lie outside the centred square of edge {trim:g} (outlined) are "
                     f"removed (red); {kept} of {p.N} kept."]
        else:
            pp.draw(pp.methods_figure, outs, [(f"{sid}: not run", None, None, None, None)])
    elif kind == "erosion":
        from . import pores as pr
        from .settings import ErosionSettings

        drawn = {}
        sid = members[0] if members else None
        source = sid if sid in packs else (next(iter(packs)) if packs else None)
        if source is None:
            pp.draw(pp.methods_figure, outs, [(f"{sid}: not run", None, None, None, None)])
        else:
            e = erosion or ErosionSettings()
            p = layouts.read_packing(packs[source])
            steps = len(pp.EROSION_COLOURS)
            win = pr.erosion_window(p.positions, p.radii, p.bc, pixels=e.pixels, size=e.size,
                                    min_steps=steps)
            shown = int(min(steps, win.map.max()))      # the steps the window reaches
            drawn[sid if source == sid else source] = dict(p.attrs, N=p.N)
            pp.draw(pp.erosion_figure, outs, win.map, eps=1.0 / e.pixels, origin=win.origin,
                    title=f"erosion of {source} (trial 0), {e.pixels} x {e.pixels} pixels")
            extra = [f"The erosion illustrated on {source} (trial 0) at {e.pixels} pixels: the "
                     f"mass added at steps 1-{shown} in "
                     f"{', '.join(pp.EROSION_COLOURS[:shown])}, in the {e.size} x {e.size} "
                     f"pixel window with the most pore disks of at least {steps} steps"
                     + ("" if shown == steps else f" (none is that deep: of the deepest, "
                        f"{shown})") + "."
                     + ("" if source == sid else f" The study's case {sid} was not run: drawn "
                        f"from {source}.")]
    Path(caption).write_text(_caption(name, members, drawn, sizes, extra))
    log.info("wrote %s and %s", ", ".join(map(str, outs)), caption)

