#!/usr/bin/env bash
# The main job: sets up, then builds all five structures of each embedded procedural
# scene at 1024^3, verifies each against a fresh voxelization, and writes the build
# records plus a summary table to out/main/ (override with SSVDAG_OUT).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh"
out=${SSVDAG_OUT:-$here/out/main}
levels=${SSVDAG_LEVELS:-10}
exe="$here/build/ssvdag"
mkdir -p "$out"
for scene in plant statue atrium; do
  "$exe" build "proc:$scene" --levels "$levels" --out "$out/$scene"
  "$exe" verify "$out/$scene"
done
python3 "$here/experiments/summarize_builds.py" "$out"/*/build.json | tee "$out/report.md"
echo "main job: records in $out/*/build.json, report in $out/report.md"
