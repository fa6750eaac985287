# Pore-size analysis (docs/methods.md section 6): per trial, per case, Table II and figures.
# Config: the `pores` block (fracpack.settings.PoreSettings) with its `erosion` block
# (ErosionSettings), and per case `pores: true`. Each reading of `pores.readings` has its
# own files, suffix -READING (common.smk, reading_suffixes), and its own Table II rows.


rule pores:
    input:
        f"{RESULTS}/{{case}}/trial-{{trial}}/packing.h5",
    output:
        f"{RESULTS}/{{case}}/trial-{{trial}}/pores{{reading}}.h5",
    wildcard_constraints:
        case=id_pattern(SCENE.pore_case_ids()),
        trial=r"\d+",
        reading=reading_pattern(),
    params:
        options=pores_options,
    log:
        f"{LOGS}/pores/{{case}}/trial-{{trial}}{{reading}}.log",
    benchmark:
        f"{BENCHMARKS}/pores/{{case}}/trial-{{trial}}{{reading}}.tsv"
    conda:
        "../../envs/fracpack.yaml"
    threads: 2
    resources:
        mem_mb=pores_mem_mb,
        runtime=30,
    shell:
        "fracpack pores {input:q} {params.options} --threads {threads} --out {output:q} "
        "--no-progress > {log:q} 2>&1"


rule pores_summary:
    input:
        unpack(pores_summary_inputs),
    output:
        f"{RESULTS}/{{case}}/pores-summary{{reading}}.h5",
    wildcard_constraints:
        reading=reading_pattern(),
    log:
        f"{LOGS}/pores_summary/{{case}}{{reading}}.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack pores-summary {input.pores:q} --packings {input.packings:q} --out {output:q} "
        "--case {wildcards.case:q} --no-progress > {log:q} 2>&1"


rule pores_table:
    input:
        summaries=pores_summaries(),
        alpha=f"{RESULTS}/tables/exponents.csv",
    output:
        csv=report(f"{RESULTS}/tables/pores.csv", caption="../report/pores-table.rst",
                   category="Tables", labels={"table": "II: pores"}),
        md=f"{RESULTS}/tables/pores.md",
        tex=f"{RESULTS}/tables/pores.tex",
    log:
        f"{LOGS}/pores_table/pores.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        stem=table_stem,
    shell:
        "fracpack pores-table {input.summaries:q} --alpha {input.alpha:q} --out {params.stem:q} "
        "--no-progress > {log:q} 2>&1"


rule pores_figures:
    input:
        summaries=pores_summaries([""]),
        packing=erosion_packing,
    output:
        distributions=[report(f"{RESULTS}/figures/pores-distributions.png",
                              caption="../report/pores-distributions.rst", category="Pores",
                              labels={"figure": "pores-distributions"}),
                       f"{RESULTS}/figures/pores-distributions.pdf"],
        erosion=[report(f"{RESULTS}/figures/erosion.png", caption="../report/erosion.rst",
                        category="Pores", labels={"figure": "erosion"}),
                 f"{RESULTS}/figures/erosion.pdf"],
    params:
        options=erosion_options,
    log:
        f"{LOGS}/pores_figures/pores.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=erosion_mem_mb,
        runtime=10,
    shell:
        "(fracpack plot pores {input.summaries:q} --out {output.distributions[0]:q} "
        "--out {output.distributions[1]:q} --no-progress && "
        "fracpack plot erosion {input.packing:q} {params.options} --out {output.erosion[0]:q} "
        "--out {output.erosion[1]:q} --no-progress) > {log:q} 2>&1"
