#!/usr/bin/env bash
# ASan + UBSan run (CI): configures build-asan/ with SSVDAG_SANITIZE=ON, builds, runs the
# unit tests and a tiny sweep under the sanitizers. Any sanitizer report fails the run,
# also one from a child process (the command-line tests run build-asan/ssvdag) whose exit
# status a test might not look at: every report goes to a log file, and any log file fails.
#   scripts/sanitize.sh [ctest args]   e.g. -R 'MeshRead' for one part
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bdir="$here/build-asan"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# clang (the fuzz build's compiler, installed by setup.sh) builds this tree in about two
# thirds of GCC's time under the sanitizers (measured: 15.4 vs 23.7 CPU-minutes for the
# whole run); GCC stays the fallback.
command -v clang++ >/dev/null && launcher+=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)
# Debug: assertions on; the option adds -O1 -g1 (and Debug's -g comes first, so -g1 wins).
cmake -S "$here" -B "$bdir" -DCMAKE_BUILD_TYPE=Debug -DSSVDAG_SANITIZE=ON -DSSVDAG_BUILD_BENCHMARKS=OFF \
  "${launcher[@]}" >/dev/null
cmake --build "$bdir" -j"$(nproc)"

# CI runs the whole suite but for what a sanitizer adds nothing to or that does not fit the
# time budget: the Python report tests, the viewer under Xvfb, and the shipped-mesh reads
# (the readers run on small files in MeshRead*). SANITIZE_EXCLUDE='^$' runs everything.
exclude=${SANITIZE_EXCLUDE:-'^(report_py|ViewCmd\.|Data/ShippedMesh\.|ShippedScene\.)'}

logs="$bdir/sanitizer-logs"
rm -rf "$logs" "$bdir/sweep-out"
mkdir -p "$logs"
# Leaks inside third-party libraries are theirs, not ours: scripts/lsan.supp names such
# libraries only, never our code.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$logs/asan:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$logs/ubsan"
export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp:print_suppressions=0"

# Mesa's DRI driver (llvmpipe) is unloaded when the last EGL display is terminated; what
# its once-per-process initialisation allocated then has no reference left and LSan
# reports it, from "<unknown module>" frames (Mesa 22.3, Debian 12). Preloaded, the driver
# stays mapped to the end, as it would in a process that keeps its display.
dri=$(ls /usr/lib/*/dri/swrast_dri.so 2>/dev/null | head -n 1 || true)
preload=${dri:+$dri${LD_PRELOAD:+:$LD_PRELOAD}}
preload=${preload:-${LD_PRELOAD:-}}

status=0
(cd "$bdir" && LD_PRELOAD="$preload" ctest --output-on-failure -j"$(nproc)" -E "$exclude" --timeout 600 "$@") || status=1
# A tiny sweep: every structure, both matchings, a CPU and a GL trace, levels 5 and 6.
LD_PRELOAD="$preload" "$bdir/ssvdag" sweep "$here/experiments/sanitize.json" --out "$bdir/sweep-out" --quiet || status=1

if compgen -G "$logs/*" >/dev/null; then
  echo "sanitize: sanitizer reports:" >&2
  for f in "$logs"/*; do
    echo "---- $f" >&2
    head -n 60 "$f" >&2
  done
  status=1
fi
((status == 0)) && echo "sanitize: no sanitizer report"
exit $status
