#!/usr/bin/env bash
# Validates experiments/run_slurm.sh on a single-node Slurm cluster started here, for the
# length of the test: munged, slurmctld and slurmd (Debian packages munge and slurm-wlm)
# with every config, socket, state and log file under a temporary folder (nothing under
# /etc is changed; the existing /etc/munge/munge.key is used, or a key made in the folder).
# Needs root (slurmd runs the jobs as the submitting user and must be able to setuid).
#
# What it runs: a tiny sweep (three procedural scenes at 2^6 and 2^7, 42 runs in 6
# (scene, level) groups) as `sbatch --wait --array=1-3 experiments/run_slurm.sh` (starting
# at 1 to exercise the offset), then `ssvdag report` on the shared output folder, and the
# same sweep unsharded. Passes when the array's 3 tasks succeed, every group is built by
# exactly one task (6 builds in all), the records equal the unsharded ones (timings, machine
# and paths aside) and the reports' memory tables are byte-identical. The daemons are
# stopped (by their pids) on exit; their logs are printed on failure.
#   experiments/slurm_local_test.sh [build/ssvdag]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
ssvdag=$(realpath "${1:-$root/build/ssvdag}")
[[ -x $ssvdag ]] || { echo "slurm_local_test.sh: no binary at $ssvdag" >&2; exit 2; }
for t in munged slurmctld slurmd sbatch squeue; do
  command -v "$t" > /dev/null || { echo "slurm_local_test.sh: $t missing (apt-get install slurm-wlm munge)" >&2; exit 2; }
done
[[ $(id -u) == 0 ]] || { echo "slurm_local_test.sh: needs root (slurmd)" >&2; exit 2; }

tmp=$(mktemp -d /tmp/ssvdag_slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
  done
  if [[ $rc != 0 ]]; then
    for f in "$tmp"/log/*.log "$tmp"/out/slurm-*.out; do
      [[ -f $f ]] && { echo "== $f"; tail -n 30 "$f"; }
    done
  fi
  rm -rf "$tmp"
  exit $rc
}
trap cleanup EXIT
mkdir -p "$tmp"/{log,state,spool,munge,out}
chmod 700 "$tmp/munge"

# munge: its own socket, pid and seed files; the system key.
key=/etc/munge/munge.key
if [[ ! -r $key ]]; then
  key=$tmp/munge/munge.key
  dd if=/dev/urandom of="$key" bs=1 count=1024 status=none
  chmod 400 "$key"
fi
sock=$tmp/munge/munge.socket
munged --force --socket="$sock" --key-file="$key" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed"
for _ in $(seq 50); do [[ -s $tmp/munge/munged.pid ]] && break; sleep 0.1; done
pids+=("$(cat "$tmp/munge/munged.pid")")

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
port=$(( 16817 + RANDOM % 1000 ))
cat > "$tmp/slurm.conf" << EOF
ClusterName=ssvdag-local
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool/%n
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for f in slurmctld slurmd; do
  for _ in $(seq 100); do [[ -s $tmp/$f.pid ]] && break; sleep 0.1; done
  [[ -s $tmp/$f.pid ]] || { echo "FAIL: $f did not start"; exit 1; }
  pids+=("$(cat "$tmp/$f.pid")")
done
for _ in $(seq 100); do
  state=$(sinfo -h -N -o '%T' 2> /dev/null || true)
  [[ $state == idle* ]] && break
  sleep 0.3
done
echo "slurm: $(sinfo -h -o '%P %a %D %T %c CPUs' 2> /dev/null || echo 'sinfo failed')"
[[ $state == idle* ]] || { echo "FAIL: node not idle (state '$state')"; exit 1; }

cat > "$tmp/tiny.json" << 'EOF'
{"name": "tiny", "datasets": ["proc:plant", "proc:atrium", "proc:statue"], "levels": [6, 7],
 "structures": ["svo", "svdag", "esvdag", "ussvdag", "ssvdag"], "axes": {"matching": ["exact", "paper"]},
 "threads": 1}
EOF
cd "$root"
export SSVDAG=$ssvdag
job=$(sbatch --parsable --wait --array=1-3 --cpus-per-task=1 --mem=256M --time=00:20:00 \
  --output="$tmp/out/slurm-%A_%a.out" experiments/run_slurm.sh "$tmp/tiny.json" "$tmp/out/sharded") ||
  { echo "FAIL: sbatch --wait returned non-zero"; exit 1; }
echo "slurm job $job:"
cat "$tmp"/out/slurm-*.out
"$ssvdag" report "$tmp/out/sharded" > /dev/null 2>&1
"$ssvdag" sweep "$tmp/tiny.json" --out "$tmp/out/whole" --quiet
"$ssvdag" report "$tmp/out/whole" > /dev/null 2>&1
python3 - "$tmp/out" << 'EOF'
import glob, json, os, re, sys
d = sys.argv[1]
fail = []
logs = sorted(glob.glob(os.path.join(d, "slurm-*.out")))
text = "".join(open(f).read() for f in logs)
shards = re.findall(r"runs in this shard.*\((\d+) builds", text)
if len(logs) != 3 or len(shards) != 3:
    fail.append(f"{len(logs)} task logs, {len(shards)} finished shards (want 3)")
if sum(map(int, shards)) != 6:
    fail.append(f"{sum(map(int, shards))} builds over the tasks for 6 (scene, level) groups")
def records(x):
    out = {}
    for f in os.listdir(os.path.join(d, x, "records")):
        r = json.load(open(os.path.join(d, x, "records", f)))
        for k in ("build", "machine"):
            r.pop(k, None)
        r["input"].pop("path", None)
        out[f] = r
    return out
a, b = records("sharded"), records("whole")
if a != b:
    fail.append(f"records differ from the unsharded run ({len(a)} vs {len(b)})")
for name in ("table2.csv", "table2.tex", "headline.csv"):
    if open(os.path.join(d, "sharded", name)).read() != open(os.path.join(d, "whole", name)).read():
        fail.append(f"{name} differs from the unsharded report's")
if fail:
    print("FAIL:\n  " + "\n  ".join(fail))
    sys.exit(1)
print(f"OK: Slurm array of 3 tasks = unsharded sweep ({len(a)} records, memory tables identical), "
      "one build per (scene, level) group")
EOF
