#!/usr/bin/env bash
# Sets up (packages + Release build), runs the whole test suite, then the CI regression
# sweep (experiments/ci.json) against the committed baseline (results/baseline/ci):
# counts, bytes and hashes must match exactly, speed ratios must stay within tolerance.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh"
cd "$here/build"
ctest --output-on-failure -j"$(nproc)" "$@"
cd "$here"
rm -rf out/ci
build/ssvdag sweep experiments/ci.json --out out/ci --quiet
python3 experiments/ci_check.py results/baseline/ci out/ci
