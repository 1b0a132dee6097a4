#!/usr/bin/env bash
# The main job: sets up, then runs the default sweep (experiments/default.json: the
# embedded procedural scenes at 256^3 to 2K^3, all five structures plus the pointer-SVO
# trace baseline, both matchings, pointer compaction and ordering ablations, CPU and GL
# traces, reference storage rows), each structure checked lossless as it is built, and
# writes the records, report.md and plots to out/default/ (override with SSVDAG_OUT).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh"
out=${SSVDAG_OUT:-$here/out/default}
"$here/build/ssvdag" sweep "$here/experiments/default.json" --out "$out" "$@"
"$here/build/ssvdag" report "$out"
echo "main job: records in $out/records/, report in $out/report.md"
