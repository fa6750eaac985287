#!/usr/bin/env bash
# Run a long scene (a sweep of hundreds of packings) so that a stopped run continues on a
# fresh clone: its finished trials' curves go to a committed store (scripts/trial_store.py)
# after every batch, and its sweep tables and figures are made from the stored curves alone.
#
#   bash scripts/long-scene.sh CONFIG STORE [CORES] [BATCH]
#
# e.g. bash scripts/long-scene.sh configs/sweep-phi.yaml docs/data/sweep-phi 2 20
# Run from the repository root, as snakemake is. Commit STORE to keep what was made; the
# packings themselves are not kept (a trial's packing is remade only if its curves are lost).
set -euo pipefail
config=$1
store=$2
cores=${3:-2}
batch=${4:-20}
store_cmd() { python scripts/trial_store.py "$1" --config "$config" --store "$store"; }

# One long-scene at a time in a directory. Holding that, a Snakemake lock found here is one
# that a stopped run left (a session's end kills Snakemake before it can remove its lock), so
# it is removed; a plain snakemake started by hand in the same directory is not looked for.
mkdir -p .snakemake
exec 9> .snakemake/long-scene.lock
if ! flock -n 9; then
    echo "long-scene: another long-scene.sh runs in $PWD; wait for it to end or stop it" >&2
    exit 1
fi
if [ -n "$(ls -A .snakemake/locks 2>/dev/null)" ]; then
    echo "long-scene: removing the Snakemake lock a stopped run left (snakemake --unlock)"
    snakemake --unlock --configfile "$config" > /dev/null
fi
store_cmd restore
while :; do
    mapfile -t left < <(store_cmd missing)
    [ "${#left[@]}" -eq 0 ] && break
    todo=("${left[@]:0:batch}")
    echo "long-scene: ${#left[@]} trials to make; this batch: ${#todo[@]}"
    snakemake "${todo[@]}" --cores "$cores" --configfile "$config" --rerun-incomplete
    store_cmd save
done
mapfile -t outputs < <(store_cmd sweep-outputs)
if [ "${#outputs[@]}" -gt 0 ]; then
    # targets first: --allowed-rules takes every word after it
    snakemake "${outputs[@]}" --cores "$cores" --configfile "$config" \
        --allowed-rules structure_case sweep_table sweep_figure
fi
echo "long-scene: done; the store $store holds every trial of $config"
