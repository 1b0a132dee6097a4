#!/usr/bin/env bash
# A sweep spread over local or remote workers with GNU parallel (Debian package
# `parallel`): N shards of one config into one output directory, then the report.
#   experiments/run_parallel.sh CONFIG OUT [N] [PARALLEL OPTIONS...]
#   experiments/run_parallel.sh experiments/paper.json out/paper 4 --sshlogin host1,host2
# N defaults to the number of cores. Each shard takes whole (scene, level) groups, so the
# shards never write one cache folder and no voxelization is repeated. $SSVDAG names the
# binary (default build/ssvdag). Exits non-zero when a shard or the report fails.
set -euo pipefail
config=${1:?usage: run_parallel.sh CONFIG OUT [N] [PARALLEL OPTIONS...]}
out=${2:?usage: run_parallel.sh CONFIG OUT [N] [PARALLEL OPTIONS...]}
n=${3:-$(nproc)}
shift $(( $# < 3 ? $# : 3 ))
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "run_parallel.sh: N must be a positive integer, got '$n'" >&2; exit 2; }
ssvdag=${SSVDAG:-build/ssvdag}
seq 0 $((n - 1)) | parallel --will-cite --halt soon,fail=1 --line-buffer "$@" \
  "$ssvdag" sweep "$config" --out "$out" --shard {}/"$n" --quiet
"$ssvdag" report "$out"
