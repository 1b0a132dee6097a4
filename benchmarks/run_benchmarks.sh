#!/usr/bin/env bash
# Runs the Google Benchmark suites and prints a short summary.
#
#   benchmarks/run_benchmarks.sh [out_dir]      (default out_dir: results/bench/)
#
# Writes <out_dir>/ssvdag_bench.json. Environment:
#   SSVDAG_BENCH_EXE         the executable (default: build/ssvdag_bench)
#   SSVDAG_BENCH_MAX_LEVELS  deepest level benchmarked (default 9)
#   SSVDAG_BENCH_MIN_TIME    seconds per benchmark for every family (default: per family)
#   SSVDAG_BENCH_BASELINE    a previous ssvdag_bench.json to compare with: after the run,
#                            Google Benchmark's own compare.py (Debian: libbenchmark-tools,
#                            /usr/share/benchmark/compare.py; needs python3-scipy) prints the
#                            time and CPU change of every benchmark and, with repetitions, a
#                            Mann-Whitney U test per benchmark (p < 0.05: a real difference).
#                            Also written to <out_dir>/compare.txt. Without a
#                            --benchmark_repetitions flag the run then repeats each benchmark
#                            9 times (compare.py's minimum for a meaningful U test); give the
#                            baseline the same repetitions.
# Extra benchmark flags can be passed after the out_dir, e.g. --benchmark_filter=BM_Reduce.
# Build Release (scripts/setup.sh's default): the report shows only benchmark JSON of a
# Release build of the same revision as its records.
#
# Example, a change against the last committed revision, reductions only:
#   SSVDAG_BENCH_EXE=old/build/ssvdag_bench benchmarks/run_benchmarks.sh /tmp/before --benchmark_filter=BM_Reduce --benchmark_repetitions=9
#   SSVDAG_BENCH_BASELINE=/tmp/before/ssvdag_bench.json benchmarks/run_benchmarks.sh /tmp/after --benchmark_filter=BM_Reduce
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out_dir="${1:-results/bench}"
[[ $# -gt 0 ]] && shift
exe="${SSVDAG_BENCH_EXE:-$root/build/ssvdag_bench}"
if [[ ! -x "$exe" ]]; then
  echo "run_benchmarks.sh: $exe not found; build it with: cmake --build build --target ssvdag_bench" >&2
  exit 2
fi
mkdir -p "$out_dir"
json="$out_dir/ssvdag_bench.json"

baseline="${SSVDAG_BENCH_BASELINE:-}"
compare_py=/usr/share/benchmark/compare.py
if [[ -n "$baseline" ]]; then
  [[ -f "$baseline" ]] || { echo "run_benchmarks.sh: SSVDAG_BENCH_BASELINE=$baseline not found" >&2; exit 2; }
  [[ -f "$compare_py" ]] || {
    echo "run_benchmarks.sh: $compare_py not found; install it with: apt-get install libbenchmark-tools python3-scipy" >&2
    exit 2
  }
  [[ " $* " == *" --benchmark_repetitions="* ]] || set -- "$@" --benchmark_repetitions=9
fi

"$exe" --benchmark_format=json --benchmark_out="$json" --benchmark_out_format=json "$@" >/dev/null

python3 - "$json" <<'PY'
import json, sys

path = sys.argv[1]
with open(path) as f:
    d = json.load(f)
ctx = d.get("context", {})
print(f"ssvdag_bench  git {ctx.get('git_revision', '?')}  levels {ctx.get('bench_levels', '?')}  "
      f"{ctx.get('num_cpus', '?')} CPUs @ {ctx.get('mhz_per_cpu', '?')} MHz  "
      f"load {' '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}  "
      f"(benchmark library: {ctx.get('library_build_type', '?')})")

def si(x):
    for unit, div in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(x) >= div:
            return f"{x / div:.2f}{unit}"
    return f"{x:.2f}"

rows = [b for b in d.get("benchmarks", []) if b.get("run_type", "iteration") == "iteration"]
errors = [b for b in rows if b.get("error_occurred")]
calib = next((b for b in rows if b["name"] == "BM_Calibration"), None)
if calib:
    print(f"\ncalibration: {si(calib['items_per_second'])} keys/s")

def section(title, prefix, fields):
    sel = [b for b in rows if b["name"].startswith(prefix) and not b.get("error_occurred")]
    if not sel:
        return
    print(f"\n{title}")
    w = max(len(b["name"]) for b in sel)
    for b in sel:
        cols = "  ".join(f"{label} {si(b[key])}" for label, key in fields if key in b)
        print(f"  {b['name']:<{w}}  {cols}")

section("voxelizer", "BM_Voxelize/", [("voxels/s", "voxels"), ("bricks/s", "bricks")])
section("reduction", "BM_Reduce/", [("svo nodes/s", "svo_nodes"), ("bricks/s", "bricks"),
                                    ("dag nodes", "dag_nodes")])
section("encoders", "BM_Encode", [("out B/s", "bytes_per_second"), ("out bytes", "output_bytes"),
                                  ("bits/voxel", "bits_per_voxel")])
if errors:
    print("\nerrors:")
    for b in errors:
        print(f"  {b['name']}: {b.get('error_message', '')}")
print(f"\n{len(rows)} benchmarks -> {path}")
sys.exit(1 if errors else 0)
PY

if [[ -n "$baseline" ]]; then
  # Debian's interpreter has python3-scipy (compare.py's U test); a python3 earlier on PATH may not.
  py=python3
  [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
  echo
  echo "compare.py: $baseline (baseline) -> $json"
  "$py" "$compare_py" --no-color benchmarks "$baseline" "$json" | tee "$out_dir/compare.txt"
fi
