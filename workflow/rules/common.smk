# The config's checks and the helpers shared by the rules. The whole config is checked
# here at parse time, before any job (a dry run too): fracpack.scene.read_scene refuses
# each mistake naming the case and the key; then the schema. No physics here.

import re
import shlex

from snakemake.utils import validate

import fracpack
from fracpack import configfile as fconfig
from fracpack import scene as fscene
from fracpack import sweep as fsweep
from fracpack.errors import ConfigError
from fracpack.packing import STORED_PROTOCOL

if fracpack.ENVIRONMENT_ERROR:     # the jobs would refuse it each (fracpack/__init__.py)
    raise ConfigError(fracpack.ENVIRONMENT_ERROR)
# each config file again, strictly (a key given twice, an alias bomb), then the whole config
for _path in workflow.configfiles:
    fconfig.check_config_file(_path)
config.update(fconfig.numbers_from_yaml(config))
SCENE = fscene.read_scene(
    config, default_results=fscene.default_results(workflow.overwrite_configfiles))
validate(config, "../schemas/config.schema.yaml", set_default=False)
fconfig.check_results_owner(SCENE.results, workflow.configfiles)

RESULTS = SCENE.results


onstart:
    fconfig.claim_results(RESULTS, workflow.configfiles)

CASES = SCENE.cases
LOGS = f"{RESULTS}/logs"
# wall and CPU seconds and peak memory of each heavy job (Snakemake's benchmark TSV): what
# a run of this size costs, for sizing the next one (cluster runtime, mem_mb)
BENCHMARKS = f"{RESULTS}/benchmarks"


def id_pattern(ids):
    """Wildcard regex matching exactly the given case ids (nothing when there are none)."""
    return "|".join(re.escape(cid) for cid in ids) or "(?!)"


def ids_with(*protocols):
    """Regex matching exactly the ids of the cases of the given protocols."""
    return id_pattern(cid for cid, case in CASES.items() if case.protocol in protocols)


def case_of(wildcards):
    return CASES[wildcards.case]


def trial_paths(case_id, name):
    return [f"{RESULTS}/{case_id}/trial-{k}/{name}" for k in range(SCENE.n_trials(case_id))]


def all_packings():
    return [p for cid in CASES for p in trial_paths(cid, "packing.h5")]


# ---- packings (dt.smk, cp.smk, gap.smk)


def dt_options(wildcards):
    return case_of(wildcards).dt_argv(wildcards.trial)


def trim_source(wildcards):
    return f"{RESULTS}/{case_of(wildcards).keys.source}/trial-{wildcards.trial}/packing.h5"


def trim_options(wildcards):
    return case_of(wildcards).trim.to_argv()


def cp_options(wildcards):
    """Options of `fracpack pack cp`, its threads and MPI ranks included."""
    case = case_of(wildcards)
    return f"--protocol {STORED_PROTOCOL[case.protocol]} {case.cp.to_argv()}"


def cp_threads(wildcards):
    """Cores a CP job reserves: its MPI ranks times the OpenMP threads of each."""
    return case_of(wildcards).cp.ranks * case_of(wildcards).cp.threads


def cp_runtime(wildcards):
    return case_of(wildcards).cp_runtime


def cp_mem_mb(wildcards):
    return case_of(wildcards).cp_mem_mb


def gap_options(wildcards):
    return case_of(wildcards).gap.to_argv()


# ---- structure (structure.smk) and report (report.smk)


def structure_options(wildcards):
    return case_of(wildcards).structure.to_argv()


def fit_options(wildcards):
    return case_of(wildcards).fit.to_argv(prefix="fit-")


def table_stem(wildcards, output):
    """A table's path without suffix (`fracpack table` and `pores-table` write .csv/.md/.tex)."""
    return output.csv[: -len(".csv")]


def trial_curves(wildcards):
    return trial_paths(wildcards.case, "curves.h5")


def packing_figure_inputs(wildcards):
    """Trial 0's packing and, for a case with a pore analysis, its pores."""
    inputs = {"packing": f"{RESULTS}/{wildcards.case}/trial-0/packing.h5"}
    if wildcards.case in SCENE.pore_case_ids():
        inputs["pores"] = f"{RESULTS}/{wildcards.case}/trial-0/pores.h5"
    return inputs


def packing_figure_pores(wildcards, input):
    return shlex.join(["--pores", input.pores]) if "pores" in input.keys() else ""


def case_curves():
    """The curves of the cases listed under `cases` (Table I and its figures)."""
    return [f"{RESULTS}/{cid}/curves.h5" for cid in SCENE.listed]


def structure_targets():
    """What `rule all` needs for the structure analysis and its report."""
    if not SCENE.listed:
        return []
    figs = [f"{RESULTS}/figures/structure-{kind}.{ext}" for kind in ("S", "M")
            for ext in ("png", "pdf")]
    figs += [f"{RESULTS}/figures/packing-{cid}.{ext}" for cid in SCENE.packing_figure_cases()
             for ext in ("png", "pdf")]
    tables = [f"{RESULTS}/tables/exponents.{ext}" for ext in ("csv", "md", "tex")]
    return tables + figs


# ---- pores (pores.smk)
# A case's main reading (the `pores` block) is in trial-K/pores.h5 and pores-summary.h5;
# each of `pores.readings` in trial-K/pores-READING.h5 and pores-summary-READING.h5.


def reading_suffixes():
    """The file-name suffix of each pore reading: "" for the main one, "-READING" after."""
    return ["", *(f"-{r}" for r in SCENE.pore_readings()[1:])]


def reading_pattern():
    """Wildcard regex of the reading suffixes (the empty one included)."""
    return "(" + "|".join(map(re.escape, reading_suffixes())) + ")"


def reading_settings(wildcards):
    name = wildcards.reading.removeprefix("-")
    return SCENE.pores.for_reading(name) if name else SCENE.pores


def pores_options(wildcards):
    return reading_settings(wildcards).to_argv()


def pores_mem_mb(wildcards):
    return reading_settings(wildcards).memory_mb()


def erosion_mem_mb(wildcards):
    """The erosion picture finds the pores on a map of its own pixel count."""
    return SCENE.pores.replace(pixels=SCENE.erosion.pixels).memory_mb()


def erosion_options(wildcards):
    erosion = SCENE.erosion.to_argv(prefix="erosion-")
    pores = SCENE.pores
    return (f"{erosion} --neighbourhood {pores.neighbourhood} --count {pores.count} "
            f"--case {shlex.quote(erosion_case())}")


def pore_trial_paths(case_id, name):
    return trial_paths(case_id, name)[:SCENE.pore_trials(case_id)]


def pores_summary_inputs(wildcards):
    return {"pores": pore_trial_paths(wildcards.case, f"pores{wildcards.reading}.h5"),
            "packings": pore_trial_paths(wildcards.case, "packing.h5")}


def erosion_case():
    """The case of the erosion picture: the first listed pore case (its trial 0)."""
    return SCENE.pore_case_ids(listed=True)[0]


def erosion_packing(wildcards):
    return f"{RESULTS}/{erosion_case()}/trial-0/packing.h5"


def pore_summary_paths(case_ids, suffixes=None):
    """Each case's pore summaries, one per reading (default: all), case by case."""
    return [f"{RESULTS}/{cid}/pores-summary{suffix}.h5" for cid in case_ids
            for suffix in (reading_suffixes() if suffixes is None else suffixes)]


def pores_summaries(suffixes=None):
    """The listed pore cases' summaries (Table II: every reading; figures: the main one)."""
    return pore_summary_paths(SCENE.pore_case_ids(listed=True), suffixes)


def pores_targets():
    """What `rule all` needs for the pore analysis (nothing without listed pore cases)."""
    if not SCENE.pore_case_ids(listed=True):
        return []
    return [f"{RESULTS}/tables/pores.csv", f"{RESULTS}/figures/pores-distributions.png",
            f"{RESULTS}/figures/erosion.png"]


# ---- sweeps (sweep.smk)


def sweep_has_pores(name):
    """A sweep table has pore columns when every point of it has pores."""
    return all(CASES[cid].keys.pores for cid in SCENE.sweeps[name].case_ids)


def sweep_inputs(wildcards):
    ids = SCENE.sweeps[wildcards.sweep].case_ids
    out = {"curves": [f"{RESULTS}/{cid}/curves.h5" for cid in ids]}
    if sweep_has_pores(wildcards.sweep):
        out["pores"] = pore_summary_paths(ids)
    return out


def sweep_table_options(wildcards, input):
    """Axes, points, left-out points and pore summaries of `fracpack sweep-table`."""
    s = SCENE.sweeps[wildcards.sweep]
    words = ["--sweep", s.name, "--axes", *s.axes]
    words += [w for _, values in s.points for w in ("--point", fsweep.values_text(values))]
    words += [w for values, why in s.skipped
              for w in ("--skipped", f"{fsweep.values_text(values)}={why}")]
    if sweep_has_pores(wildcards.sweep):
        words += ["--pores", *input.pores, "--pores-per-point", str(len(reading_suffixes()))]
    return shlex.join(words)


def sweep_figure_options(wildcards):
    s = SCENE.sweeps[wildcards.sweep]
    return shlex.join(["--x", s.x, "--series", *s.series, "--panels", *s.panels])


def sweep_targets():
    """What `rule all` needs for the sweeps (the table and the figure of each)."""
    return [f"{RESULTS}/{kind}/sweep-{name}.{ext}" for name in SCENE.sweeps
            for kind, exts in (("tables", ("csv", "md", "tex")), ("figures", ("png", "pdf")))
            for ext in exts]
