# CP and DT+CP packings (docs/methods.md section 3): a periodic DT start packing at the
# case's phi (0.66 for cp, 0.955 for dtcp), compressed in LAMMPS to p_a.
# The cp options are the top-level `cp:` block with the case's `cp:` overrides; their
# names are those of fracpack.settings.CPParams, plus the scheduler keys `runtime` (minutes)
# and `mem_mb` (fracpack.scene.CPScheduler).


rule cp_start:
    output:
        start=f"{RESULTS}/{{case}}/trial-{{trial}}/start.h5",
    wildcard_constraints:
        case=ids_with("cp", "dtcp"),
        trial=r"\d+",
    params:
        options=dt_options,
    log:
        f"{LOGS}/cp_start/{{case}}/trial-{{trial}}.log",
    benchmark:
        f"{BENCHMARKS}/cp_start/{{case}}/trial-{{trial}}.tsv"
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    shell:
        "fracpack pack dt {params.options} --out {output.start:q} --no-gsd --no-progress "
        "> {log:q} 2>&1"


rule cp_packing:
    input:
        start=f"{RESULTS}/{{case}}/trial-{{trial}}/start.h5",
    output:
        packing=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.h5",
        gsd=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.gsd",
    wildcard_constraints:
        case=ids_with("cp", "dtcp"),
        trial=r"\d+",
    params:
        options=cp_options,
        workdir=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.lammps",
    log:
        f"{LOGS}/cp/{{case}}/trial-{{trial}}.log",
    benchmark:
        f"{BENCHMARKS}/cp/{{case}}/trial-{{trial}}.tsv"
    conda:
        "../../envs/fracpack.yaml"
    threads: cp_threads
    resources:
        mem_mb=cp_mem_mb,
        runtime=cp_runtime,
    shell:
        "fracpack pack cp --from {input.start:q} --out {output.packing:q} --gsd {output.gsd:q} "
        "--workdir {params.workdir:q} {params.options} --no-progress "
        "> {log:q} 2>&1"
