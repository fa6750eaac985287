# Table I (exponents) and the figures of the structure analysis: S(q) and M(r) of all
# cases, and a picture of trial 0 of every case (report.packing_figures picks fewer), its
# pores drawn where the case has a pore analysis. Config: the `report` block
# (fracpack.settings.ReportSettings). Needs structure.smk. No physics here.


rule exponents_table:
    input:
        case_curves(),
    output:
        csv=report(f"{RESULTS}/tables/exponents.csv", caption="../report/exponents.rst",
                   category="Tables", labels={"table": "I: exponents"}),
        md=f"{RESULTS}/tables/exponents.md",
        tex=f"{RESULTS}/tables/exponents.tex",
    log:
        f"{LOGS}/report/exponents.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        stem=table_stem,
    shell:
        "fracpack table {input:q} --out {params.stem:q} --no-progress > {log:q} 2>&1"


rule structure_figure:
    input:
        case_curves(),
    output:
        png=report(f"{RESULTS}/figures/structure-{{kind}}.png",
                   caption="../report/structure.rst", category="Structure",
                   labels={"figure": "structure-{kind}"}),
        pdf=f"{RESULTS}/figures/structure-{{kind}}.pdf",
    wildcard_constraints:
        kind="S|M",
    log:
        f"{LOGS}/report/structure-{{kind}}.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack plot curves {input:q} --kind {wildcards.kind:q} --out {output.png:q} "
        "--out {output.pdf:q} --no-progress > {log:q} 2>&1"


rule packing_figure:
    input:
        unpack(packing_figure_inputs),
    output:
        png=report(f"{RESULTS}/figures/packing-{{case}}.png", caption="../report/packing.rst",
                   category="Packings", labels={"case": "{case}"}),
        pdf=f"{RESULTS}/figures/packing-{{case}}.pdf",
    wildcard_constraints:
        case=id_pattern(CASES),
    params:
        pores=packing_figure_pores,
    log:
        f"{LOGS}/report/packing-{{case}}.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    shell:
        "fracpack plot packing {input.packing:q} {params.pores} --case {wildcards.case:q} "
        "--out {output.png:q} --out {output.pdf:q} --no-progress > {log:q} 2>&1"
