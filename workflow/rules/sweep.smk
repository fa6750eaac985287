# The table and the figure of each sweep (docs/methods.md section 8): one row per point,
# from the points' case curves (and pore summaries where every point has pores). The
# points are ordinary cases (fracpack.sweep expands them at parse time), so their
# packings and curves come from the other rules. No physics here.


rule sweep_table:
    input:
        unpack(sweep_inputs),
    output:
        csv=report(f"{RESULTS}/tables/sweep-{{sweep}}.csv", caption="../report/sweep-table.rst",
                   category="Sweeps", labels={"sweep": "{sweep}", "type": "table"}),
        md=f"{RESULTS}/tables/sweep-{{sweep}}.md",
        tex=f"{RESULTS}/tables/sweep-{{sweep}}.tex",
    wildcard_constraints:
        sweep=id_pattern(SCENE.sweeps),
    params:
        stem=table_stem,
        options=sweep_table_options,
    log:
        f"{LOGS}/sweep/{{sweep}}-table.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack sweep-table {input.curves:q} {params.options} --out {params.stem:q} "
        "--no-progress > {log:q} 2>&1"


rule sweep_figure:
    input:
        f"{RESULTS}/tables/sweep-{{sweep}}.csv",
    output:
        png=report(f"{RESULTS}/figures/sweep-{{sweep}}.png",
                   caption="../report/sweep-figure.rst", category="Sweeps",
                   labels={"sweep": "{sweep}", "type": "figure"}),
        pdf=f"{RESULTS}/figures/sweep-{{sweep}}.pdf",
    wildcard_constraints:
        sweep=id_pattern(SCENE.sweeps),
    params:
        options=sweep_figure_options,
    log:
        f"{LOGS}/sweep/{{sweep}}-figure.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack plot sweep {input:q} {params.options} --out {output.png:q} --out {output.pdf:q} "
        "--no-progress > {log:q} 2>&1"
