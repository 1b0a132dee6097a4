#!/usr/bin/env bash
# End-to-end test of the GNU parallel route (experiments/run_parallel.sh; Debian package
# `parallel`): a tiny sweep (three procedural scenes at 2^6 and 2^7) run as 3 shards by GNU
# parallel, and again with the two-argument form (N = cores), against the same sweep run
# unsharded. Checks: every (scene, level) group is built in exactly one shard (6 builds in
# all), the shards' records are the unsharded records (timings, machine and paths aside),
# and the reports' memory tables are byte-identical.
#   experiments/test_parallel.sh [build/ssvdag]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
ssvdag=$(realpath "${1:-$root/build/ssvdag}")
command -v parallel > /dev/null || { echo "test_parallel.sh: GNU parallel not installed (apt-get install parallel)" >&2; exit 2; }
[[ -x $ssvdag ]] || { echo "test_parallel.sh: no binary at $ssvdag" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/tiny.json" << 'EOF'
{"name": "tiny", "datasets": ["proc:plant", "proc:atrium", "proc:statue"], "levels": [6, 7],
 "structures": ["svo", "svdag", "esvdag", "ussvdag", "ssvdag"], "axes": {"matching": ["exact", "paper"]},
 "threads": 1}
EOF
cd "$root"
export SSVDAG=$ssvdag
experiments/run_parallel.sh "$tmp/tiny.json" "$tmp/sharded" 3 > "$tmp/sharded.log" 2>&1 ||
  { cat "$tmp/sharded.log"; echo "FAIL: run_parallel.sh with 3 shards"; exit 1; }
experiments/run_parallel.sh "$tmp/tiny.json" "$tmp/two_args" > "$tmp/two_args.log" 2>&1 ||
  { cat "$tmp/two_args.log"; echo "FAIL: run_parallel.sh CONFIG OUT (two arguments)"; exit 1; }
"$ssvdag" sweep "$tmp/tiny.json" --out "$tmp/whole" --quiet > "$tmp/whole.log"
"$ssvdag" report "$tmp/whole" > /dev/null 2>&1
cat "$tmp/sharded.log"
python3 - "$tmp" << 'EOF'
import json, os, re, sys
tmp = sys.argv[1]
fail = []
def builds(log):
    return sum(int(m) for m in re.findall(r"\((\d+) builds", open(os.path.join(tmp, log)).read()))
groups = 6
for log, shards in (("sharded.log", 3), ("whole.log", 1)):
    if builds(log) != groups:
        fail.append(f"{log}: {builds(log)} builds for {groups} (scene, level) groups")
if len(re.findall(r"runs in this shard", open(os.path.join(tmp, "sharded.log")).read())) != 3:
    fail.append("sharded.log: not 3 shards")
def records(d):
    out = {}
    for f in os.listdir(os.path.join(tmp, d, "records")):
        r = json.load(open(os.path.join(tmp, d, "records", f)))
        for k in ("build", "machine"):
            r.pop(k, None)
        r["input"].pop("path", None)
        out[f] = r
    return out
whole = records("whole")
for d in ("sharded", "two_args"):
    got = records(d)
    if got != whole:
        fail.append(f"{d}: records differ from the unsharded run ({len(got)} vs {len(whole)} files)")
    for name in ("table2.csv", "table2.tex", "headline.csv"):
        a, b = (open(os.path.join(tmp, x, name)).read() for x in (d, "whole"))
        if a != b:
            fail.append(f"{d}/{name} differs from the unsharded report's")
print(f"{len(whole)} records, {groups} groups")
if fail:
    print("FAIL:\n  " + "\n  ".join(fail))
    sys.exit(1)
print("OK: GNU parallel shards = unsharded sweep (records and memory tables), one build per group")
EOF
