"""File-to-file stages of the paper's outputs: study-layout tables, reproduction status,
paper figures. Each is what one ``fracpack`` command (:mod:`fracpack.cli_paper`) and one
rule (``workflow/rules/paper.smk``) runs."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from . import io
from . import reproduction as rp
from . import tables_paper as tp
from .stages import table_paths
from .tables import write_table

log = logging.getLogger(__name__)


def _read_table(path) -> pd.DataFrame:
    path = Path(path)
    try:
        return pd.read_csv(path)
    except (ValueError, UnicodeDecodeError, pd.errors.ParserError) as err:
        raise io.InvalidFile(path, None, "", f"is not a readable table CSV: {err}") from None


def reproduction(study_dir, exponents_csv, pores_csv, stem, *,
                 link_base: str | None = "../../docs/results.md") -> pd.DataFrame:
    """The reproduction status, STEM.csv/.md/.tex, from the study's tables (``study_dir``:
    table1.csv, table2.csv) and a run's Table I (and Table II, optional); the DataFrame."""
    study_dir = Path(study_dir)
    t1, t2 = study_dir / "table1.csv", study_dir / "table2.csv"
    outs = table_paths(stem)
    io.check_outputs({"study": [t1, t2], "exponents": exponents_csv, "pores": pores_csv},
                     {"--out": outs})
    status = rp.reproduction(rp.read_study(t1), rp.read_study(t2), _read_table(exponents_csv),
                             _read_table(pores_csv) if pores_csv else None)
    write_table(tp.reproduction_records(status), tp.reproduction_table(link_base), *outs)
    log.info("wrote %s (.md, .tex): %s", outs[0], ", ".join(
        f"{v} {n}" for v, n in rp.summary(status).items()))
    return status


def study_tables(exponents_csv, pores_csv, stem1, stem2=None) -> None:
    """Tables I (STEM1) and II (STEM2, with ``pores_csv``) in the study's layout."""
    outs1 = table_paths(stem1)
    outs2 = table_paths(stem2) if pores_csv else []
    io.check_outputs({"exponents": exponents_csv, "pores": pores_csv},
                     {"--out": outs1 + outs2})
    write_table(tp.study_table1_rows(_read_table(exponents_csv)), tp.STUDY_TABLE1, *outs1)
    log.info("wrote %s (.md, .tex)", outs1[0])
    if pores_csv:
        write_table(tp.study_table2_rows(_read_table(pores_csv)), tp.STUDY_TABLE2, *outs2)
        log.info("wrote %s (.md, .tex)", outs2[0])
