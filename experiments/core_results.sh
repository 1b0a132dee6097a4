#!/usr/bin/env bash
# Core-pipeline figures on the shipped meshes: every structure at 2K^3 and 4K^3 with exact
# and paper matching, build.json records under results/core/, and a summary table.
# Needs the data root (../shared/data/meshes or $SSVDAG_DATA) and a built build/ssvdag.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
exe="$here/build/ssvdag"
out=${1:-$here/results/core}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
scenes=(sibenik/sibenik.obj sponza-dabrovic/sponza.obj.zip conference/conference.obj.gz openfoam-motorbike/motorBike.obj.gz)
for levels in ${SSVDAG_CORE_LEVELS:-11 12}; do
  for mesh in "${scenes[@]}"; do
    name=$(dirname "$mesh")
    for matching in exact paper; do
      "$exe" build "$mesh" --levels "$levels" --matching "$matching" --out "$work/b" -q
      "$exe" verify "$work/b" > "$work/verify.txt"
      cp "$work/b/build.json" "$out/${name}_L${levels}_${matching}.json"
      echo "$name L$levels $matching: $(tr '\n' ' ' < "$work/verify.txt")"
    done
  done
done
python3 "$here/experiments/summarize_builds.py" "$out"/*_exact.json > "$out/summary.md"
python3 "$here/experiments/compare_matching.py" "$out" >> "$out/summary.md"
cat "$out/summary.md"
