# S(q), smoothed S(q) and M(r) per trial, and their trial averages per case
# (methods.md section 5). Config: the top-level `structure` block (grids in units of R,
# NUFFT tolerance, lattice vectors per shell), per case `sigma_r`, `fit` and an optional
# `structure` block overriding the top-level one. No physics here.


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
    conda:
        "../../envs/fracpack.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
    shell:
        "fracpack structure {input} --out {output} {params.options} --threads {threads} "
        "--no-progress > {log} 2>&1"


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
        "fracpack average {input} --out {output} --case {wildcards.case} {params.options} "
        "--no-progress > {log} 2>&1"
