#!/usr/bin/env python3
"""CI regression check of a sweep against committed baseline records.

Exact: for every baseline run, voxels, nodes, nodes per level, bytes and the structure's
content hash must be identical (a change that alters them updates the baseline in the
same commit: rerun the sweep and copy the records). Speed: compared as ratios measured
in one run, so machine speed cancels out:
  - trace time of each structure over SVDAG's on the same scene/level/camera/backend;
  - build and trace throughput normalised by the calibration workload of the same run.
A figure fails when it is worse than the baseline by more than the tolerance (default
1.8x: wide enough for a noisy 2-core machine, narrow enough to catch a 2x slowdown).

usage: ci_check.py BASELINE_DIR NEW_DIR [--tolerance 1.8] [--update]
"""
import glob
import json
import os
import shutil
import statistics
import sys


def load(d):
    out = {}
    for f in glob.glob(os.path.join(d, "records", "*.json")):
        r = json.load(open(f))
        if r.get("schema_version") == 1 and r.get("kind") == "sweep_run":
            out[r["run_id"]] = r
    return out


def describe(r):
    c = r["config"]
    t = c.get("trace")
    s = f"{c['scene']} L{c['levels']} {c['structure']}"
    if c["structure"] in ("ussvdag", "ssvdag"):
        s += f" {c['matching']}"
    if c.get("ordering"):
        s += f" {c['ordering']}{'' if c['pointer_compaction'] else ' no-pc'}"
    if t:
        s += f" {t['backend']}:{t['camera']}"
    return s


def frame_time(r):
    # The fastest frame: interference on a shared machine only ever adds time.
    f = r["trace"].get("frame_seconds") or [r["trace"]["median_frame_seconds"]]
    return min(f)


def trace_ratios(recs):
    """(structure, matching, backend) -> median over scenes, levels and cameras of the
    frame time over SVDAG's frame time on the same scene/level/camera/backend."""
    base = {}
    for r in recs.values():
        c, t = r["config"], r["config"].get("trace")
        if t and c["structure"] == "svdag":
            base[(c["scene"], c["levels"], t["backend"], t["camera"])] = frame_time(r)
    groups = {}
    for r in recs.values():
        c, t = r["config"], r["config"].get("trace")
        if not t or c["structure"] == "svdag":
            continue
        k = (c["scene"], c["levels"], t["backend"], t["camera"])
        if k in base and base[k] > 0:
            groups.setdefault((c["structure"], c["matching"], t["backend"]), []).append(frame_time(r) / base[k])
    return {k: statistics.median(v) for k, v in groups.items()}


def normalised_speeds(recs):
    """Throughputs times the calibration time (dimensionless, machine speed cancels)."""
    builds, traces = [], []
    for r in recs.values():
        b = r["build"]
        cal = b.get("calibration_s") or 0
        if not cal:
            continue
        if not b.get("cached") and not b.get("voxelization_from_cache"):
            t = b["timings_s"]
            sec = t["voxelize"] + t["reduce"]
            if sec > 0:
                builds.append(r["voxels"] / sec * cal)
        if r.get("trace"):
            traces.append(r["trace"]["rays_per_second"] * cal)
    return (statistics.median(builds) if builds else None, statistics.median(traces) if traces else None)


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    tol = 1.8
    if "--tolerance" in argv:
        tol = float(argv[argv.index("--tolerance") + 1])
        args = [a for a in args if a != str(argv[argv.index("--tolerance") + 1])]
    if len(args) != 2:
        print(__doc__)
        return 2
    base_dir, new_dir = args
    if "--update" in argv:
        shutil.rmtree(os.path.join(base_dir, "records"), ignore_errors=True)
        shutil.copytree(os.path.join(new_dir, "records"), os.path.join(base_dir, "records"))
        print(f"baseline updated from {new_dir}")
        return 0
    base, new = load(base_dir), load(new_dir)
    if not base:
        print(f"ci_check: no baseline records in {base_dir}")
        return 1
    failures = []
    rows = []
    for rid, b in sorted(base.items(), key=lambda kv: describe(kv[1])):
        n = new.get(rid)
        if n is None:
            failures.append(f"missing run {describe(b)} ({rid})")
            continue
        for field, get in (("voxels", lambda r: r["voxels"]), ("nodes", lambda r: r["structure"]["nodes"]),
                           ("nodes_per_level", lambda r: r["structure"]["nodes_per_level"]),
                           ("bytes", lambda r: r["structure"]["bytes"]),
                           ("content_hash", lambda r: r["structure"]["content_hash"]),
                           ("hit_voxel_hash", lambda r: (r.get("trace") or {}).get("hit_voxel_hash"))):
            if get(b) != get(n):
                rows.append((describe(b), field, str(get(b)), str(get(n))))
                failures.append(f"{describe(b)}: {field} changed")
    if rows:
        print("Exact figures that moved (update results/baseline/ci in the same commit if intended):")
        print(f"| run | figure | baseline | now |\n|---|---|---|---|")
        for r in rows:
            print("| " + " | ".join(r) + " |")
    print("\nSpeed, as ratios measured within one run (worse than baseline by more than "
          f"{tol:.2f}x fails):")
    print("| figure | baseline | now | now/baseline | |\n|---|---:|---:|---:|---|")
    bt, nt = trace_ratios(base), trace_ratios(new)
    for k in sorted(bt):
        if k not in nt:
            continue
        rel = nt[k] / bt[k]
        bad = rel > tol
        print(f"| trace time {k[0]} ({k[1]}) / svdag, {k[2]}, median over scenes | {bt[k]:.3f} | {nt[k]:.3f} | {rel:.2f} | {'FAIL' if bad else 'ok'} |")
        if bad:
            failures.append(f"trace time ratio {k} is {rel:.2f}x the baseline's")
    for name, bv, nv in zip(("build throughput x calibration", "trace rays/s x calibration"), normalised_speeds(base),
                            normalised_speeds(new)):
        if bv is None or nv is None:
            continue
        rel = bv / nv
        bad = rel > tol
        print(f"| {name} (median) | {bv:.4g} | {nv:.4g} | {nv / bv:.2f} | {'FAIL' if bad else 'ok'} |")
        if bad:
            failures.append(f"{name} dropped to {nv / bv:.2f} of the baseline")
    if failures:
        print(f"\nci_check: {len(failures)} failure(s):")
        for f in failures[:50]:
            print("  - " + f)
        return 1
    print(f"\nci_check: {len(base)} baseline runs reproduced exactly; speed within tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
