#!/bin/bash
# The exact-pore reading of a finished paper-quick run (docs/reproduction.md, "The pore reading
# side by side"): trials 0 and 1 of each pore case read with `fracpack pores --exact`, then
# summarised and tabled, beside the run's own Table I.
#   bash benchmarks/quick_exact_pores.sh results/paper-quick OUT
set -euo pipefail
Q=${1:?the paper-quick results directory}
OUT=${2:?an output directory}
mkdir -p "$OUT/tables"
S=()
for c in gap-1575 dt-292 dt-1575 dt-d17 dt-d19 dtcp-292 cp-292 cp-1575 cp-d17-292 cp-d17-1497 \
         cp-d19-292 cp-d19-693; do
  mkdir -p "$OUT/$c"; P=(); K=()
  for t in 0 1; do
    [ -f "$Q/$c/trial-$t/packing.h5" ] || continue
    [ -f "$OUT/$c/pores-$t.h5" ] || fracpack pores "$Q/$c/trial-$t/packing.h5" --exact \
        --p-range 1 auto --c-range 1 auto --out "$OUT/$c/pores-$t.h5" --no-progress
    P+=("$OUT/$c/pores-$t.h5"); K+=("$Q/$c/trial-$t/packing.h5")
  done
  fracpack pores-summary "${P[@]}" --packings "${K[@]}" --case "$c" \
      --out "$OUT/$c/pores-summary.h5" --no-progress
  S+=("$OUT/$c/pores-summary.h5")
done
fracpack pores-table "${S[@]}" --alpha "$Q/tables/exponents.csv" --out "$OUT/tables/pores" --no-progress
cp "$Q/tables/exponents.csv" "$OUT/tables/"
