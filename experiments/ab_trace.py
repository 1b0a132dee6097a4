#!/usr/bin/env python3
"""Interleaved A/B timing of `ssvdag render` (or any commands that print its --json record).

Each arm is `LABEL=BINARY:FILE` (BINARY the ssvdag executable, FILE the .ssv structure);
every round renders each arm once, in alternating order (A B, then B A, so a drift of the
shared machine's speed within a round cancels), on the same view and rays. The report is,
per arm against the first, the median of the per-round frame-time ratios with its 95 %
bootstrap interval (report_stats.paired_ratio), and whether every arm traced the same
voxels (hit_voxel_hash) when they trace the same file. Only ratios from one interleaved
run mean anything on a shared machine.

  /usr/bin/python3 experiments/ab_trace.py --rounds 7 \\
      base=/work/wt-trace-base/build/ssvdag:conf13.ssvdag.ssv \\
      cand=build/ssvdag:conf13.ssvdag.ssv -- --orbit 60,15,0.15 --no-shadows -j 1
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_stats import paired_ratio  # noqa: E402


def run_arm(binary, path, extra, frames, png):
    cmd = [binary, "render", path, "--backend", "cpu", "--frames", str(frames), "--json", "-o", png] + extra
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    rec = json.loads(out.strip().splitlines()[-1])
    return rec["median_frame_seconds"], rec["hit_voxel_hash"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--frames", type=int, default=3, help="frames per render (their median is the round's time)")
    ap.add_argument("--ratio", action="append", default=[], metavar="A/B",
                    help="also report arm A against arm B (default: every arm against the first)")
    ap.add_argument("arms", nargs="+", help="LABEL=BINARY:FILE, then -- and the render options")
    args, extra = ap.parse_known_args()
    if extra and extra[0] == "--":
        extra = extra[1:]
    arms = []
    for a in args.arms:
        label, rest = a.split("=", 1)
        binary, path = rest.split(":", 1)
        arms.append((label, binary, path))
    if len(arms) < 2:
        ap.error("need two arms at least")
    times = {a[0]: [] for a in arms}
    hashes = {a[0]: set() for a in arms}
    with tempfile.TemporaryDirectory() as tmp:
        png = os.path.join(tmp, "ab.png")
        for r in range(args.rounds):
            order = arms if r % 2 == 0 else list(reversed(arms))
            for label, binary, path in order:
                t, h = run_arm(binary, path, extra, args.frames, png)
                times[label].append(t)
                hashes[label].add(h)
            print(f"round {r + 1}: " + "  ".join(f"{a[0]} {times[a[0]][-1] * 1e3:.1f} ms" for a in arms), flush=True)
    pairs = [(a[0], arms[0][0]) for a in arms[1:]] + [tuple(r.split("/", 1)) for r in args.ratio]
    for num, den in pairs:
        med, lo, hi, _ = paired_ratio(times[num], times[den])
        same = "same voxels" if hashes[num] == hashes[den] else "different voxels"
        iv = "no interval" if lo is None else f"95 % [{lo:.3f}, {hi:.3f}]"
        print(f"{num}/{den}: median {med:.3f}, {iv}, {len(times[den])} pairs, {same}")
    for label, _, _ in arms:
        if len(hashes[label]) != 1:
            print(f"{label}: hit hash varied between rounds: {sorted(hashes[label])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
