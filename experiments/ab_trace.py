#!/usr/bin/env python3
"""Interleaved A/B timing of `ssvdag render` (or any commands that print its --json record).

Each arm is `LABEL=BINARY:FILE[:FLAGS]` (BINARY the ssvdag executable, FILE the .ssv
structure, FLAGS comma-separated render options of that arm alone, e.g. `:--no-beam`);
every round renders each arm once, in alternating order (A B, then B A, so a drift of the
shared machine's speed within a round cancels), on the same view and rays. The report is,
per arm against the first, the median of the per-round frame-time ratios with its 95 %
bootstrap interval (report_stats.paired_ratio), both of the median frame time (wall
clock) and of the frames' CPU time (`frame_cpu_seconds` of the record: the process's CPU
time across each frame, all threads; with -j 1 far less disturbed by other processes on a
shared machine than the wall clock; binaries without it give the whole process's), and
whether the two arms traced the same voxels (hit_voxel_hash). Only ratios from one
interleaved run mean anything on a shared machine.

  /usr/bin/python3 experiments/ab_trace.py --rounds 7 \\
      base=/work/wt-trace-base/build/ssvdag:conf13.ssvdag.ssv \\
      cand=build/ssvdag:conf13.ssvdag.ssv -- --orbit 60,15,0.15 --no-shadows -j 1
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_stats import paired_ratio  # noqa: E402


def run_arm(binary, path, extra, frames, png, backend="cpu"):
    """(median frame seconds, process CPU seconds, hit hash) of one render."""
    cmd = [binary, "render", path, "--backend", backend, "--frames", str(frames), "--json", "-o", png] + extra
    with tempfile.TemporaryFile("w+") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode})")
        out.seek(0)
        rec = json.loads(out.read().strip().splitlines()[-1])
    # The frames' own CPU time where the binary records it, else the whole process's.
    cpu = statistics.median(rec["frame_cpu_seconds"]) if rec.get("frame_cpu_seconds") else usage.ru_utime + usage.ru_stime
    return rec["median_frame_seconds"], cpu, rec["hit_voxel_hash"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--frames", type=int, default=3, help="frames per render (their median is the round's time)")
    ap.add_argument("--backend", choices=["cpu", "gl"], default="cpu",
                    help="gl: frame times from GL timer queries; its CPU column is the whole process's")
    ap.add_argument("--ratio", action="append", default=[], metavar="A/B",
                    help="also report arm A against arm B (default: every arm against the first)")
    ap.add_argument("arms", nargs="+", help="LABEL=BINARY:FILE[:FLAGS], then -- and the render options")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args, extra = ap.parse_args(argv[:cut]), argv[cut + 1:]
    arms = []
    for a in args.arms:
        label, rest = a.split("=", 1)
        binary, path, *flags = rest.split(":", 2)
        arms.append((label, binary, path, flags[0].split(",") if flags else []))
    if len(arms) < 2:
        ap.error("need two arms at least")
    times = {a[0]: [] for a in arms}
    cpu = {a[0]: [] for a in arms}
    hashes = {a[0]: set() for a in arms}
    with tempfile.TemporaryDirectory() as tmp:
        png = os.path.join(tmp, "ab.png")
        for r in range(args.rounds):
            order = arms if r % 2 == 0 else list(reversed(arms))
            for label, binary, path, flags in order:
                t, c, h = run_arm(binary, path, extra + flags, args.frames, png, args.backend)
                times[label].append(t)
                cpu[label].append(c)
                hashes[label].add(h)
            print(f"round {r + 1}: " + "  ".join(f"{a[0]} {times[a[0]][-1] * 1e3:.1f} ms" for a in arms), flush=True)
    pairs = [(a[0], arms[0][0]) for a in arms[1:]]
    pairs += [p for p in (tuple(r.split("/", 1)) for r in args.ratio) if p not in pairs]
    for num, den in pairs:
        same = "same voxels" if hashes[num] == hashes[den] else "different voxels"
        parts = []
        for what, xs in (("frame", times), ("CPU", cpu)):
            med, lo, hi, _ = paired_ratio(xs[num], xs[den])
            parts.append(f"{what} {med:.3f}" + ("" if lo is None else f" [{lo:.3f}, {hi:.3f}]"))
        print(f"{num}/{den}: " + ", ".join(parts) + f" (median, 95 %), {len(times[den])} pairs, {same}")
    for label, *_ in arms:
        if len(hashes[label]) != 1:
            print(f"{label}: hit hash varied between rounds: {sorted(hashes[label])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
