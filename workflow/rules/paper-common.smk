# The helpers of paper.smk: the study's tables, which run files each paper figure draws,
# the options of `fracpack plot-paper`, the targets of `rule all`. Needs common.smk.

import os

from fracpack import reproduction as frep

STUDY = os.path.join(os.path.dirname(workflow.main_snakefile), "workflow", "data", "study")
STUDY_TABLES = [os.path.join(STUDY, "table1.csv"), os.path.join(STUDY, "table2.csv")]
PAPER_MEMBERS = frep.figure_members(*(frep.read_study(p) for p in STUDY_TABLES))
PAPER = f"{RESULTS}/figures/paper"


def paper_pores_table():
    return [f"{RESULTS}/tables/pores.csv"] if SCENE.pore_case_ids(listed=True) else []


def paper_inputs(name):
    """The run's files a paper figure draws: its study cases that this run has, by id."""
    kind = frep.FIGURE_KINDS[name]
    have = [sid for sid in PAPER_MEMBERS[name] if sid in SCENE.listed]
    pores_ids = set(SCENE.pore_case_ids(listed=True))
    out = {"study": STUDY_TABLES, "curves": [], "summaries": [], "packings": [], "pores": []}
    if kind in ("structure", "supplement"):
        out["curves"] = [f"{RESULTS}/{sid}/curves.h5" for sid in have]
    if kind == "pores":
        out["summaries"] = [f"{RESULTS}/{sid}/pores-summary.h5" for sid in have
                            if sid in pores_ids]
    if kind in ("supplement", "methods", "trim"):
        out["packings"] = [f"{RESULTS}/{sid}/trial-0/packing.h5" for sid in have]
    if kind == "methods":
        out["pores"] = [f"{RESULTS}/{sid}/trial-0/pores.h5" for sid in have if sid in pores_ids]
    if kind == "erosion":   # the study's case, else the first listed pore case (captioned)
        src = have or SCENE.pore_case_ids(listed=True)[:1] or list(SCENE.listed)[:1]
        out["packings"] = [f"{RESULTS}/{sid}/trial-0/packing.h5" for sid in src[:1]]
    return out


def paper_options(name, input):
    """Options of `fracpack plot-paper`: the inputs by kind, the trim edge, the erosion."""
    words = []
    for key in ("curves", "summaries", "packings", "pores"):
        if input[key]:
            words += [f"--{key}", *input[key]]
    trims = [cid for cid, case in CASES.items() if case.protocol == "trim"
             and case.keys.source in PAPER_MEMBERS["A1"]]
    if name == "A1" and trims:
        words += ["--trim", str(CASES[trims[0]].trim.trim)]
    if name == "algor":
        words += SCENE.erosion.to_argv(prefix="erosion-").split()
    return shlex.join(words)


def paper_targets():
    """What `rule all` needs for the paper's outputs (nothing without report.paper)."""
    if not (SCENE.report.paper and SCENE.listed):
        return []
    figs = [f"{PAPER}/fig-{name}.{ext}" for name in frep.PAPER_FIGURES
            for ext in ("png", "pdf", "rst")]
    tables = [f"{RESULTS}/tables/{stem}.{ext}" for stem in ("reproduction", "study-table1")
              for ext in ("csv", "md", "tex")]
    if paper_pores_table():
        tables += [f"{RESULTS}/tables/study-table2.{ext}" for ext in ("csv", "md", "tex")]
    return tables + figs
