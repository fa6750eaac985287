#!/bin/bash
# Table I and II rows of one study case from CP packings made outside the workflow (issue 23:
# the study-size trials of bench_cp_tradeoff.py, written by its --export): the workflow's
# analysis stages on those packings, with the case's fit ranges from configs/paper.yaml and
# its pore reading (16384 pixels, 8-neighbourhood, the default D_p and D_c ranges) beside the
# exact pores.
#   bash benchmarks/cp_study_rows.sh OUT CASE QR_LO QR_HI rR_LO rR_HI PACKING.h5 ...
set -euo pipefail
OUT=${1:?an output directory}; CASE=${2:?the case id}
FQ=("${3:?}" "${4:?}"); FR=("${5:?}" "${6:?}"); shift 6
[ $# -ge 1 ] || { echo "give at least one packing" >&2; exit 2; }
mkdir -p "$OUT/$CASE"
C=(); E=(); X=(); K=()
for p in "$@"; do
  t=$(basename "$p" .h5)
  d="$OUT/$CASE/$t"; mkdir -p "$d"
  [ -f "$d/curves.h5" ] || fracpack structure "$p" --out "$d/curves.h5" --no-progress
  [ -f "$d/pores-exact.h5" ] || fracpack pores "$p" --exact --out "$d/pores-exact.h5" \
      --no-progress
  [ -f "$d/pores-pixels.h5" ] || fracpack pores "$p" --pixels 16384 --neighbourhood 8 \
      --count pixels --out "$d/pores-pixels.h5" --no-progress
  C+=("$d/curves.h5"); E+=("$d/pores-exact.h5"); X+=("$d/pores-pixels.h5"); K+=("$p")
done
fracpack average "${C[@]}" --fit-q "${FQ[@]}" --fit-r "${FR[@]}" --case "$CASE" \
    --out "$OUT/$CASE/curves.h5" --no-progress
fracpack table "$OUT/$CASE/curves.h5" --out "$OUT/$CASE/exponents" --no-progress
for r in exact pixels; do
  [ $r = exact ] && P=("${E[@]}") || P=("${X[@]}")
  fracpack pores-summary "${P[@]}" --packings "${K[@]}" --case "$CASE" \
      --out "$OUT/$CASE/pores-$r-summary.h5" --no-progress
  fracpack pores-table "$OUT/$CASE/pores-$r-summary.h5" --alpha "$OUT/$CASE/exponents.csv" \
      --out "$OUT/$CASE/pores-$r" --no-progress
done
cat "$OUT/$CASE/exponents.md" "$OUT/$CASE/pores-exact.md" "$OUT/$CASE/pores-pixels.md"
