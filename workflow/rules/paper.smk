# The paper's outputs (config `report: {paper: true}`): the study's figures, one file each,
# under figures/paper/ with a caption each; Tables I and II in the study's layout; the
# reproduction status against the study's published values (workflow/data/study, with the
# citation). Needs report.smk and pores.smk (their tables). No physics here.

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
    return " ".join(words)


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


rule reproduction:
    input:
        study=STUDY_TABLES,
        exponents=f"{RESULTS}/tables/exponents.csv",
        pores=paper_pores_table(),
    output:
        csv=report(f"{RESULTS}/tables/reproduction.csv", caption="../report/reproduction.rst",
                   category="Tables", labels={"table": "reproduction status"}),
        md=f"{RESULTS}/tables/reproduction.md",
        tex=f"{RESULTS}/tables/reproduction.tex",
    log:
        f"{LOGS}/paper/reproduction.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        stem=table_stem,
        pores=lambda wildcards, input: f"--pores {input.pores}" if input.pores else "",
        study=STUDY,
    shell:
        "fracpack reproduction --study {params.study} --exponents {input.exponents} "
        "{params.pores} --out {params.stem} --no-progress > {log} 2>&1"


rule study_tables:
    input:
        exponents=f"{RESULTS}/tables/exponents.csv",
        pores=paper_pores_table(),
    output:
        csv=report(f"{RESULTS}/tables/study-table1.csv", caption="../report/study-tables.rst",
                   category="Tables", labels={"table": "I, the study's layout"}),
        md=f"{RESULTS}/tables/study-table1.md",
        tex=f"{RESULTS}/tables/study-table1.tex",
        more=[f"{RESULTS}/tables/study-table2.{ext}" for ext in ("csv", "md", "tex")]
             if paper_pores_table() else [],
    log:
        f"{LOGS}/paper/study-tables.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        stem=table_stem,
        pores=lambda wildcards, input: (f"--pores {input.pores} --out-pores "
                                        f"{RESULTS}/tables/study-table2" if input.pores else ""),
    shell:
        "fracpack study-tables --exponents {input.exponents} {params.pores} "
        "--out {params.stem} --no-progress > {log} 2>&1"


# one rule per figure, so that each report entry has its own generated caption (a report
# caption path takes no wildcards)
for _name in frep.PAPER_FIGURES:

    rule:
        name:
            f"paper_figure_{_name}"
        input:
            unpack(lambda wildcards, n=_name: paper_inputs(n)),
        output:
            png=report(f"{PAPER}/fig-{_name}.png",
                       caption=os.path.abspath(f"{PAPER}/fig-{_name}.rst"),
                       category="Paper figures", labels={"figure": f"fig-{_name}"}),
            pdf=f"{PAPER}/fig-{_name}.pdf",
            caption=f"{PAPER}/fig-{_name}.rst",
        log:
            f"{LOGS}/paper/fig-{_name}.log",
        conda:
            "../../envs/fracpack.yaml"
        threads: 1
        resources:
            mem_mb=4000,
            runtime=10,
        params:
            options=lambda wildcards, input, n=_name: paper_options(n, input),
            study=STUDY,
            name=_name,
        shell:
            "fracpack plot-paper {params.name} --study {params.study} {params.options} "
            "--caption {output.caption} --out {output.png} --out {output.pdf} --no-progress "
            "> {log} 2>&1"
