#!/usr/bin/env python3
"""The voxel tracer's time against Embree's on the same rays, as medians with 95 % intervals.

Each case is `LABEL=MESH:LEVELS:STRUCTURE:CAMERA`; every round runs `ssvdag accuracy` once
per case (the order reversed every other round), which builds the structure from the mesh
and times the voxel tracer and Embree frame by frame, alternating (raytrace/accuracy). A
round's value is the median of its per-frame ratios (voxel frame / the Embree frame right
after it, so a drift of the shared machine's speed mostly cancels); the report gives, per
case, the median over the rounds with its 95 % bootstrap interval (report_stats.median_ci),
and the median voxel and Embree frame times. The options after `--` go to every run
(image size, --frames, -j, --embree packet16, --no-beam, ...). The JSON written with --json
keeps the records' `tool` (the binary's git revision) and `machine`.

  /usr/bin/python3 experiments/ab_embree.py --rounds 5 \\
      conf11=conference/conference.obj.gz:11:svdag:center \\
      bunny13=stanford-bunny/stanford-bunny.obj:13:ssvdag:overview \\
      -- --width 1280 --height 720 --frames 5 -j 1
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_stats import median_ci  # noqa: E402


def parse_case(text):
    """(label, mesh, levels, structure, camera) of LABEL=MESH:LEVELS:STRUCTURE:CAMERA."""
    if "=" not in text:
        raise ValueError(f"case {text!r}: expected LABEL=MESH:LEVELS:STRUCTURE:CAMERA")
    label, rest = text.split("=", 1)
    parts = rest.rsplit(":", 3)
    if len(parts) != 4 or not all(parts) or not parts[1].isdigit():
        raise ValueError(f"case {text!r}: expected LABEL=MESH:LEVELS:STRUCTURE:CAMERA (LEVELS one integer)")
    return label, parts[0], int(parts[1]), parts[2], parts[3]


def round_of(record):
    """(median per-frame ratio, median voxel s, median Embree s) of one accuracy record."""
    v, m = record["voxel_frame_seconds"], record["mesh_frame_seconds"]
    if not v or len(v) != len(m) or not all(x > 0 for x in m):
        raise ValueError("accuracy record without paired frame times")
    return statistics.median(x / y for x, y in zip(v, m)), statistics.median(v), statistics.median(m)


def run_case(binary, case, extra):
    _, mesh, levels, structure, camera = case
    cmd = [binary, "accuracy", mesh, "-L", str(levels), "--structure", structure, "--camera", camera, "--json"] + extra
    out = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({out.returncode}): {out.stderr.strip()}")
    lines = [line for line in out.stdout.splitlines() if line.startswith("{")]
    if len(lines) != 1:
        raise RuntimeError(f"{' '.join(cmd)}: expected one JSON record, got {len(lines)}")
    return json.loads(lines[0])


def summary(label, rounds):
    """One report line for a case's rounds [(ratio, voxel s, Embree s), ...]."""
    med, lo, hi = median_ci([r[0] for r in rounds])
    iv = "" if lo is None else f" [{lo:.2f}, {hi:.2f}]"
    vox = statistics.median(r[1] for r in rounds) * 1e3
    emb = statistics.median(r[2] for r in rounds) * 1e3
    return f"{label}: voxel / Embree {med:.2f}{iv} (median, 95 %, {len(rounds)} rounds); {vox:.0f} / {emb:.0f} ms"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--binary", default="build/ssvdag", help="the ssvdag executable")
    ap.add_argument("--json", metavar="FILE", help="also write every round's figures here")
    ap.add_argument("cases", nargs="+", help="LABEL=MESH:LEVELS:STRUCTURE:CAMERA, then -- and the accuracy options")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    args, extra = ap.parse_args(argv[:cut]), argv[cut + 1:]
    try:
        cases = [parse_case(c) for c in args.cases]
    except ValueError as e:
        ap.error(str(e))
    if len({c[0] for c in cases}) != len(cases):
        ap.error("case labels must be distinct")
    rounds = {c[0]: [] for c in cases}
    prov = {}
    for r in range(args.rounds):
        for case in cases if r % 2 == 0 else list(reversed(cases)):
            rec = run_case(args.binary, case, extra)
            if not prov:
                # The records say which binary and machine made them (the same for every run).
                prov = {"tool": rec.get("tool"), "machine": rec.get("machine")}
                print(f"{args.binary}: {prov['tool']}; {prov['machine']}", flush=True)
            rounds[case[0]].append(round_of(rec))
        print(f"round {r + 1}: " + "  ".join(f"{c[0]} {rounds[c[0]][-1][0]:.2f}" for c in cases), flush=True)
    for c in cases:
        print(summary(c[0], rounds[c[0]]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"command": sys.argv, "binary": args.binary, **prov, "cases": {c[0]: {"mesh": c[1], "levels": c[2], "structure": c[3], "camera": c[4],
                                                              "rounds": rounds[c[0]]} for c in cases}}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
