# fracpack workflow: config -> disk sets -> packings -> curves -> tables and figures.
# Every rule runs one `fracpack` subcommand (a stage of fracpack.stages) with options that
# the settings classes write (fracpack.settings); the config is checked whole, at parse
# time, in common.smk (fracpack.scene). See README.md.

from snakemake.utils import min_version

min_version("8.0")


# A config given with --configfile is a scene of its own: config.yaml is read only when
# none is given, so the given one's missing keys take the documented defaults.
if not workflow.overwrite_configfiles:

    configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/dt.smk"
include: "workflow/rules/cp.smk"
include: "workflow/rules/gap.smk"
include: "workflow/rules/structure.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/pores.smk"
include: "workflow/rules/sweep.smk"
include: "workflow/rules/paper-common.smk"
include: "workflow/rules/paper.smk"


rule all:
    input:
        all_packings(),
        structure_targets(),
        pores_targets(),
        sweep_targets(),
        paper_targets(),
    default_target: True
