"""The reproduction status: the study's Tables I and II against fracpack's result rows.

Pure functions, DataFrames in and out; no files (the stage that reads and writes them is
:func:`fracpack.stages_paper.reproduction`, its Markdown/CSV/LaTeX form
:data:`fracpack.tables_paper.REPRODUCTION`).

Inputs
------
study tables
    ``table1.csv`` and ``table2.csv`` of the study (arXiv:2504.10095, Tables I and II;
    ``workflow/data/study/``), read **as text** (``dtype=str``) so that the printed
    precision of a value without ± is known.
fracpack tables
    ``tables/exponents.csv`` (Table I, :data:`fracpack.tables.COLUMNS`) and
    ``tables/pores.csv`` (Table II, :data:`fracpack.tables.PORE_COLUMNS`) of a run.

The rules (the same for every row; nothing is typed in per case)
----------------------------------------------------------------
* **Match.** A study row is matched to the fracpack rows of the same protocol
  (:func:`protocol_key`), boundary condition, D (within :data:`D_TOL`; not for GAP, whose D
  is measured on the construction, not set) and R/a (within :data:`RATIO_RTOL`, relative).
  Table II gives no BC: the study's caption says zero for DT, periodic for CP (GAP: zero),
  :func:`table2_bc`. Several matches: the one with the largest N, then the most trials.
  In Table II the first row of a case (its main pore reading) is used.
* **Errors.** The combined error is sqrt(e_study^2 + e_fracpack^2). A study value printed
  without ± carries the rounding of its last printed digit, half a unit
  (:func:`printed_error`: "0.955" -> 0.0005); a fracpack value without error (one trial,
  a deterministic GAP value) carries none. ``z`` = (fracpack - study) / combined error.
* **Verdict** (:func:`verdict`), in this order:
  "not run": no fracpack row matches (no fracpack number is shown);
  "not run at the study's size": fracpack's N < :data:`SIZE_RTOL` x the study's N (numbers
  shown, not judged);
  "no value": the study or fracpack has no number (a fit without range);
  "reproduces": |z| <= :data:`Z_REPRODUCES`;
  "differs": otherwise.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

#: |z| at most this: "reproduces"
Z_REPRODUCES = 2.0
#: D of a study row and a fracpack row agree within this (absolute)
D_TOL = 0.005
#: R/a agree within this fraction (the study's 2205 is fracpack's derived 2206)
RATIO_RTOL = 0.005
#: fracpack's N below this fraction of the study's N: "not run at the study's size"
SIZE_RTOL = 0.99

REPRODUCES, DIFFERS = "reproduces", "differs"
NOT_AT_SIZE, NOT_RUN, NO_VALUE = "not run at the study's size", "not run", "no value"
#: every verdict, in the order of the rules
VERDICTS = (NOT_RUN, NOT_AT_SIZE, NO_VALUE, REPRODUCES, DIFFERS)

#: Table I quantities: (name, study column, study error column, fracpack column,
#: fracpack error column, factor from fracpack's unit to the study's)
TABLE1_QUANTITIES = (
    ("phi", "phi", None, "phi", None, 1.0),
    ("alpha", "alpha", "alpha_err", "alpha", "alpha_err", 1.0),
    ("D_f", "D_f", "D_f_err", "D_f", "D_f_err", 1.0),
)
#: Table II quantities, likewise (fracpack's errors: the standard errors ``*_sem``)
TABLE2_QUANTITIES = (
    ("1 - phi", "one_minus_phi", None, "one_minus_phi", "one_minus_phi_sem", 1.0),
    ("S_pcov", "S_pcov", None, "S_pcov", "S_pcov_sem", 1.0),
    ("d/a", "d_over_a", None, "d_over_a", "d_over_a_sem", 1.0),
    ("N_p(d)/1e3", "Np_d_thousands", None, "Np_d", "Np_d_sem", 1e-3),
    ("<r>_p/d", "mean_rp_over_d", "mean_rp_over_d_err", "mean_rp_over_d",
     "mean_rp_over_d_sem", 1.0),
    ("S_d", "S_d", "S_d_err", "S_d", "S_d_sem", 1.0),
    ("D_p", "D_p", "D_p_err", "D_p", "D_p_sem", 1.0),
    ("D_c", "D_c", "D_c_err", "D_c", "D_c_sem", 1.0),
    ("alpha", "alpha", "alpha_err", "alpha", "alpha_err", 1.0),
)

#: the columns of :func:`reproduction`'s DataFrame, in order
COLUMNS = ("table", "study_id", "D", "protocol", "bc", "ratio", "quantity",
           "study", "study_err", "study_text", "study_N", "case", "fracpack", "fracpack_err", "fracpack_N",
           "trials", "diff", "combined_err", "z", "verdict", "note", "section")

#: the section of docs/results.md that analyses a difference, by table and protocol key
RESULTS_SECTIONS = {("I", "GAP"): "4-gap", ("II", "GAP"): "7-pores",
                    ("I", "DT"): "2-dt-exponents-at-the-studys-sizes-d--15",
                    ("I", "DT, trimmed"): "2-dt-exponents-at-the-studys-sizes-d--15",
                    ("I", "CP"): "6-cp-at-the-studys-size-ratio",
                    ("I", "DT+CP"): "6-cp-at-the-studys-size-ratio",
                    ("II", "DT"): "7-pores", ("II", "CP"): "7-pores"}


def protocol_key(label) -> str:
    """One spelling of a protocol for matching: the study's "DT(0.95)+CP" and fracpack's
    "DT+CP" are "DT+CP"; "DT trimmed" and "DT, trimmed" are "DT, trimmed"."""
    text = re.sub(r"\([^)]*\)", "", str(label)).strip()
    text = re.sub(r"\s*,\s*|\s+", " ", text)
    words = text.split(" ")
    return ", ".join([words[0].upper(), *words[1:]])


def table2_bc(protocol) -> str:
    """The BC of a Table II row: the study's caption (DT zero, CP periodic; GAP zero)."""
    return "periodic" if protocol_key(protocol) in ("CP", "DT+CP") else "zero"


def printed_error(text) -> float:
    """Half a unit of the last printed digit of ``text`` ("0.955" -> 5e-4, "125" -> 0.5).

    NaN for an empty cell.
    """
    text = str(text).strip()
    if not text or text.lower() == "nan":
        return float("nan")
    mantissa = text.lower().split("e")[0]
    exp = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (exp - decimals)


def _number(value) -> float:
    """A cell as a float; NaN for an empty cell or text (e.g. "no range")."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return float("nan")
    return v


def _printed(value, err) -> str:
    """The study's value as printed: "1.52 ± 0.02", "0.955", "" for none."""
    value, err = str(value or "").strip(), str(err or "").strip()
    return f"{value} ± {err}" if value and err else value


def verdict(study, fracpack, combined_err, study_N, fracpack_N, matched=True) -> str:
    """The verdict of one comparison (the module's rules, in their order)."""
    if not matched:
        return NOT_RUN
    if math.isfinite(study_N) and math.isfinite(fracpack_N) and fracpack_N < SIZE_RTOL * study_N:
        return NOT_AT_SIZE
    if not (math.isfinite(study) and math.isfinite(fracpack)):
        return NO_VALUE
    if not (math.isfinite(combined_err) and combined_err > 0):
        return REPRODUCES if fracpack == study else DIFFERS
    return REPRODUCES if abs(fracpack - study) <= Z_REPRODUCES * combined_err else DIFFERS


def match(study_row: dict, fracpack: pd.DataFrame, bc: str):
    """The fracpack row (a Series) matching a study row, or None; and a note on near misses.

    ``fracpack`` has the columns ``case, D, protocol, bc, N, ratio`` (and ``trials``).
    """
    key = protocol_key(study_row["protocol"])
    D, ratio = _number(study_row["D"]), _number(study_row["ratio"])
    if fracpack.empty:
        return None, "no fracpack rows"
    same_protocol = fracpack["protocol"].map(protocol_key) == key
    same_bc = fracpack["bc"].astype(str) == bc
    same_D = (np.abs(fracpack["D"].astype(float) - D) <= D_TOL) if key != "GAP" else True
    same_ratio = np.abs(fracpack["ratio"].astype(float) / ratio - 1.0) <= RATIO_RTOL
    hits = fracpack[same_protocol & same_bc & same_D & same_ratio]
    if hits.empty:
        near = fracpack[same_protocol & same_D & (same_ratio | (fracpack["case"].astype(str)
                                                             == str(study_row["id"])))]
        note = "; ".join(f"fracpack has {r['case']} ({r['protocol']}, {r['bc']} BC, "
                         f"R/a {_number(r['ratio']):.4g}, N {_number(r['N']):.0f})"
                         for _, r in near.iterrows())
        return None, note
    order = hits.assign(_N=hits["N"].astype(float),
                        _t=hits.get("trials", pd.Series(1, index=hits.index)).astype(float))
    best = order.sort_values(["_N", "_t"], ascending=False, kind="stable").iloc[0]
    others = [str(c) for c in hits["case"] if c != best["case"]]
    return best, (f"also matching: {', '.join(others)}" if others else "")


def _rows(table: str, study: pd.DataFrame, fracpack: pd.DataFrame, quantities, N_of, bc_of):
    out = []
    if "case" in fracpack.columns:      # a case's first row: its main pore reading
        fracpack = fracpack.drop_duplicates("case", keep="first")
    for _, s in study.iterrows():
        s = s.to_dict()
        bc = bc_of(s)
        hit, note = match(s, fracpack, bc)
        study_N = N_of(s)
        for name, col, err_col, fcol, ferr_col, scale in quantities:
            sv = _number(s.get(col))
            se = _number(s.get(err_col)) if err_col else float("nan")
            if not math.isfinite(se):
                se = printed_error(s.get(col, ""))
            row = {"table": table, "study_id": s["id"], "D": _number(s["D"]),
                   "protocol": s["protocol"], "bc": bc, "ratio": _number(s["ratio"]),
                   "quantity": name, "study": sv, "study_err": se,
                   "study_text": _printed(s.get(col), s.get(err_col) if err_col else ""),
                   "study_N": study_N,
                   "case": None, "fracpack": float("nan"), "fracpack_err": float("nan"),
                   "fracpack_N": float("nan"), "trials": float("nan"), "diff": float("nan"),
                   "combined_err": float("nan"), "z": float("nan"), "note": note,
                   "section": None}
            if hit is not None:
                fv = _number(hit.get(fcol)) * scale
                fe = _number(hit.get(ferr_col)) * scale if ferr_col else float("nan")
                comb = math.hypot(se if math.isfinite(se) else 0.0,
                                  fe if math.isfinite(fe) else 0.0)
                diff = fv - sv
                row.update(case=hit["case"], fracpack=fv, fracpack_err=fe,
                           fracpack_N=_number(hit.get("N")), trials=_number(hit.get("trials")),
                           diff=diff, combined_err=comb,
                           z=diff / comb if comb > 0 and math.isfinite(diff) else float("nan"))
                if not math.isfinite(fv) and isinstance(hit.get(fcol), str):
                    row["note"] = "; ".join(t for t in (note, f"fracpack: {hit.get(fcol)}") if t)
            row["verdict"] = verdict(row["study"], row["fracpack"], row["combined_err"],
                                     row["study_N"], row["fracpack_N"], matched=hit is not None)
            if row["verdict"] == DIFFERS:
                row["section"] = RESULTS_SECTIONS.get((table, protocol_key(s["protocol"])))
            out.append(row)
    return out


def reproduction(table1: pd.DataFrame, table2: pd.DataFrame, exponents: pd.DataFrame,
                 pores: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per quantity of each row of the study's Tables I and II, with its verdict.

    Parameters
    ----------
    table1, table2 : DataFrame
        The study's tables as text (``pd.read_csv(path, dtype=str, keep_default_na=False)``).
    exponents : DataFrame
        fracpack's Table I rows (``tables/exponents.csv``).
    pores : DataFrame, optional
        fracpack's Table II rows (``tables/pores.csv``); none: every Table II row "not run".

    Returns
    -------
    DataFrame
        The :data:`COLUMNS`: for Table I phi, alpha, D_f; for Table II the pore
        parameters and alpha (:data:`TABLE1_QUANTITIES`, :data:`TABLE2_QUANTITIES`).
    """
    empty = pd.DataFrame(columns=["case", "D", "protocol", "bc", "N", "ratio", "trials"])
    pores = empty if pores is None or pores.empty else pores
    exponents = empty if exponents is None or exponents.empty else exponents
    rows = _rows("I", table1, exponents, TABLE1_QUANTITIES,
                 lambda s: _number(s["N"]), lambda s: str(s["bc"]))
    rows += _rows("II", table2, pores, TABLE2_QUANTITIES,
                  lambda s: _number(s["N_thousands"]) * 1e3, lambda s: table2_bc(s["protocol"]))
    return pd.DataFrame(rows, columns=list(COLUMNS))


#: the columns of a study quantity that :func:`side_by_side` keeps once
READING_KEYS = ("table", "study_id", "D", "protocol", "bc", "ratio", "quantity", "study",
                "study_err", "study_text", "study_N")
#: the columns of :data:`COLUMNS` that :func:`side_by_side` keeps per reading, as
#: ``<column>_<reading>``
READING_VALUES = ("case", "fracpack", "fracpack_err", "fracpack_N", "trials", "z", "verdict",
                  "section")
#: the columns :func:`side_by_side` adds: the second reading less the first, its error and z
SHIFT_COLUMNS = ("shift", "shift_err", "shift_z")


def side_by_side(statuses: dict, *, ran_only: bool = True) -> pd.DataFrame:
    """The reproduction status of several readings (a protocol variant applied to every
    case, e.g. the radii construction) side by side, with what the second moves.

    Parameters
    ----------
    statuses : dict
        Reading name -> :func:`reproduction` of that reading's run (same study tables, so
        the same rows in the same order); the first is the reference.
    ran_only : bool
        Keep only the rows where a reading after the first has a fracpack row.

    Returns
    -------
    DataFrame
        :data:`READING_KEYS`, then ``<column>_<reading>`` for each of :data:`READING_VALUES`
        and reading, then :data:`SHIFT_COLUMNS`: the second reading's value less the first's,
        the combined error sqrt(e_1^2 + e_2^2) (the spread of trial means; NaN where a side
        has none) and their ratio.
    """
    names = list(statuses)
    if len(names) < 2:
        raise ValueError("side_by_side needs two readings or more")
    first = statuses[names[0]]
    for name in names[1:]:
        other = statuses[name]
        if len(other) != len(first) or not (
                other[["table", "study_id", "quantity"]].values
                == first[["table", "study_id", "quantity"]].values).all():
            raise ValueError(f"reading {name!r} has other study rows than {names[0]!r}")
    out = first[list(READING_KEYS)].copy()
    for name in names:
        for col in READING_VALUES:
            out[f"{col}_{name}"] = statuses[name][col].to_numpy()
    a, b = (statuses[n]["fracpack"].astype(float).to_numpy() for n in names[:2])
    ea, eb = (statuses[n]["fracpack_err"].astype(float).to_numpy() for n in names[:2])
    out["shift"] = b - a
    out["shift_err"] = np.hypot(ea, eb)
    with np.errstate(divide="ignore", invalid="ignore"):
        out["shift_z"] = np.where(out["shift_err"] > 0, out["shift"] / out["shift_err"], np.nan)
    if ran_only:
        ran = np.zeros(len(out), dtype=bool)
        for name in names[1:]:
            ran |= (statuses[name]["verdict"] != NOT_RUN).to_numpy()
        out = out[ran]
    return out.reset_index(drop=True)


def summary(status: pd.DataFrame) -> dict:
    """Verdict -> number of rows, every verdict listed (0 where none)."""
    counts = status["verdict"].value_counts()
    return {v: int(counts.get(v, 0)) for v in VERDICTS}


def read_study(path) -> pd.DataFrame:
    """A study table CSV as text (printed precision kept; empty cells are "")."""
    return pd.read_csv(path, dtype=str, keep_default_na=False)


# ----------------------------------------------------------------------------- the figures

#: the paper figures fracpack writes (figures/paper/fig-<name>.png), in the study's order
PAPER_FIGURES = ("methods", "A2", "DT_CP_300", "DT_CP_1500", "DT_CP_2500", "A1", "algor",
                 "pores", "S1", "S2", "pores_comp")
#: the kind of each figure (which drawing and inputs it needs)
FIGURE_KINDS = {"methods": "methods", "A2": "structure", "DT_CP_300": "structure",
                "DT_CP_1500": "structure", "DT_CP_2500": "structure", "A1": "trim",
                "algor": "erosion", "pores": "pores", "S1": "supplement", "S2": "supplement",
                "pores_comp": "pores"}


def figure_members(table1: pd.DataFrame, table2: pd.DataFrame) -> dict:
    """Figure name -> the study's case ids it shows, in order, from the study's tables.

    Structure and supplementary figures: Table I's ``figure`` column. fig-methods: DT zero
    BC, CP periodic and GAP at R/a 1575 (Table I). fig-A1: the trimmed DT case's source (its
    id without "-trim"). fig-algor: the first DT case of Table II. fig-pores: Table II's rows
    at R/a 1575 (CP, DT, GAP); fig-pores_comp: Table II's CP rows at D = 1.5.
    """
    out = {}
    t1 = table1.assign(_key=table1["protocol"].map(protocol_key), _ratio=table1["ratio"].astype(float),
                       _D=table1["D"].astype(float))
    t2 = table2.assign(_key=table2["protocol"].map(protocol_key), _ratio=table2["ratio"].astype(float),
                       _D=table2["D"].astype(float))
    for name in PAPER_FIGURES:
        if FIGURE_KINDS[name] in ("structure", "supplement"):
            out[name] = list(t1.loc[t1["figure"] == name, "id"])
    at1575 = t1[t1["_ratio"] == 1575]
    out["methods"] = [*at1575.loc[(at1575["_key"] == "DT") & (at1575["bc"] == "zero"), "id"][:1],
                      *at1575.loc[(at1575["_key"] == "CP") & (at1575["bc"] == "periodic"), "id"][:1],
                      *at1575.loc[at1575["_key"] == "GAP", "id"][:1]]
    out["A1"] = [i.removesuffix("-trim") for i in t1.loc[t1["_key"] == "DT, trimmed", "id"]][:1]
    out["algor"] = list(t2.loc[t2["_key"] == "DT", "id"])[:1]
    p1575 = t2[t2["_ratio"] == 1575]
    out["pores"] = [*p1575.loc[p1575["_key"] == "CP", "id"], *p1575.loc[p1575["_key"] == "DT", "id"],
                    *p1575.loc[p1575["_key"] == "GAP", "id"]]
    out["pores_comp"] = list(t2.loc[(t2["_key"] == "CP") & (np.abs(t2["_D"] - 1.5) < D_TOL), "id"])
    return {name: out[name] for name in PAPER_FIGURES}
