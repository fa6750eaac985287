# The paper's outputs (config `report: {paper: true}`): the study's figures, one file each,
# under figures/paper/ with a caption each; Tables I and II in the study's layout; the
# reproduction status against the study's published values (workflow/data/study, with the
# citation). Helpers in paper-common.smk. Needs report.smk and pores.smk (their tables).
# No physics here.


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
        pores=lambda wildcards, input: shlex.join(["--pores", *input.pores]) if input.pores else "",
        study=lambda wildcards, input: os.path.dirname(input.study[0]),
    shell:
        "fracpack reproduction --study {params.study:q} --exponents {input.exponents:q} "
        "{params.pores} --out {params.stem:q} --no-progress > {log:q} 2>&1"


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
        pores=lambda wildcards, input: shlex.join(["--pores", *input.pores, "--out-pores",
                                                   f"{RESULTS}/tables/study-table2"])
        if input.pores else "",
    shell:
        "fracpack study-tables --exponents {input.exponents:q} {params.pores} "
        "--out {params.stem:q} --no-progress > {log:q} 2>&1"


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
            study=lambda wildcards, input: os.path.dirname(input.study[0]),
            name=_name,
        shell:
            "fracpack plot-paper {params.name:q} --study {params.study:q} {params.options} "
            "--caption {output.caption:q} --out {output.png:q} --out {output.pdf:q} --no-progress "
            "> {log:q} 2>&1"
