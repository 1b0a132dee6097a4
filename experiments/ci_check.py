#!/usr/bin/env python3
"""CI regression check of a sweep against committed baseline records.

Exact: for every baseline run, voxels, nodes, nodes per level, bytes, the structure's
content hash and the trace's hit-voxel hash must be identical (a change that alters them
updates the baseline in the same commit: rerun the sweep and copy the records).

Speed, per stage, each as a ratio to the calibration workload measured in the same
process (build.calibration_s), so machine speed cancels out:
  - voxelize (every (scene, levels) group that voxelized a mesh),
  - reduce, per matching (each reduction pass of each group),
  - encode, per format (every structure of that format),
  - trace, per format and backend (every traced run: a slowdown of the traversal that all
    formats share shows here, where ratios between formats would cancel it).
A stage's figure is the sum over its items of the fastest repeat (sweep `repeats`: a build
repeated after a warm-up, interleaved frames after a warm-up frame; interference only ever
adds time) over the fastest calibration. Where both runs recorded CPU time (`cpu_raw_s`,
`frame_cpu_seconds`, `calibration_cpu_raw_s`), CPU time is compared: it leaves out the
time other processes had the cores, so load beside the sweep cancels far better than in
wall time. Each figure's ratio to the baseline's (now/baseline) is set against the run's
machine factor, the lower quartile of those ratios over all the stages: a stage fails when
its ratio is more than the tolerance (default 1.5x: a 2x slowdown fails) above the machine
factor, and the whole run fails when the machine factor itself is more than
UNIFORM_TOLERANCE (1.9x: every stage twice as slow against the calibration fails). Why two
limits: the calibration does not track the stages from one machine (or one machine state)
to another: CI's run of 2026-12-21 (another machine) had every stage at 1.31-1.56x its
baseline ratio, and runs on a machine after hours of 10 GB builds at 1.3-2.2x, with
unchanged code, while within each run the stages stayed within 1.3x of each other. A
slowdown of code that some stages share (the traversal: three trace stages; the encoders:
six) leaves at least a quarter of the stages untouched, so the lower quartile still reads
the machine and each slowed stage stands out against it. A stage whose items sum to less
than MIN_STAGE_S (1 ms) in both runs is too short for the clocks to time (the SVO encoder:
0.08 ms over its 6 items, which read 1.24x its baseline in an unchanged run): it is shown,
and neither judged nor counted in the machine factor.

usage: ci_check.py BASELINE_DIR NEW_DIR [--tolerance 1.5] [--update]
"""
import glob
import json
import os
import shutil
import statistics
import sys

TOLERANCE = 1.5
UNIFORM_TOLERANCE = 1.9
MIN_STAGE_S = 0.001


def machine_factor(ratios):
    """The lower quartile of the stages' now/baseline ratios (1 where there are too few to
    tell the machine from the stages)."""
    xs = sorted(ratios)
    return xs[len(xs) // 4] if len(xs) >= 4 else 1.0


def reads_matching(c):
    """The record's config says whether its structure reads the matching option: the
    sweep records "identity" for every structure that does not (no list of formats here)."""
    return c.get("matching", "identity") != "identity"


def load(d):
    out = {}
    for f in glob.glob(os.path.join(d, "records", "*.json")):
        with open(f) as fh:
            r = json.load(fh)
        if r.get("schema_version") == 1 and r.get("kind") == "sweep_run":
            out[r["run_id"]] = r
    return out


def describe(r, trace=True):
    c = r["config"]
    t = c.get("trace") if trace else None
    s = f"{c['scene']} L{c['levels']} {c['structure']}"
    if reads_matching(c):
        s += f" {c['matching']}"
    if c.get("ordering"):
        s += f" {c['ordering']}{'' if c['pointer_compaction'] else ' no-pc'}"
    if c.get("leaf_size"):
        s += f" leaf{c['leaf_size']}"
    if t:
        s += f" {t['backend']}:{t['camera']}"
    return s


def has_cpu(recs):
    """Whether every record that the speed figures read carries CPU times."""
    for r in recs.values():
        b = r.get("build") or {}
        if not b.get("calibration_cpu_raw_s"):
            return False
        if not b.get("cached") and not b.get("cpu_raw_s"):
            return False
        if r.get("trace") and not r["trace"].get("frame_cpu_seconds"):
            return False
    return True


def fastest(b, stage, cpu):
    """The fastest timed repeat of a build stage (the median where repeats are not recorded)."""
    raw = (b.get("cpu_raw_s") if cpu else b.get("timings_raw_s")) or {}
    if raw.get(stage):
        return min(raw[stage])
    t = (b.get("cpu_s") if cpu else b.get("timings_s")) or {}
    return t.get(stage)


def calibration(recs, cpu):
    xs = []
    for r in recs.values():
        b = r.get("build") or {}
        raw = b.get("calibration_cpu_raw_s" if cpu else "calibration_raw_s") or [b.get("calibration_s")]
        xs += [x for x in raw if x]
    return min(xs) if xs else None


def pass_matching(c):
    # The sweep reduces every matching of a group in one pass over the voxels; the plain
    # graph (SVDAG, ESVDAG, PSVO) and the SVO ride along the exact one.
    return c["matching"] if reads_matching(c) else "exact"


def stage_items(recs, cpu):
    """(stage figure) -> {item: seconds}: the items whose times add up to each figure."""
    figs = {}

    def put(fig, item, sec):
        if sec is not None and sec > 0:
            figs.setdefault(fig, {})[item] = sec

    for r in recs.values():
        c, b = r["config"], r.get("build") or {}
        group = (c["scene"], c["levels"])
        if not b.get("cached"):
            if not b.get("voxelization_from_cache"):
                put(("voxelize",), group, fastest(b, "voxelize", cpu))
            put(("reduce", pass_matching(c)), group, fastest(b, "reduce", cpu))
            put(("encode", c["structure"]), describe(r, trace=False), fastest(b, "encode", cpu))
        t = r.get("trace")
        if t:
            frames = (t.get("frame_cpu_seconds") if cpu else t.get("frame_seconds")) or [t.get("median_frame_seconds")]
            put(("trace", c["structure"], c["trace"]["backend"]), describe(r), min(frames))
    return figs


def stage_figures(base, new):
    """(figure) -> (baseline, now, items, timed): seconds summed over the items both runs
    have, over the run's calibration; timed: whether either run's sum reaches MIN_STAGE_S."""
    cpu = has_cpu(base) and has_cpu(new)
    cb, cn = calibration(base, cpu), calibration(new, cpu)
    if not cb or not cn:
        return {}, cpu
    ib, inew = stage_items(base, cpu), stage_items(new, cpu)
    out = {}
    for fig in ib:
        common = [k for k in ib[fig] if k in inew.get(fig, {})]
        if common:
            sb, sn = sum(ib[fig][k] for k in common), sum(inew[fig][k] for k in common)
            out[fig] = (sb / cb, sn / cn, len(common), max(sb, sn) >= MIN_STAGE_S)
    return out, cpu


def frame_time(r):
    return min(r["trace"].get("frame_seconds") or [r["trace"]["median_frame_seconds"]])


def trace_ratios(recs):
    """(structure, matching, backend) -> median over views of the median paired ratio of
    its frame time over SVDAG's (frame k of each in the same interleaved round)."""
    base = {}
    for r in recs.values():
        c, t = r["config"], r["config"].get("trace")
        if t and c["structure"] == "svdag" and c.get("leaf_size", 4) == 2:
            base[(c["scene"], c["levels"], t["backend"], t["camera"])] = r["trace"]
    groups = {}
    for r in recs.values():
        c, t = r["config"], r["config"].get("trace")
        if not t or c["structure"] == "svdag":
            continue
        b = base.get((c["scene"], c["levels"], t["backend"], t["camera"]))
        if not b:
            continue
        fa, fb = r["trace"].get("frame_seconds") or [], b.get("frame_seconds") or []
        if len(fa) == len(fb) and fa and all(fb):
            q = statistics.median(x / y for x, y in zip(fa, fb))
        elif b.get("median_frame_seconds"):
            q = r["trace"]["median_frame_seconds"] / b["median_frame_seconds"]
        else:
            continue
        groups.setdefault((c["structure"], c["matching"], t["backend"]), []).append(q)
    return {k: statistics.median(v) for k, v in groups.items()}


def fig_name(f):
    if f[0] == "voxelize":
        return "voxelize"
    if f[0] == "reduce":
        return f"reduce ({f[1]} matching pass)"
    if f[0] == "encode":
        return f"encode {f[1]}"
    return f"trace {f[1]} ({f[2]})"


def check(base, new, tol, out=print):
    """Prints the comparison; returns the list of failures."""
    failures, rows = [], []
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
        out("Exact figures that moved (update results/baseline/ci in the same commit if intended):")
        out("| run | figure | baseline | now |\n|---|---|---|---|")
        for r in rows:
            out("| " + " | ".join(r) + " |")
    figs, cpu = stage_figures(base, new)
    clock = "CPU time" if cpu else "wall time (a run without CPU times)"
    drift = machine_factor(nv / bv for bv, nv, _, timed in figs.values() if timed)
    out(f"\nSpeed per stage: {clock} summed over the stage's items (fastest repeat each) over the "
        f"fastest calibration of the same run. Machine factor (lower quartile of now/baseline over "
        f"the stages): {drift:.2f}; a stage more than {tol:.2f}x above it fails, and so does the run "
        f"if the factor is over {UNIFORM_TOLERANCE:.2f}; a stage under {MIN_STAGE_S * 1e3:g} ms in both "
        f"runs is too short to time:")
    out("| stage | items | baseline | now | now/baseline | over the machine factor | |\n"
        "|---|---:|---:|---:|---:|---:|---|")
    order = {"voxelize": 0, "reduce": 1, "encode": 2, "trace": 3}
    for f in sorted(figs, key=lambda f: (order[f[0]],) + f[1:]):
        bv, nv, k, timed = figs[f]
        rel = nv / bv
        bad = timed and rel / drift > tol
        verdict = "FAIL" if bad else "ok" if timed else "too short to time"
        out(f"| {fig_name(f)} | {k} | {bv:.4g} | {nv:.4g} | {rel:.2f} | {rel / drift:.2f} | {verdict} |")
        if bad:
            failures.append(f"{fig_name(f)} takes {rel:.2f}x the baseline's time relative to the calibration, "
                            f"{rel / drift:.2f}x the machine factor of the run's stages")
    if drift > UNIFORM_TOLERANCE:
        failures.append(f"every stage is slower: the machine factor (lower quartile of the stages' "
                        f"now/baseline ratios, relative to the calibration) is {drift:.2f}x, over "
                        f"{UNIFORM_TOLERANCE:.2f}x")
    if not figs:
        failures.append("no speed figure could be compared (no calibration or no timed stage in common)")
    bt, nt = trace_ratios(base), trace_ratios(new)
    shown = [k for k in sorted(bt) if k in nt]
    if shown:
        out("\nFor information: trace time over SVDAG's (2^3 leaves), median of the paired frame ratios of "
            "each view, median over views:")
        out("| structure | baseline | now |\n|---|---:|---:|")
        for k in shown:
            out(f"| {k[0]} ({k[1]}), {k[2]} | {bt[k]:.3f} | {nt[k]:.3f} |")
    return failures


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    tol = TOLERANCE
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
    failures = check(base, new, tol)
    if failures:
        print(f"\nci_check: {len(failures)} failure(s):")
        for f in failures[:50]:
            print("  - " + f)
        return 1
    print(f"\nci_check: {len(base)} baseline runs reproduced exactly; every stage within {tol:.2f}x of the "
          f"machine factor, itself within {UNIFORM_TOLERANCE:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
