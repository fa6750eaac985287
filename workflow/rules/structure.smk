# S(q), smoothed S(q) and M(r) per trial, and their trial averages per case
# (docs/methods.md section 5). Config: the top-level `structure` block and per case `sigma_r`
# and an optional `structure` block overriding it (fracpack.settings.StructureSettings),
# and `fit` (FitSettings). No physics here.


rule structure_trial:
    input:
        f"{RESULTS}/{{case}}/trial-{{trial}}/packing.h5",
    output:
        f"{RESULTS}/{{case}}/trial-{{trial}}/curves.h5",
    wildcard_constraints:
        case=id_pattern(CASES),
        trial=r"\d+",
    params:
        options=structure_options,
    log:
        f"{LOGS}/structure/{{case}}/trial-{{trial}}.log",
    benchmark:
        f"{BENCHMARKS}/structure/{{case}}/trial-{{trial}}.tsv"
    conda:
        "../../envs/fracpack.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
    shell:
        "fracpack structure {input:q} --out {output:q} {params.options} --threads {threads} "
        "--no-progress > {log:q} 2>&1"


rule structure_case:
    input:
        trial_curves,
    output:
        f"{RESULTS}/{{case}}/curves.h5",
    wildcard_constraints:
        case=id_pattern(CASES),
    params:
        options=fit_options,
    log:
        f"{LOGS}/structure_case/{{case}}.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "fracpack average {input:q} --out {output:q} --case {wildcards.case:q} {params.options} "
        "--no-progress > {log:q} 2>&1"
