#!/usr/bin/env bash
# A sweep spread over local or remote workers with GNU parallel (Debian package
# `parallel`): N shards of one config into one output directory, then the report.
#   experiments/run_parallel.sh experiments/paper.json out/paper 4 [--sshlogin host1,host2]
set -euo pipefail
config=${1:?config}
out=${2:?out dir}
n=${3:-$(nproc)}
shift 3 || true
seq 0 $((n - 1)) | parallel --line-buffer "$@" build/ssvdag sweep "$config" --out "$out" --shard {}/"$n" --quiet
build/ssvdag report "$out"
