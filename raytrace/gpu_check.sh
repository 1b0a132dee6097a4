#!/usr/bin/env bash
# The GPU protocol, for a machine with a GPU (an NVIDIA one through EGL's device platform;
# any GL 4.5 context works, llvmpipe included, for trying the script). It is the
# measurement protocol of every sweep, not a separate timing loop:
#   - the sweep config experiments/gpu.json: the paper's interior scenes from their named
#     views (raytrace/views/), 1280x720 with shadows, every traced DAG format;
#   - GL frames timed with GL timer queries, after one warm-up frame, 10 timed frames per
#     structure in interleaved rounds (A B C D, then the next round), raw times recorded;
#   - the report (ssvdag report) gives medians with 95 % intervals and paired ratios to
#     SVDAG, marking a ratio whose interval contains 1 as not significant;
#   - the device, driver and clock of every run are in its record (trace.device, .driver,
#     .clock), and nvidia-smi's clocks before and after are kept beside them.
# The level is the largest from $1 (default 14) down that builds: a build that passes the
# memory limit is a LimitError, and the script steps down one level.
#   raytrace/gpu_check.sh [levels] [out]      (out: default results/gpu/<gpu name>)
# SSVDAG_GPU_SIZE=WxH and SSVDAG_GPU_FRAMES=N shrink the image and the frame count, for
# trying the script on a software GL.
# Without the shipped meshes (SSVDAG_DATA or ../shared/data/meshes) it runs procedural
# scenes from their generic views instead, and says so in the summary.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
if [[ ! -x build/ssvdag ]]; then
  if command -v apt-get >/dev/null && [[ $(id -u) -eq 0 ]]; then ./scripts/setup.sh; else
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSSVDAG_BUILD_TESTS=OFF -DSSVDAG_BUILD_BENCHMARKS=OFF >/dev/null
    cmake --build build -j"$(nproc)" --target ssvdag
  fi
fi
levels=${1:-14}
data=${SSVDAG_DATA:-$here/../shared/data/meshes}
gpu=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1 || true)
gpu=${gpu:-unknown-gpu}
out=${2:-results/gpu/$(echo "$gpu" | tr ' /' '__')}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
clocks() {
  nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.mem,clocks.max.sm,temperature.gpu,power.draw \
    --format=csv 2>/dev/null || echo "nvidia-smi: not available"
}
clocks > "$out/clocks_before.csv"
scenes="the paper's interior scenes"
while :; do
  python3 - "$here/experiments/gpu.json" "$levels" "$data" > "$work/gpu.json" <<'PY'
import json, os, sys
cfg = json.load(open(sys.argv[1]))
cfg["levels"] = [int(sys.argv[2])]
# For trying the script on a slow software GL: a smaller image, fewer frames.
if os.environ.get("SSVDAG_GPU_SIZE"):
    cfg["trace"]["width"], cfg["trace"]["height"] = map(int, os.environ["SSVDAG_GPU_SIZE"].split("x"))
if os.environ.get("SSVDAG_GPU_FRAMES"):
    cfg["repeats"]["frames"] = int(os.environ["SSVDAG_GPU_FRAMES"])
if not all(os.path.exists(os.path.join(sys.argv[3], d)) for d in cfg["datasets"]):
    cfg["datasets"] = ["proc:atrium", "proc:plant"]
    cfg["trace"]["cameras"] = ["overview", "inside"]
print(json.dumps(cfg, indent=1))
PY
  grep -q '"proc:' "$work/gpu.json" && scenes="procedural scenes (the shipped meshes were not found under $data)"
  rm -rf "$work/sweep"
  if build/ssvdag sweep "$work/gpu.json" --out "$work/sweep" --data-root "$data" --quiet 2> "$work/err.txt"; then break; fi
  cat "$work/err.txt" >&2
  # Step down only where memory stopped the build (LimitError, exit 4); anything else is a failure.
  grep -q "memory limit" "$work/err.txt" || { echo "gpu_check: the sweep failed" >&2; exit 1; }
  levels=$((levels - 1))
  ((levels >= 9)) || { echo "gpu_check: nothing builds" >&2; exit 1; }
done
clocks > "$out/clocks_after.csv"
rm -rf "$out/records"
cp -r "$work/sweep/records" "$out/records"
cp "$work/gpu.json" "$out/config.json"
build/ssvdag report "$out" --out "$out"
{
  echo "# GPU check: $gpu"
  echo
  echo "Level $levels ($((1 << levels))^3), $scenes; \`raytrace/gpu_check.sh\` at $(git rev-parse --short HEAD 2>/dev/null || echo '?')${SSVDAG_GPU_SIZE:+, image $SSVDAG_GPU_SIZE}${SSVDAG_GPU_FRAMES:+, $SSVDAG_GPU_FRAMES frames}."
  echo "The trace tables of report.md give the medians, 95 % intervals and paired ratios;"
  echo "clocks_before.csv and clocks_after.csv are nvidia-smi's readings around the sweep."
} > "$out/README.md"
echo "gpu_check: $(ls "$out/records" | wc -l) records, report in $out/report.md"
