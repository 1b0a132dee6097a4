#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, ASan + UBSan) into build-fuzz/ and runs each
# for a fixed time, nproc at a time. Any crash, sanitizer report, uncaught non-ssv
# exception, input slower than -timeout or allocation past -rss_limit_mb fails the run;
# the input that did it is left as build-fuzz/findings/<target>-crash-* (or -timeout-*,
# -oom-*). Seeds: fuzz/corpus/<kind>/ (committed, read only); what the fuzzer adds goes to
# build-fuzz/work/<target>/, which later runs start from.
#   scripts/fuzz.sh [seconds per target, default 20] [target ...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-20}
shift || true
bdir="$here/build-fuzz"
targets=("$@")
((${#targets[@]})) || targets=(fuzz_obj fuzz_ply fuzz_off fuzz_stl fuzz_gz fuzz_zip fuzz_structure
  fuzz_structure_sum fuzz_symvox fuzz_sweep_config)

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$bdir" -DCMAKE_BUILD_TYPE=Debug -DSSVDAG_FUZZ=ON \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" >/dev/null
cmake --build "$bdir" -j"$(nproc)" --target "${targets[@]}"

corpus_of() {  # target -> its seed folder
  case $1 in
    fuzz_structure | fuzz_structure_sum) echo structure ;;
    *) echo "${1#fuzz_}" ;;
  esac
}
mkdir -p "$bdir/findings" "$bdir/logs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp:print_suppressions=0"
run_one() {
  local t=$1 seeds work
  seeds="$here/fuzz/corpus/$(corpus_of "$t")"
  work="$bdir/work/$t"
  mkdir -p "$work"
  if "$bdir/fuzz/$t" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$bdir/findings/$t-" "$work" "$seeds" >"$bdir/logs/$t.log" 2>&1; then
    echo "fuzz: $t ok, $(grep -o 'stat::number_of_executed_units: [0-9]*' "$bdir/logs/$t.log" | awk '{print $2}') runs in ${secs} s"
  else
    echo "fuzz: $t FAILED (build-fuzz/logs/$t.log):"
    grep -E 'ERROR|SUMMARY|fuzz:|Test unit written' "$bdir/logs/$t.log" | head -n 20
    return 1
  fi
}
export -f run_one corpus_of
export here bdir secs
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'run_one {}'
