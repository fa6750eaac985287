"""The paper's tables: Tables I and II in the study's layout, and the reproduction status.

Rendered by the project's one table writer (:func:`fracpack.tables.write_table`: CSV,
Markdown, LaTeX as one set). Rows come from fracpack's own Tables I and II
(``tables/exponents.csv``, ``tables/pores.csv``) and from
:func:`fracpack.reproduction.reproduction`; nothing is recomputed here.

Study layout (arXiv:2504.10095)
-------------------------------
Table I: D, protocol, BC, N, R/a, phi, alpha, Rq_min, Rq_max, D_f, r_min/R x 1e3,
r_max/R x 1e3. Table II: D, protocol, N/1e3, R/a, 1 - phi, S_pcov, d/a, N_p(d)/1e3,
<r>_p/d, S_d, D_p, D_c, alpha. The CSV holds the same columns in the same order and
units (errors beside their values, ``*_err``), then ``case`` and ``trials``.
"""

from __future__ import annotations

import math

import pandas as pd

from . import reproduction as rp
from .tables import EMPTY, NO_RANGE, Column, Table, csv_value, significant, value_error


def _num(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def _cell(key, digits=4, scale=1.0):
    """A plain number of the row, ``digits`` significant; text (e.g. "no range") as is."""
    def text(r):
        v = r.get(key)
        if isinstance(v, str) and not _is_number(v):
            return v or EMPTY
        v = _num(v)
        return significant(v * scale, digits) if math.isfinite(v) else EMPTY
    return text


def _fixed(value, decimals):
    v = _num(value)
    return f"{v:.{decimals}f}" if math.isfinite(v) else EMPTY


def _is_number(text) -> bool:
    return math.isfinite(_num(text)) or str(text).lower() == "nan"


def _with_err(key, err_key, scale=1.0):
    def text(r):
        v = r.get(key)
        if isinstance(v, str) and not _is_number(v):
            return v or EMPTY
        v, e = _num(v), _num(r.get(err_key))
        return value_error(v * scale if math.isfinite(v) else None, e * scale)
    return text


def _records(df: pd.DataFrame) -> list[dict]:
    return [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
            for r in df.to_dict("records")]


# ----------------------------------------------------------------------------- Table I

STUDY_TABLE1_CSV = ("D", "protocol", "bc", "N", "ratio", "phi", "alpha", "alpha_err", "Rq_min",
                    "Rq_max", "D_f", "D_f_err", "rR_min_e3", "rR_max_e3", "case", "trials")


def study_table1_rows(exponents: pd.DataFrame) -> list[dict]:
    """fracpack's Table I rows in the study's units (r range x 1e3)."""
    rows = _records(exponents)
    for r in rows:
        r["rR_min_e3"] = _num(r.get("rR_min")) * 1e3
        r["rR_max_e3"] = _num(r.get("rR_max")) * 1e3
    return rows


def _trials_note(rows, what="the fit of the trial-mean curve and the standard error of its "
                             "slope"):
    return [f"value(error): {what}, in the last digit(s); trials per case: "
            + ", ".join(f"{r['case']} {csv_value(r.get('trials'))}" for r in rows) + "."]


STUDY_TABLE1 = Table(
    csv=STUDY_TABLE1_CSV,
    columns=(Column("D", r"$D$", _cell("D", 3)),
             Column("protocol", "protocol", lambda r: str(r["protocol"]), "l"),
             Column("BC", "BC", lambda r: str(r["bc"]), "l"),
             Column("N", r"$N$", lambda r: csv_value(r.get("N"))),
             Column("R/a", r"$R/a$", _cell("ratio", 4)),
             Column("phi", r"$\varphi$", lambda r: _fixed(r.get("phi"), 3)),
             Column("alpha", r"$\alpha$", _with_err("alpha", "alpha_err")),
             Column("Rq_min", r"$Rq_{\min}$", _cell("Rq_min", 4)),
             Column("Rq_max", r"$Rq_{\max}$", _cell("Rq_max", 5)),
             Column("D_f", r"$D_f$", _with_err("D_f", "D_f_err")),
             Column("r_min/R ×10³", r"$r_{\min}/R\times10^{3}$", _cell("rR_min_e3", 4)),
             Column("r_max/R ×10³", r"$r_{\max}/R\times10^{3}$", _cell("rR_max_e3", 4))),
    notes=lambda rows: ["Table I of arXiv:2504.10095 in its column order and units, "
                        "made by fracpack (tables/exponents.csv)."] + _trials_note(rows))


# ----------------------------------------------------------------------------- Table II

STUDY_TABLE2_CSV = ("D", "protocol", "N_thousands", "ratio", "one_minus_phi",
                    "one_minus_phi_err", "S_pcov", "S_pcov_err", "d_over_a", "d_over_a_err",
                    "Np_d_thousands", "Np_d_thousands_err", "mean_rp_over_d",
                    "mean_rp_over_d_err", "S_d", "S_d_err", "D_p", "D_p_err", "D_c", "D_c_err",
                    "alpha", "alpha_err", "case", "bc", "trials", "count")
_T2_KEYS = ("one_minus_phi", "S_pcov", "d_over_a", "mean_rp_over_d", "S_d", "D_p", "D_c")


def study_table2_rows(pores: pd.DataFrame) -> list[dict]:
    """fracpack's Table II rows (each case's first, main, reading) in the study's units."""
    if "case" in pores.columns:
        pores = pores.drop_duplicates("case", keep="first")
    rows = _records(pores)
    for r in rows:
        r["N_thousands"] = _num(r.get("N")) * 1e-3
        r["Np_d_thousands"] = _num(r.get("Np_d")) * 1e-3
        r["Np_d_thousands_err"] = _num(r.get("Np_d_sem")) * 1e-3
        for k in _T2_KEYS:
            r[k + "_err"] = r.get(k + "_sem")
    return rows


STUDY_TABLE2 = Table(
    csv=STUDY_TABLE2_CSV,
    columns=(Column("D", r"$D$", _cell("D", 3)),
             Column("protocol", "protocol", lambda r: str(r["protocol"]), "l"),
             Column("N/1e3", r"$N/10^3$", _cell("N_thousands", 4)),
             Column("R/a", r"$R/a$", _cell("ratio", 4)),
             Column("1 - phi", r"$1-\varphi$", _with_err("one_minus_phi", "one_minus_phi_err")),
             Column("S_pcov", r"$S_{\rm pcov}$", _with_err("S_pcov", "S_pcov_err")),
             Column("d/a", r"$d/a$", _with_err("d_over_a", "d_over_a_err")),
             Column("N_p(d)/1e3", r"$N_p(d)/10^3$",
                    _with_err("Np_d_thousands", "Np_d_thousands_err")),
             Column("<r>_p/d", r"$\langle r\rangle_p/d$",
                    _with_err("mean_rp_over_d", "mean_rp_over_d_err")),
             Column("S_d", r"$S_d$", _with_err("S_d", "S_d_err")),
             Column("D_p", r"$D_p$", _with_err("D_p", "D_p_err")),
             Column("D_c", r"$D_c$", _with_err("D_c", "D_c_err")),
             Column("alpha", r"$\alpha$", _with_err("alpha", "alpha_err"))),
    notes=lambda rows: (["Table II of arXiv:2504.10095 in its column order and units, made "
                         "by fracpack (tables/pores.csv, each case's main pore reading); BC: "
                         + ", ".join(f"{r['case']} {r.get('bc')}" for r in rows) + "."]
                        + _trials_note(rows, "the mean over trials and its standard error "
                                             "(alpha: Table I's fit)")
                        + ([f"{NO_RANGE}: the fit had no range in at least one trial."]
                           if any(r.get(k) == NO_RANGE for r in rows for k in ("D_p", "D_c"))
                           else [])))


# ----------------------------------------------------------------------------- reproduction

def _fracpack_cell(r):
    if r["verdict"] == rp.NOT_RUN:
        return rp.NOT_RUN
    if r.get("fracpack") is None:
        return EMPTY
    return value_error(r["fracpack"], r.get("fracpack_err"))


def _study_cell(r):
    """The study's value as printed (a value without ± carries its rounding as error)."""
    return r.get("study_text") or EMPTY


def _z_cell(r):
    z = r.get("z")
    return EMPTY if z is None or r["verdict"] == rp.NOT_RUN else f"{z:+.1f}"


def _N_cell(r):
    s = csv_value(r.get("study_N"))
    f = csv_value(r.get("fracpack_N")) if r["verdict"] != rp.NOT_RUN else EMPTY
    t = csv_value(r.get("trials")) if r["verdict"] != rp.NOT_RUN else EMPTY
    return f"{s} / {f or EMPTY} ({t or EMPTY})"


def verdict_cell(link_base: str | None):
    def text(r):
        v = r["verdict"]
        if v == rp.DIFFERS and r.get("section") and link_base is not None:
            return f"[{v}]({link_base}#{r['section']})"
        return v
    return text


def _reproduction_notes(rows):
    counts = {v: sum(r["verdict"] == v for r in rows) for v in rp.VERDICTS}
    notes = ["Verdicts (computed by fracpack.reproduction, none typed in): "
             + ", ".join(f"{v} {n}" for v, n in counts.items()) + "."]
    notes.append(f"reproduces: |fracpack - study| <= {rp.Z_REPRODUCES:g} combined errors, "
                 "sqrt(e_study^2 + e_fracpack^2); a study value printed without ± carries half "
                 "a unit of its last digit; fracpack's error is the standard error of the "
                 "trial-mean fit (Table I) or of the trial mean (Table II), none for one trial.")
    notes.append(f"{rp.NOT_AT_SIZE}: fracpack's N is below {rp.SIZE_RTOL:g} of the study's "
                 f"(numbers shown, not judged); {rp.NOT_RUN}: no fracpack case of the study "
                 f"row's protocol, BC, D and R/a; {rp.NO_VALUE}: one side gives no number.")
    notes.append("N column: study N / fracpack N (fracpack trials). Table II's BC follows the "
                 "study's caption: zero for DT and GAP, periodic for CP.")
    for r in rows:
        if r.get("note") and r["quantity"] in ("phi", "1 - phi"):
            notes.append(f"Table {r['table']}, {r['study_id']}: {r['note']}.")
    return notes


def reproduction_table(link_base: str | None = "../../docs/results.md") -> Table:
    """The reproduction status's Table; ``link_base``: where "differs" links to."""
    return Table(
        csv=rp.COLUMNS,
        columns=(Column("table", "table", lambda r: str(r["table"]), "l"),
                 Column("study row", "study row", lambda r: str(r["study_id"]), "l"),
                 Column("quantity", "quantity", lambda r: str(r["quantity"]), "l"),
                 Column("study", "study", _study_cell),
                 Column("fracpack", "fracpack", _fracpack_cell),
                 Column("N: study / fracpack (trials)", "N study / fracpack (trials)", _N_cell),
                 Column("z", "$z$", _z_cell),
                 Column("verdict", "verdict", verdict_cell(link_base), "l")),
        notes=_reproduction_notes)


def reproduction_records(status: pd.DataFrame) -> list[dict]:
    """The rows of :func:`fracpack.reproduction.reproduction` for the table writer."""
    rows = _records(status)
    for r in rows:
        if r["verdict"] == rp.NOT_RUN:      # never a fracpack number where nothing ran
            for k in ("case", "fracpack", "fracpack_err", "fracpack_N", "trials", "diff",
                      "combined_err", "z"):
                r[k] = None
    return rows


# ----------------------------------------------------------------------------- readings

def _reading_row(r, name):
    """The row of one reading of :func:`fracpack.reproduction.side_by_side`, with the
    reproduction status's keys (so the status's cells render it)."""
    return {**r, **{col: r.get(f"{col}_{name}") for col in rp.READING_VALUES}}


def _shift_cell(r):
    shift = r.get("shift")
    if shift is None:
        return EMPTY
    text = ("+" if shift > 0 else "") + value_error(shift, r.get("shift_err"))
    z = r.get("shift_z")
    return text + (f", z {z:+.1f}" if z is not None else "")


def readings_table(names, link_base: str | None = "../../docs/results.md") -> Table:
    """The reproduction status of several readings side by side (``names``: the readings,
    the first the reference), and what the second moves."""
    names = list(names)
    per = []
    for name in names:
        per += [Column(f"fracpack ({name})", f"fracpack ({name})",
                       lambda r, n=name: _fracpack_cell(_reading_row(r, n))),
                Column(f"z ({name})", f"$z$ ({name})",
                       lambda r, n=name: _z_cell(_reading_row(r, n))),
                Column(f"verdict ({name})", f"verdict ({name})",
                       lambda r, n=name: verdict_cell(link_base)(_reading_row(r, n)), "l")]
    trials = Column("N: study / " + " / ".join(names) + " (trials)", "N (trials)",
                    lambda r: " / ".join([csv_value(r.get("study_N"))] + [
                        f"{csv_value(r.get(f'fracpack_N_{n}')) or EMPTY} "
                        f"({csv_value(r.get(f'trials_{n}')) or EMPTY})" for n in names]))
    return Table(
        csv=rp.READING_KEYS + tuple(f"{c}_{n}" for n in names for c in rp.READING_VALUES)
        + rp.SHIFT_COLUMNS,
        columns=(Column("table", "table", lambda r: str(r["table"]), "l"),
                 Column("study row", "study row", lambda r: str(r["study_id"]), "l"),
                 Column("quantity", "quantity", lambda r: str(r["quantity"]), "l"),
                 Column("study", "study", _study_cell), *per, trials,
                 Column(f"{names[1]} - {names[0]}", f"{names[1]} $-$ {names[0]}", _shift_cell)),
        notes=lambda rows: [
            f"Each reading is a whole run with one protocol variant applied to every case "
            f"({', '.join(names)}); verdicts as in the reproduction status (fracpack."
            f"reproduction, none typed in). Last column: the {names[1]} value less the "
            f"{names[0]} value ± the combined standard error of the two trial means, and z, "
            f"their ratio."])


def readings_records(table: pd.DataFrame, names) -> list[dict]:
    """The rows of :func:`fracpack.reproduction.side_by_side` for the table writer (no
    fracpack number of a reading that did not run)."""
    rows = _records(table)
    for r in rows:
        for n in names:
            if r[f"verdict_{n}"] == rp.NOT_RUN:
                for c in ("case", "fracpack", "fracpack_err", "fracpack_N", "trials", "z"):
                    r[f"{c}_{n}"] = None
                r.update(shift=None, shift_err=None, shift_z=None)
    return rows
