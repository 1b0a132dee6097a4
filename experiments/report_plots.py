#!/usr/bin/env python3
"""The memory and build-time plots of the sweep report (experiments/report.py)."""
import statistics
from collections import defaultdict

from report_records import MIB, PAPER_NAME, num, res_label, slug


def memory(rep, scene, ress, structs, sr, refs, ref_rows, vox):
    plt = rep.pyplot()
    if plt is None:
        return
    series = []
    for s in structs:
        pts = [(res, sr[(scene, res, s)]) for res in ress if (scene, res, s) in sr]
        series.append((PAPER_NAME.get(s, s.upper()), "-",
                       [(res, r.mib, r.bpv) for res, r in pts if r.mib and r.mib > 0]))
    for key, name in ref_rows:
        pts = []
        for res in ress:
            v = refs.get((scene, res))
            bpv = num(v[0].get(key)) if v else None
            voxels = (v[1] if v and v[1] else vox[res]) if v else None
            if bpv and voxels:
                pts.append((res, bpv * voxels / 8 / MIB, bpv))
        if pts:
            series.append((name, "--", pts))
    series = [s for s in series if s[2]]
    if not series:
        return
    for what, ylog, fname, ylabel in (("MiB", True, "mib", "MiB"), ("bits/voxel", False, "bpv", "bits/voxel")):
        fig, ax = plt.subplots(figsize=(6, 4))
        for name, ls, pts in series:
            ax.plot([p[0] for p in pts], [p[1] if fname == "mib" else p[2] for p in pts], ls, marker="o",
                    label=name)
        ax.set_xscale("log", base=2)
        if ylog:
            ax.set_yscale("log")
        ax.set_xticks(ress)
        ax.set_xticklabels([res_label(r) for r in ress])
        ax.xaxis.set_minor_locator(plt.NullLocator())
        if len(ress) == 1:
            ax.set_xlim(ress[0] / 1.5, ress[0] * 1.5)
        ax.set_xlabel("resolution (voxels per axis)")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{scene}: {what} vs resolution")
        rep.style(ax, False, ylog)
        rep.save(fig, f"{fname}_vs_resolution_{slug(scene)}.png", f"{scene}: {what} vs resolution")


def build(rep, rows):
    plt = rep.pyplot()
    if plt is None:
        return
    pts = [r for r in rows if r["voxels"] and r["timings_s"].get("total")]
    if not pts:
        rep.note_missing("voxels with build times (no build-time plot)")
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    groups = defaultdict(lambda: defaultdict(list))
    for r in pts:
        groups[r["scene"]][r["resolution"]].append(r)
    for scene in sorted(groups):
        line_pts, extra = [], []
        for res in sorted(groups[scene], key=lambda x: x or 0):
            rs = groups[scene][res]
            line_pts.append((statistics.median(r["voxels"] for r in rs),
                             statistics.median(r["timings_s"]["total"] for r in rs)))
            if len(rs) > 1:
                extra += [(r["voxels"], r["timings_s"]["total"]) for r in rs]
        line, = ax.plot([p[0] for p in line_pts], [p[1] for p in line_pts], "-o", label=scene)
        if extra:
            ax.plot([p[0] for p in extra], [p[1] for p in extra], "x", color=line.get_color(), alpha=0.7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("non-empty voxels")
    ax.set_ylabel("build time, total (s)")
    ax.set_title("build time vs voxels (line: median of the builds; x: each build)")
    rep.style(ax, True, True)
    rep.save(fig, "build_time_vs_voxels.png", "build time vs voxels")
