#!/usr/bin/env bash
# GPU fps check, for a machine with an NVIDIA GPU (EGL device platform): builds the
# project, builds every traced format of the largest shipped scene and resolution that
# fit, renders 1280x720 with shadows from each named view, and stores one JSON record per
# run plus a summary under results/gpu/<gpu-name>/. A few minutes in all.
#   raytrace/gpu_check.sh [levels] [mesh]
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
mesh=${2:-${SSVDAG_DATA:-$here/../shared/data/meshes}/conference/conference.obj.gz}
[[ -e $mesh ]] || mesh=proc:atrium
gpu=$(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -1 || true)
gpu=${gpu:-unknown-gpu}
out="results/gpu/$(echo "$gpu" | tr ' /' '__')"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
# Largest resolution that builds within memory: step down on failure.
while ! build/ssvdag build "$mesh" --levels "$levels" --structures psvo,svdag,esvdag,ussvdag,ssvdag -q -o "$work/b"; do
  levels=$((levels - 1))
  ((levels >= 9)) || { echo "gpu_check: cannot build $mesh" >&2; exit 1; }
done
cp "$work/b/build.json" "$out/build_L${levels}.json"
: > "$out/fps.jsonl"
for view in overview front closeup; do
  for f in psvo svdag esvdag ussvdag ssvdag; do
    build/ssvdag render "$work/b/$f.ssv" --backend gl --width 1280 --height 720 --frames "${SSVDAG_GPU_FRAMES:-30}" \
      --camera "$view" --out "$work/${f}_${view}.png" --json > "$work/r.json" 2> "$work/err.txt" &&
      tee -a "$out/fps.jsonl" < "$work/r.json" ||
      echo "gpu_check: $f $view failed: $(cat "$work/err.txt")" | tee -a "$out/errors.txt"
  done
done
python3 - "$out/fps.jsonl" "$gpu" "$levels" > "$out/summary.md" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
print(f"# GPU fps: {sys.argv[2]}, level {sys.argv[3]}, 1280x720, hard shadows\n")
print("| view | structure | fps | Mrays/s | vs SVDAG time |")
print("|---|---|---:|---:|---:|")
base = {r["camera"]: r["median_frame_seconds"] for r in rows if r["structure"]["format"] == "svdag"}
for r in rows:
    rel = r["median_frame_seconds"] / base[r["camera"]] if r["camera"] in base else float("nan")
    print(f"| {r['camera']} | {r['structure']['format']} | {r['fps']:.1f} | {r['rays_per_second']/1e6:.1f} | {rel:.3f} |")
print(f"\ndevice: {rows[0]['device']}, driver: {rows[0]['driver']}, clock: {rows[0]['clock']}" if rows else "no runs")
PY
cat "$out/summary.md"
