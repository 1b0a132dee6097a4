#!/usr/bin/env python3
"""Interleaved A/B timing of whole builds: each structure built alone from the mesh
(`ssvdag build MESH -L N --structures S`), so each pays only for the reduction passes and
the encoder it needs, unlike a sweep's records, which charge every structure of a group
with the group's shared voxelization and its one reduction pass over all matchings.

Every round builds each structure once, in alternating order (A B C, then C B A); the
report is, per structure against the first, the median of the per-round ratios of the
build's CPU time (user + system of the process, from wait4) and of its wall time, with
95 % bootstrap intervals (report_stats.paired_ratio), and whether each structure's content
hash stayed the same in every round. --json writes the raw times with the configuration,
the binary's git revision and the machine.

  /usr/bin/python3 experiments/ab_build.py --rounds 3 --binary build/ssvdag \\
      stanford-dragon/dragon_vrip_res3.ply -L 13 ssvdag cube48pt -- -j1
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_stats import paired_ratio  # noqa: E402


def build_once(binary, mesh, levels, structure, extra, out):
    cmd = [binary, "build", mesh, "-L", str(levels), "--structures", structure, "-q", "-o", out] + extra
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode(errors="replace")
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {err.strip()}")
    with open(os.path.join(out, "build.json")) as f:
        rec = json.load(f)
    s = rec["structures"][structure]
    return {"cpu_s": usage.ru_utime + usage.ru_stime, "wall_s": rec["timings_s"]["total"],
            "timings_s": rec["timings_s"], "content_hash": s["content_hash"], "bytes": s["bytes"],
            "revision": rec.get("tool", {}).get("git_revision"), "machine": rec.get("machine"),
            "peak_rss_kb": usage.ru_maxrss}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--binary", default="build/ssvdag")
    ap.add_argument("--json", help="write the raw times and the configuration here")
    ap.add_argument("-L", "--levels", type=int, required=True)
    ap.add_argument("mesh")
    ap.add_argument("structures", nargs="+", help="the first is the reference; then -- and build options")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args, extra = ap.parse_args(argv[:cut]), argv[cut + 1:]
    if len(args.structures) < 2:
        ap.error("need two structures at least")
    runs = {s: [] for s in args.structures}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            order = args.structures if r % 2 == 0 else list(reversed(args.structures))
            for s in order:
                runs[s].append(build_once(args.binary, args.mesh, args.levels, s, extra, os.path.join(tmp, s)))
            print(f"round {r + 1}: " + "  ".join(f"{s} {runs[s][-1]['cpu_s']:.2f} s CPU" for s in args.structures),
                  flush=True)
    ref = args.structures[0]
    summary = {}
    for s in args.structures[1:]:
        parts, summary[s] = [], {}
        for what in ("cpu_s", "wall_s"):
            med, lo, hi, sig = paired_ratio([x[what] for x in runs[s]], [x[what] for x in runs[ref]])
            summary[s][what] = {"median": med, "low": lo, "high": hi, "significant": sig}
            parts.append(f"{what.split('_')[0]} {med:.3f}" + ("" if lo is None else f" [{lo:.3f}, {hi:.3f}]"))
        same = len({x["content_hash"] for x in runs[s]}) == 1
        print(f"{s}/{ref} {args.mesh} L{args.levels}: " + ", ".join(parts) +
              f" (median, 95 %), {args.rounds} rounds, " + ("same content hash" if same else "content hash varied"))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"mesh": args.mesh, "levels": args.levels, "structures": args.structures, "build_options": extra,
                       "rounds": args.rounds, "binary": args.binary, "git_revision": runs[ref][0]["revision"],
                       "machine": runs[ref][0]["machine"] or {"node": platform.node(), "cpus": os.cpu_count()},
                       "ratios": summary, "runs": runs}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
