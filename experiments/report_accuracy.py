#!/usr/bin/env python3
"""The accuracy section of the sweep report (experiments/report.py): hit agreement and
depth error against Embree on the same rays, both trace times, and one plot panel per scene."""
import statistics
from collections import OrderedDict

from report_records import DAGS, N, PAPER_NAME, ffix, fint, get, md_table, ms, num, pos, ratio, res_label, sort_struct, tick

# A panel holds at most this many series, so its colours stay distinct and readable.
MAX_SERIES = 6


def acc_stat(a, unit, stat):
    v = num(get(a, f"depth_error_{unit}", stat))
    if v is None:
        v = num(a.get(f"depth_error_{unit}_{stat}"))
    if v is None:
        v = num(a.get(f"depth_error_{stat}_{unit}"))
    return v


def acc_time(r):
    a = r.accuracy
    for k in ("voxel_seconds", "trace_seconds", "trace_time_s", "voxel_trace_seconds"):
        if pos(a.get(k)):
            return pos(a.get(k))
    return r.frame_seconds() if r.trace else None


def accuracy(rep):
    """The accuracy section of report `rep` (report.py's Report)."""
    rep.add("## Accuracy against time", "")
    acc = [r for r in rep.runs if r.accuracy]
    if not acc:
        rep.add("No record carries an `accuracy` object.", "")
        rep.note_missing("accuracy (no accuracy table, no depth-error plot)")
        rep.summary["accuracy"] = []
        return
    rows, out = [], []
    for r in sorted(acc, key=lambda r: (r.scene, r.res or 0, sort_struct(r.structure), r.camera() or "")):
        a = r.accuracy
        agree = num(a.get("agreement"))
        if agree is None:
            agree = num(a.get("hit_agreement"))
        row = OrderedDict(scene=r.scene, resolution=r.res, structure=r.structure, options=r.label(),
                          camera=r.camera(), pixels=num(a.get("pixels")), agreement=agree)
        for unit in ("voxels", "diagonal"):
            for stat in ("mean", "p99", "max"):
                row[f"depth_error_{unit}_{stat}"] = acc_stat(a, unit, stat)
        row["trace_seconds"] = acc_time(r)
        row["mesh_seconds"] = pos(a.get("mesh_seconds"))
        row["voxel_over_mesh_time"] = num(a.get("voxel_over_mesh_time")) or ratio(row["trace_seconds"],
                                                                                 row["mesh_seconds"])
        out.append(row)
        rows.append([r.scene, res_label(r.res), r.label(), r.camera() or "-", fint(row["pixels"]),
                     ffix(agree, 4)] +
                    [N(row[f"depth_error_voxels_{s}"]) for s in ("mean", "p99", "max")] +
                    [N(row[f"depth_error_diagonal_{s}"]) for s in ("mean", "p99", "max")] +
                    [N(ms(row["trace_seconds"])), N(ms(row["mesh_seconds"])), ffix(row["voxel_over_mesh_time"], 2)])
    rep.add(md_table(["scene", "res", "structure", "camera", "pixels", "hit agreement", "err mean vox",
                      "err p99 vox", "err max vox", "err mean diag", "err p99 diag", "err max diag",
                      "voxel trace ms", "mesh trace ms", "voxel/mesh time"], rows, "llll" + "r" * 11), "")
    rep.prov(acc)
    rep.add("Depth error: abs(t_voxel - t_mesh) along the ray against the exact mesh, in voxels and in units "
            "of the mesh bounding-box diagonal; hit agreement: share of pixels where both hit or both miss. "
            "Why the error in voxels can grow with the level: `raytrace/README.md`.", "")
    if not any(row["trace_seconds"] for row in out):
        rep.note_missing("accuracy trace time (no accuracy plot)")
    rep.summary["accuracy"] = out
    plot_accuracy(rep, out)


def _median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def plot_accuracy(rep, rows):
    """One column per scene: depth error against the level (top; mean solid, p99 dashed, one
    colour per camera) and trace time per structure against the level with Embree's on the
    same rays as a black line (bottom). Records of the same scene, level and structure (other
    options or cameras) are folded into their median."""
    plt = rep.pyplot()
    if plt is None:
        return
    from matplotlib import ticker
    unit = "diagonal" if any(pos(r["depth_error_diagonal_mean"]) for r in rows) else "voxels"
    scenes = sorted({r["scene"] for r in rows if r["resolution"]})
    if not scenes:
        return
    fig, axes = plt.subplots(2, len(scenes), figsize=(4.2 * len(scenes), 6.4), squeeze=False)
    dropped = []
    for col, scene in enumerate(scenes):
        rs = [r for r in rows if r["scene"] == scene and r["resolution"]]
        ress = sorted({r["resolution"] for r in rs})
        top, bottom = axes[0][col], axes[1][col]
        cameras = sorted({r["camera"] or "-" for r in rs})
        keep = cameras[:MAX_SERIES // 2]
        dropped += [f"{scene} camera {c}" for c in cameras[len(keep):]]
        for cam in keep:
            pts = []
            for res in ress:
                sel = [r for r in rs if (r["camera"] or "-") == cam and r["resolution"] == res]
                pts.append((res, _median(pos(r[f"depth_error_{unit}_mean"]) for r in sel),
                            _median(pos(r[f"depth_error_{unit}_p99"]) for r in sel)))
            mean = [(x, m) for x, m, _ in pts if m]
            p99 = [(x, p) for x, _, p in pts if p]
            if not mean:
                continue
            line, = top.plot([p[0] for p in mean], [p[1] for p in mean], "-o", label=f"{cam} mean")
            if p99:
                top.plot([p[0] for p in p99], [p[1] for p in p99], "--", color=line.get_color(), alpha=0.7,
                         label=f"{cam} p99")
        top.set_title(scene, fontsize=9)
        top.set_ylabel(f"depth error ({'scene diagonals' if unit == 'diagonal' else 'voxels'})")
        # The merged structures first: a panel short of room drops the trace baselines (psvo).
        structs = sorted({r["structure"] for r in rs if pos(r["trace_seconds"])},
                         key=lambda s: (s not in DAGS, sort_struct(s)))
        keep_s = structs[:MAX_SERIES - 1]
        dropped += [f"{scene} {s}" for s in structs[len(keep_s):]]
        for s in keep_s:
            pts = [(res, _median(pos(r["trace_seconds"]) for r in rs if r["structure"] == s and r["resolution"] == res))
                   for res in ress]
            pts = [p for p in pts if p[1]]
            bottom.plot([p[0] for p in pts], [p[1] for p in pts], "-o", label=PAPER_NAME.get(s, s.upper()))
        mesh = [(res, _median(pos(r["mesh_seconds"]) for r in rs if r["resolution"] == res)) for res in ress]
        mesh = [p for p in mesh if p[1]]
        if mesh:
            bottom.plot([p[0] for p in mesh], [p[1] for p in mesh], "-", color="black", linewidth=2,
                        label="Embree (mesh)")
        bottom.set_xlabel("resolution")
        bottom.set_ylabel("trace time per frame (s)")
        for ax in (top, bottom):
            ax.set_xscale("log", base=2)
            ax.set_xticks(ress)
            ax.set_xticklabels([res_label(x) for x in ress], fontsize=7)
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: tick(v)))
            ax.yaxis.set_minor_formatter(ticker.NullFormatter())
            ax.grid(True, which="both", alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6)
    fig.suptitle("accuracy and trace time against resolution (same rays for voxels and mesh)", fontsize=10)
    fig.tight_layout()
    if dropped:
        rep.warnings.append(f"accuracy plot: more than {MAX_SERIES} series a panel; left out: " + ", ".join(dropped))
    rep.save(fig, "accuracy_by_scene.png", "accuracy and trace time by scene")
