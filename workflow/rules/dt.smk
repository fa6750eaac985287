# DT packings and their boundary-trimmed copies. Case keys and the `dt:` block: the fields
# of fracpack.settings.DTSettings; a trim case's `trim`: fracpack.settings.TrimSettings.


rule dt_packing:
    output:
        packing=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.h5",
        gsd=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.gsd",
    wildcard_constraints:
        case=ids_with("dt"),
        trial=r"\d+",
    params:
        options=dt_options,
    log:
        f"{LOGS}/dt/{{case}}/trial-{{trial}}.log",
    benchmark:
        f"{BENCHMARKS}/dt/{{case}}/trial-{{trial}}.tsv"
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    shell:
        "fracpack pack dt {params.options} --out {output.packing:q} --gsd {output.gsd:q} "
        "--no-progress > {log:q} 2>&1"


rule trim_packing:
    input:
        trim_source,
    output:
        packing=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.h5",
        gsd=f"{RESULTS}/{{case}}/trial-{{trial}}/packing.gsd",
    wildcard_constraints:
        case=ids_with("trim"),
        trial=r"\d+",
    params:
        options=trim_options,
    log:
        f"{LOGS}/trim/{{case}}/trial-{{trial}}.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack trim {input:q} {params.options} --out {output.packing:q} --gsd {output.gsd:q} "
        "--no-progress > {log:q} 2>&1"
