"""The study's tables, each rendered from rows and one column specification to CSV, Markdown, LaTeX.

Table I (:func:`write_exponents`): exponents alpha and D_f per case, fitted by
:func:`fracpack.fit.curves_exponents` over the fit ranges stored in the case
curve files (``results/{case}/curves.h5``). Table II (:func:`write_pore_table`): the
pore parameters of the case summaries (``results/{case}/pores-summary.h5``,
see :func:`fracpack.stages.summarize_pores`), with alpha from Table I's CSV.

Conventions, the same for both tables
-------------------------------------
- Every table has a ``case`` column and labels protocols from one set
  (:func:`protocol_label`): DT, CP, DT+CP, GAP, then the options, e.g.
  "DT, contact" or "DT, trimmed".
- CSV: every column of the rows, numbers rounded to ``CSV_DIGITS`` significant
  digits and written without float noise (20000, not 20000.0; 100, not
  99.99999999999997); integers exactly. Full precision is not kept in extra
  columns: it is in the HDF5 files the tables are made from. An empty CSV
  cell is a value that does not exist (a spread or error of one trial, an
  alpha that Table I lacks); an exponent whose fit had no range reads
  "no range".
- Markdown and LaTeX (booktabs): the displayed columns; a value with an error
  reads "1.297(6)", the error in the last digit(s). An empty cell reads "—"
  and a note under the table says why.
- In Table I r ranges are shown as r/R times 10^3, as in the study.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from io import StringIO
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import ConfigError, InvalidFile
from .fit import curves_exponents
from .io.atomic import output_set
from .packing import STORED_PROTOCOL

#: significant digits of the numbers in a CSV table
CSV_DIGITS = 6
#: the text of an exponent whose fit range allowed no fit
NO_RANGE = "no range"
#: the text of an empty cell in Markdown and LaTeX (a note says why)
EMPTY = "—"

#: protocol names in tables, by the ``protocol`` attribute of a packing (a config's protocol
#: id is read through :data:`fracpack.packing.STORED_PROTOCOL`)
PROTOCOL_NAMES = {"dt": "DT", "cp": "CP", "dt+cp": "DT+CP", "gap": "GAP"}


# ----------------------------------------------------------------------------
# the renderer: rows (dicts) + a column specification
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Column:
    """One displayed column of a table.

    Attributes
    ----------
    head : str
        Markdown header.
    tex : str
        LaTeX header.
    text : callable
        row (dict) -> the cell's text.
    align : {"l", "r"}
        LaTeX alignment.
    """

    head: str
    tex: str
    text: Callable[[dict], str]
    align: str = "r"


@dataclass(frozen=True)
class Table:
    """What a table shows: CSV keys, displayed columns and the notes under it.

    Attributes
    ----------
    csv : tuple of str
        Row keys written to the CSV, in order (its header).
    columns : tuple of Column
        Columns of the Markdown and LaTeX forms.
    notes : callable
        rows (list of dict) -> list of str, the notes under the table.
    """

    csv: tuple
    columns: tuple
    notes: Callable[[list], list]


def significant(value: float, digits: int) -> str:
    """``value`` rounded to ``digits`` significant digits, positional, no trailing zeros."""
    return np.format_float_positional(float(value), precision=digits, unique=True,
                                      fractional=False, trim="-")


def csv_value(value) -> str:
    """A CSV cell: text as is, integers exactly, other numbers to ``CSV_DIGITS`` digits."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    v = float(value)
    if not math.isfinite(v):
        return ""
    if v.is_integer() and abs(v) < 2**53:
        return str(int(v))
    return f"{v:.{CSV_DIGITS}g}"


def value_error(value, err=None, digits: int = 3) -> str:
    """'1.297(6)': a value with its error in the last digit(s); the value alone without one.

    The error is shown to one significant digit, two when that digit would be
    a 1 (1.215(11), not 1.22(1)); the value to the same decimal place. Text
    passes through (e.g. :data:`NO_RANGE`); a missing value is :data:`EMPTY`;
    without a positive finite error the value is shown to ``digits``
    significant digits.
    """
    if isinstance(value, str):
        return value
    if value is None or not math.isfinite(float(value)):
        return EMPTY
    value = float(value)
    if err is None or not math.isfinite(float(err)) or err <= 0:
        return significant(value, digits)
    dec = -math.floor(math.log10(err))            # err * 10**dec in [1, 10)
    if round(err * 10**dec) == 10:                # 0.0096 rounds to 0.01
        dec -= 1
    if round(err * 10**dec) == 1:
        dec += 1
    dec = min(max(dec, 0), 8)
    return f"{value:.{dec}f}({max(round(err * 10**dec), 1)})"


def to_csv(rows, table: Table) -> str:
    out = StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(table.csv)
    for row in rows:
        w.writerow([csv_value(row.get(k)) for k in table.csv])
    return out.getvalue()


def to_markdown(rows, table: Table) -> str:
    lines = ["| " + " | ".join(c.head for c in table.columns) + " |",
             "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(c.text(row) for c in table.columns) + " |" for row in rows]
    notes = table.notes(rows)
    if notes:
        lines += [""] + [f"{note}  " for note in notes]
    return "\n".join(lines) + "\n"


_TEX_ESCAPES = {"_": r"\_", "&": r"\&", "%": r"\%", "#": r"\#", "^": r"\^{}", "~": r"$\sim$",
                "±": r"$\pm$", "—": "---", "<": r"$<$", ">": r"$>$"}


def tex_escape(text: str) -> str:
    """Text for LaTeX's text mode (the characters of tables' cells and notes)."""
    return "".join(_TEX_ESCAPES.get(ch, ch) for ch in text)


def to_latex(rows, table: Table) -> str:
    """A booktabs tabular; the notes follow it as footnote-size paragraphs."""
    lines = [r"\begin{tabular}{" + "".join(c.align for c in table.columns) + "}", r"\toprule",
             " & ".join(c.tex for c in table.columns) + r" \\", r"\midrule"]
    lines += [" & ".join(tex_escape(c.text(row)) for c in table.columns) + r" \\" for row in rows]
    lines += [r"\bottomrule", r"\end{tabular}"]
    lines += [r"\par{\footnotesize " + tex_escape(note) + "}" for note in table.notes(rows)]
    return "\n".join(lines) + "\n"


def write_table(rows, table: Table, csv_path, md_path, tex_path) -> None:
    """Write the rows as CSV, Markdown and LaTeX, as one set (all three or none)."""
    rows = list(rows)
    with output_set([csv_path, md_path, tex_path]) as tmps:
        for tmp, render in zip(tmps, (to_csv, to_markdown, to_latex)):
            Path(tmp).write_text(render(rows, table))


def protocol_label(attrs) -> str:
    """The protocol of a packing or case as tables name it: "DT", "DT, contact, trimmed"."""
    protocol = str(attrs.get("protocol", "?"))
    stored = STORED_PROTOCOL.get(protocol.lower(), protocol.lower())
    parts = [PROTOCOL_NAMES.get(stored, protocol)]
    placement = str(attrs.get("placement", "uniform"))
    if placement != "uniform":
        parts.append(placement)
    if attrs.get("trimmed", False) or str(attrs.get("trim", "none")) not in ("none", "None"):
        parts.append("trimmed")
    return ", ".join(parts)


def _number(key, digits, scale=1.0):
    """Cell text of a plain number: ``digits`` significant digits, :data:`EMPTY` if missing."""
    return lambda r: value_error(float(r[key]) * scale, None, digits)


def _one_trial_cases(rows):
    return [r["case"] for r in rows if r.get("trials") == 1]


#: the columns that open both tables
_LEADING = (Column("case", "case", lambda r: r["case"], "l"),
            Column("D", r"$D$", _number("D", 4)),
            Column("protocol", "protocol", lambda r: r["protocol"], "l"),
            Column("BC", "BC", lambda r: r["bc"], "l"))


# ----------------------------------------------------------------------------
# Table I: exponents
# ----------------------------------------------------------------------------

#: CSV columns of Table I, in order
COLUMNS = ("case", "D", "protocol", "bc", "N", "ratio", "phi", "trials",
           "alpha", "alpha_err", "alpha_spread", "Rq_min", "Rq_max",
           "D_f", "D_f_err", "D_f_spread", "rR_min", "rR_max")


def exponent_row(case_id: str, data: dict, attrs: dict) -> dict:
    """One Table I row from a case file's datasets and attributes.

    Raises
    ------
    ConfigError
        If the file has no fit ranges or a range holds too few grid points.
    """
    try:
        res = curves_exponents(data, attrs)
    except ConfigError as err:
        raise ConfigError(f"case {case_id}: {err}") from None
    return {"case": case_id, "D": float(attrs.get("D", np.nan)),
            "protocol": protocol_label(attrs), "bc": str(attrs.get("bc", "?")),
            "N": float(attrs.get("N", np.nan)), "ratio": float(attrs.get("ratio", np.nan)),
            # a trimmed case: the kept square's area fraction (phi counts overhangs whole)
            "phi": float(attrs.get("phi_square", attrs.get("phi", np.nan))),
            "phi_whole": float(attrs.get("phi", np.nan)) if "phi_square" in attrs else None,
            "trials": int(attrs.get("trials", data["M_trials"].shape[0])),
            "alpha": res.alpha, "alpha_err": res.alpha_err, "alpha_spread": res.alpha_spread,
            "Rq_min": res.qR_range[0], "Rq_max": res.qR_range[1],
            "D_f": res.D_f, "D_f_err": res.D_f_err, "D_f_spread": res.D_f_spread,
            "rR_min": res.rR_range[0], "rR_max": res.rR_range[1]}


def _exponent_notes(rows):
    notes = ["alpha from S_smooth(q) ~ q^-alpha over q*R in [Rq_min, Rq_max]; D_f from "
             "M(r) ~ r^D_f over r/R in [r_min/R, r_max/R]; the error in parentheses is the "
             "standard error of the slope of the trial-mean curve (the spreads of the "
             "per-trial slopes are in the CSV, alpha_spread and D_f_spread)."]
    one = _one_trial_cases(rows)
    if one:
        notes.append(f"One trial ({', '.join(one)}): no spread; alpha_spread and D_f_spread "
                     "are empty in the CSV.")
    trimmed = [r for r in rows if r.get("phi_whole") is not None]
    if trimmed:
        cases = ", ".join(f"{r['case']}: {r['phi_whole']:.3f}" for r in trimmed)
        notes.append("phi of a trimmed case is the area fraction of the kept square "
                     f"(phi_square); counting the disks that overhang it whole: {cases}.")
    return notes


EXPONENTS = Table(
    csv=COLUMNS,
    columns=_LEADING + (
        Column("N", r"$N$", lambda r: csv_value(r["N"])),
        Column("R/a", r"$R/a$", _number("ratio", 4)),
        Column("phi", r"$\varphi$", lambda r: f"{r['phi']:.3f}"),
        Column("alpha", r"$\alpha$", lambda r: value_error(r["alpha"], r["alpha_err"])),
        Column("Rq_min", r"$Rq_{\min}$", _number("Rq_min", 4)),
        Column("Rq_max", r"$Rq_{\max}$", _number("Rq_max", 4)),
        Column("D_f", r"$D_f$", lambda r: value_error(r["D_f"], r["D_f_err"])),
        Column("r_min/R ×10³", r"$r_{\min}/R\cdot10^{3}$", _number("rR_min", 4, 1e3)),
        Column("r_max/R ×10³", r"$r_{\max}/R\cdot10^{3}$", _number("rR_max", 4, 1e3))),
    notes=_exponent_notes)


def write_exponents(rows, csv_path, md_path, tex_path) -> None:
    """Write Table I as CSV (all columns), Markdown and LaTeX, atomically."""
    write_table(rows, EXPONENTS, csv_path, md_path, tex_path)


def read_csv(path, what: str, columns, **kwargs):
    """A table's CSV as a pandas DataFrame holding ``columns``; ``kwargs`` go to
    ``pandas.read_csv``.

    Raises
    ------
    InvalidFile
        Naming the file, ``what`` it should be, and what is wrong (unreadable, a missing
        column).
    """
    import pandas as pd

    try:
        frame = pd.read_csv(path, **kwargs)
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as err:  # EmptyData too
        raise InvalidFile(path, None, "", f"is not a readable {what} CSV: {err}") from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InvalidFile(path, None, "", f"is not a {what} CSV: it has no column "
                                          f"{', '.join(missing)}")
    return frame


def read_alpha(path) -> dict:
    """Case id -> (alpha, alpha_err) from Table I's CSV (:func:`read_csv`): its ``case`` (or
    ``id``) and ``alpha`` columns, and ``alpha_err`` where it has one."""
    df = read_csv(path, "Table I", ("alpha",))
    key = "case" if "case" in df.columns else "id"
    if key not in df.columns:
        raise InvalidFile(path, None, "", "is not a Table I CSV: it has no column case")
    err = df["alpha_err"] if "alpha_err" in df.columns else [float("nan")] * len(df)
    try:
        return {str(c): (float(a), float(e)) for c, a, e in zip(df[key], df["alpha"], err)}
    except (TypeError, ValueError) as exc:
        raise InvalidFile(path, None, "", f"is not a readable Table I CSV: alpha is no number "
                                          f"({exc})") from None


# ----------------------------------------------------------------------------
# Table II: pores
# ----------------------------------------------------------------------------

#: pore parameters of Table II: (summary attribute, Markdown head, LaTeX head, scale of the
#: displayed value); the CSV has the attribute unscaled and its standard error ``<attr>_sem``
PORE_PARAMETERS = (
    ("one_minus_phi", "1-phi", r"$1-\varphi$", 1.0),
    ("S_pcov", "S_pcov", r"$S_{\rm pcov}$", 1.0),
    ("F_p", "F_p", r"$F_p$", 1.0),
    ("d_over_a", "d/a", r"$d/a$", 1.0),
    ("Np_d", "N_p(d)/1e3", r"$N_p(d)/10^3$", 1e-3),
    ("mean_rp_over_d", "<r>_p/d", r"$\langle r\rangle_p/d$", 1.0),
    ("S_d", "S_d", r"$S_d$", 1.0),
    ("D_p", "D_p", r"$D_p$", 1.0),
    ("D_c", "D_c", r"$D_c$", 1.0),
)
#: CSV columns of Table II, in order
PORE_COLUMNS = (("case", "D", "protocol", "bc", "trials", "N", "ratio", "count", "pixels",
                 "neighbourhood")
                + sum(((k, k + "_sem") for k, *_ in PORE_PARAMETERS), ())
                + ("alpha", "alpha_err", "p_lo", "p_hi", "c_lo", "c_hi", "D_p_fit", "D_c_fit"))


def pores_row(case_id: str, attrs: dict, alpha=None) -> dict:
    """One Table II row from a case summary's attributes.

    Parameters
    ----------
    case_id : str
    attrs : dict
        Attributes of ``pores-summary.h5``.
    alpha : (float, float), optional
        alpha and its error for the case (from :func:`read_alpha`).

    Returns
    -------
    dict
        The ``PORE_COLUMNS``; D_p and D_c are :data:`NO_RANGE` where the
        summary's value is NaN, which for them means that in at least one
        trial the fit had no range (:func:`fracpack.pores.pore_parameters`);
        ``D_p_fit`` and ``D_c_fit`` say why or that D_c is the disks' own
        (:data:`fracpack.pores.FIT_STATUSES`).
    """
    at = dict(attrs)
    row = {"case": case_id, "D": float(at.get("D", np.nan)), "protocol": protocol_label(at),
           "bc": str(at.get("bc", "?")), "trials": int(at.get("trials", 1)),
           "N": float(at.get("N", np.nan)), "count": at.get("count"),
           "pixels": at.get("pixels"), "neighbourhood": at.get("neighbourhood")}
    ratio = at.get("ratio")
    row["ratio"] = float(at["R"] / at["a"] if ratio is None else ratio)   # measured if trimmed
    at["one_minus_phi"], at["one_minus_phi_sem"] = 1.0 - at["phi"], at.get("phi_sem", np.nan)
    for key, *_ in PORE_PARAMETERS:
        row[key], row[key + "_sem"] = float(at[key]), float(at.get(key + "_sem", np.nan))
    for key in ("D_p", "D_c"):
        if not math.isfinite(row[key]):
            row[key], row[key + "_sem"] = NO_RANGE, float("nan")
    row["alpha"], row["alpha_err"] = alpha if alpha is not None else (float("nan"),) * 2
    for key in ("p_lo", "p_hi", "c_lo", "c_hi"):
        row[key] = at.get(key)
    for key in ("D_p_fit", "D_c_fit"):
        row[key] = str(at[key])
    return row


def _pore_exponent(key):
    """Cell text of D_p or D_c: value(error) or :data:`NO_RANGE`; a D_c that is the disks'
    own slope followed by ", disks' D" (:data:`fracpack.pores.FIT_DISKS`, a note says so)."""
    from .pores import FIT_DISKS

    def text(r):
        cell = value_error(r[key], r[key + "_sem"])
        return f"{cell}, {FIT_DISKS}" if r[key + "_fit"] == FIT_DISKS else cell
    return text


def _scaled(key, scale):
    def text(r):
        v, e = r[key], r[key + "_sem"]
        return value_error(v if isinstance(v, str) else v * scale, e * scale)
    return text


def _pore_notes(rows):
    notes = ["value(error): the mean over trials and its standard error in the last digit(s); "
             "a value without an error comes from equal trials or from one trial."]
    one = _one_trial_cases(rows)
    if one:
        notes.append(f"One trial ({', '.join(one)}): no standard errors (empty in the CSV).")
    from .pores.metrics import (DISKS_TOLERANCE, FIT_CURVED, FIT_DISKS, FIT_SHORT,
                                MAX_SLOPE_SPREAD)

    for status, why in ((FIT_SHORT, "the fit points span less than a factor 4 or hold fewer "
                                     "than 10 distinct radii (FIT_MIN_SPAN, FIT_MIN_RADII)"),
                        (FIT_CURVED, "the distribution is not a power law over the range: "
                                     "the local slopes over its thirds spread by more than "
                                     f"{MAX_SLOPE_SPREAD:g} times the slope (e.g. a plateau "
                                     "and a cutoff; MAX_SLOPE_SPREAD)")):
        cases = [f"{r['case']} {k}" for r in rows for k in ("D_p", "D_c")
                 if r[k + "_fit"] == status]
        if cases:
            notes.append(f"no range ({', '.join(cases)}): in at least one trial {why}, so no "
                         "exponent is reported (fracpack.pores.metrics; D_p_fit and D_c_fit "
                         "in the CSV).")
    disks = [r["case"] for r in rows if r["D_c_fit"] == FIT_DISKS]
    if disks:
        notes.append(f"{FIT_DISKS} ({', '.join(disks)}): D_c restates the disks' own D: in at "
                     "least one trial the pores change the slope of N(r) + N_p(r) by less than "
                     f"{DISKS_TOLERANCE:g} from that of N(r) alone.")
    missing = [r["case"] for r in rows if not math.isfinite(r["alpha"])]
    if missing:
        notes.append(f"{EMPTY} in alpha ({', '.join(missing)}): the case is not in Table I.")
    notes.append("alpha from Table I, with the standard error of its slope.")
    return notes


#: the pore reading of a row (its count, or exact), shown where a table holds several
READING = Column("pores", "pores", lambda r: str(r["count"]), "l")
_PORE_VALUES = (tuple(Column(head, tex, _pore_exponent(key) if key in ("D_p", "D_c")
                             else _scaled(key, scale))
                      for key, head, tex, scale in PORE_PARAMETERS))


def _several_readings(rows) -> bool:
    """The rows hold more than one pore reading (the tables then show a pores column)."""
    return len({r["count"] for r in rows}) > 1


def _pores_table(rows) -> Table:
    return Table(
        csv=PORE_COLUMNS,
        columns=_LEADING + ((READING,) if _several_readings(rows) else ()) + (
            Column("N/1e3", r"$N/10^3$", _number("N", 4, 1e-3)),
            Column("R/a", r"$R/a$", _number("ratio", 4)))
        + _PORE_VALUES
        + (Column("alpha", r"$\alpha$", lambda r: value_error(r["alpha"], r["alpha_err"])),),
        notes=_pore_notes)


def write_pore_table(summaries, csv_path, md_path, tex_path, alpha=None) -> None:
    """Write Table II from case summaries as CSV, Markdown and LaTeX, atomically.

    Parameters
    ----------
    summaries : list of (case_id, attrs)
        ``attrs`` of ``pores-summary.h5`` (see :func:`fracpack.stages.summarize_pores`).
    csv_path, md_path, tex_path : path
    alpha : dict, optional
        case id -> (alpha, alpha_err), e.g. from :func:`read_alpha`.
    """
    alpha = alpha or {}
    rows = [pores_row(cid, at, alpha.get(cid)) for cid, at in summaries]
    write_table(rows, _pores_table(rows), csv_path, md_path, tex_path)


# ----------------------------------------------------------------------------
# sweep tables: one row per point, Table I's columns and, with pores, Table II's
# ----------------------------------------------------------------------------

#: CSV columns of a sweep table after its axis columns (``set_<axis>``)
SWEEP_COLUMNS = ("sweep",) + COLUMNS
#: pore columns of a sweep table with pores: the trials with pores, then Table II's
#: reading, parameters, errors and fit ranges
SWEEP_PORE_COLUMNS = ("pore_trials",) + tuple(
    k for k in PORE_COLUMNS[PORE_COLUMNS.index("count"):] if not k.startswith("alpha"))


def sweep_row(sweep: str, axes, values, exponents: dict, pores: dict | None = None) -> dict:
    """One sweep-table row: the point's axis values as configured, its Table I row and,
    with ``pores`` (a Table II row, :func:`pores_row`), its pore columns."""
    row = {"sweep": sweep, **{f"set_{a}": v for a, v in zip(axes, values)}, **exponents}
    if pores is not None:
        row.update({k: pores[k] for k in SWEEP_PORE_COLUMNS[1:]}, pore_trials=pores["trials"])
    return row


def _sweep_table(axes, with_pores: bool, skipped, rows) -> Table:
    # an axis column replaces Table I's column of the same key (D, protocol, BC); R/a and
    # phi stay: they show the values used and reached beside the configured ones
    shown = [c for c in EXPONENTS.columns
             if not (c.head in ("D", "protocol", "BC") and c.head.lower() in
                     {a.lower() for a in axes})]
    # an axis named like a column of the values used or reached (phi) is marked "(set)"
    heads = {c.head.lower() for c in shown}
    axis_columns = tuple(Column(a + (" (set)" if a.lower() in heads else ""),
                                tex_escape(a + (" (set)" if a.lower() in heads else "")),
                                lambda r, a=a: str(r[f"set_{a}"]), "l")
                         for a in axes)
    pore_columns = ()
    if with_pores:
        pore_columns = (((READING,) if _several_readings(rows) else ())
                        + (Column("pore trials", "pore trials", lambda r: str(r["pore_trials"])),)
                        + _PORE_VALUES)

    def notes(rows):
        out = _exponent_notes(rows) + (_pore_notes(rows)[:-1] if with_pores else [])
        out += [f"Left out: {', '.join(f'{a} = {v}' for a, v in zip(axes, values))}: {why}."
                for values, why in skipped]
        return out

    return Table(csv=tuple(f"set_{a}" for a in axes) + SWEEP_COLUMNS
                 + (SWEEP_PORE_COLUMNS if with_pores else ()),
                 columns=(shown[0],) + axis_columns + tuple(shown[1:]) + pore_columns,
                 notes=notes)


def write_sweep(rows, axes, csv_path, md_path, tex_path, *, with_pores=False,
                skipped=()) -> None:
    """Write a sweep table (rows of :func:`sweep_row`) as CSV, Markdown and LaTeX.

    Parameters
    ----------
    rows : list of dict
    axes : sequence of str
        The sweep's axes; the CSV holds each as ``set_<axis>`` (the configured value,
        beside the value used: ``ratio`` is N0^(1/D), ``phi`` the one reached).
    with_pores : bool
        The rows hold pore columns (with several readings: a row per point and reading).
    skipped : sequence of (values, why)
        Points left out, listed in the notes.
    """
    rows = list(rows)
    write_table(rows, _sweep_table(tuple(axes), with_pores, tuple(skipped), rows),
                csv_path, md_path, tex_path)
