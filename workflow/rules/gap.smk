# GAP packings (docs/methods.md section 4): the space-filling bearing cut to a square window.
# Deterministic, so a gap case has the single trial 0. Case key ratio (R/a, required) and
# an optional `gap:` block: the fields of fracpack.settings.GapSettings.


rule gap_packing:
    output:
        packing=f"{RESULTS}/{{case}}/trial-0/packing.h5",
        gsd=f"{RESULTS}/{{case}}/trial-0/packing.gsd",
    wildcard_constraints:
        case=ids_with("gap"),
    params:
        options=gap_options,
    log:
        f"{LOGS}/gap/{{case}}/trial-0.log",
    conda:
        "../../envs/fracpack.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "fracpack pack gap {params.options} --out {output.packing:q} --gsd {output.gsd:q} "
        "--no-progress > {log:q} 2>&1"
