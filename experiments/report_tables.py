#!/usr/bin/env python3
"""The paper-layout tables of the sweep report (experiments/report.py):

- Table 1: one row per scene and resolution: non-empty voxels, SVDAG -> SSVDAG seconds per
  matching mode, our full mesh -> structures time and the peak RSS;
- Table 2: rows scene x structure (SSVDAG, USSVDAG, ESVDAG, SVDAG, SVO), nodes (M) and MiB per
  resolution, bits/voxel at the largest; one table per matching mode and leaf accounting;
- the paper's cells beside ours, with ratios, for the paper's scenes (Crytek Sponza);
- the paper's headline averages (SSVDAG and USSVDAG memory over SVDAG's) beside ours.

Each table is Markdown (in report.md), CSV and LaTeX (booktabs); every column has one number
format (its decimals follow from the column's smallest value), and every table names the git
revisions and machines of the records it was made from.
"""
import csv
import io
import math
import os
import re
import statistics
from collections import OrderedDict, defaultdict

from report_records import LEAF_PAPER, MIB, PAPER_NAME, SYMMETRIC, md_table, num, pick, pos, ratio, res_label

PAPER_ORDER = ["ssvdag", "ussvdag", "esvdag", "svdag", "svo"]
ALL4 = {s: 4 for s in LEAF_PAPER}
LEAVES_TEXT = {"paper": "paper leaves: SVDAG/USSVDAG 2^3, ESVDAG/SSVDAG 4^3", "all4": "all 4^3 leaves"}


class Variant:
    """A matching mode and a leaf accounting: which record fills each Table 2 cell."""

    def __init__(self, matching, leaves, role):
        self.matching, self.leaves = matching, leaves
        self.leaf_of = LEAF_PAPER if leaves == "paper" else ALL4
        self.key = f"{matching}_{'paper_leaves' if leaves == 'paper' else 'all4_leaves'}"
        self.short = f"{matching}, {'paper leaves' if leaves == 'paper' else 'all 4^3 leaves'}"
        self.title = f"{role}: {matching} matching; {LEAVES_TEXT[leaves]}"

    def fits(self, r):
        if r.structure in SYMMETRIC and r.matching != self.matching:
            return False
        return r.structure not in LEAF_PAPER or r.leaf == self.leaf_of[r.structure]

    def select(self, runs):
        return pick([r for r in runs if self.fits(r)])

    def present(self, runs):
        """Whether the records have what only this variant shows: a USSVDAG of its matching and
        leaf size (where there are USSVDAG records), else an SSVDAG of its matching and an SVDAG
        of its leaf size."""
        us = [r for r in runs if r.structure == "ussvdag"]
        if us:
            return any(self.fits(r) for r in us)
        sym = [r for r in runs if r.structure in SYMMETRIC]
        m_ok = any(r.matching == self.matching for r in sym) or (not sym and self.matching == "exact")
        two = [r for r in runs if r.structure in ("svdag", "ussvdag")]
        l_ok = any(self.fits(r) for r in two) or (not two and self.leaves == "paper")
        return m_ok and l_ok


VARIANTS = [Variant("symvox", "paper", "main-match mode (the authors' builder)"),
            Variant("exact", "paper", "ours (minimal reflective DAG)"),
            Variant("exact", "all4", "ours, leaf-grouping ablation"),
            Variant("symvox", "all4", "main-match mode, leaf-grouping ablation")]


# ----------------------------------------------------------------------------- table type

class Col:
    """kind: text | num (decimals from the column's smallest non-zero value, `sig` significant
    digits there, at most `maxdec`) | int | fixed (`dec` decimals)."""

    def __init__(self, key, head, kind="num", group=None, sig=3, maxdec=3, dec=None, align=None):
        self.key, self.head, self.kind, self.group = key, head, kind, group
        self.sig, self.maxdec, self.dec = sig, maxdec, dec
        self.align = align or ("l" if kind == "text" else "r")

    def decimals(self, values):
        if self.kind == "int":
            return 0
        if self.kind == "fixed":
            return self.dec
        xs = [abs(v) for v in (num(x) for x in values) if v]
        if not xs:
            return 0
        return max(0, min(self.maxdec, self.sig - 1 - int(math.floor(math.log10(min(xs))))))


def machine_text(m):
    mem = pos(m.get("memory_bytes"))
    return (f"{m.get('hostname', '?')} ({m.get('cpu', '?')}, {m.get('hardware_threads', '?')} threads"
            + (f", {mem / 2**30:.1f} GiB" if mem else "") + ")")


def provenance(runs):
    revs = sorted({str(r.tool.get("git_revision")) for r in runs if r.tool.get("git_revision")})
    machines = sorted({machine_text(r.machine) for r in runs if r.machine})
    return ", ".join(revs) or "unknown", "; ".join(machines) or "unknown"


def tex_text(s):
    out = []
    for part in re.split(r"(\^\d+|->)", str(s)):
        if part == "->":
            out.append(r"$\rightarrow$")
        elif re.fullmatch(r"\^\d+", part):
            out.append(f"$^{{{part[1:]}}}$")
        else:
            part = part.replace("\\", r"\textbackslash{}")
            for c in "&%$#_{}":
                part = part.replace(c, "\\" + c)
            out.append(part.replace("~", r"\textasciitilde{}"))
    return "".join(out)


class Table:
    def __init__(self, name, title, cols, rows, notes=(), runs=(), caption=None):
        self.name, self.title, self.cols, self.rows = name, title, cols, rows
        self.notes = list(notes)
        self.caption = caption or title
        self.rev, self.machine = provenance(runs)
        self.dec = {c.key: c.decimals(r.get(c.key) for r in rows) for c in cols if c.kind != "text"}

    def cell(self, c, v):
        if c.kind == "text":
            return "-" if v is None else str(v)
        x = num(v)
        return "-" if x is None else f"{x:.{self.dec[c.key]}f}"

    def head(self, c):
        return f"{c.group} {c.head}" if c.group else c.head

    def md(self):
        body = [[self.cell(c, r.get(c.key)) for c in self.cols] for r in self.rows]
        return [f"### {self.title}", "", f"Records: revision {self.rev}; machine {self.machine}.", "",
                md_table([self.head(c) for c in self.cols], body, "".join(c.align for c in self.cols)), ""] + \
            [n + "\n" for n in self.notes]

    def csv_rows(self, extra=None):
        out = []
        for r in self.rows:
            rev, mach = provenance(r.get("_runs", []))
            row = OrderedDict(extra or {})
            for c in self.cols:
                row[c.key] = "" if self.cell(c, r.get(c.key)) == "-" else self.cell(c, r.get(c.key))
            row["git_revision"], row["machine"] = rev, mach
            out.append(row)
        return out

    def tex(self, label):
        cols = self.cols
        lines = [f"% {self.name}: generated by experiments/report.py; revision {self.rev}; machine {self.machine}",
                 r"\begin{table*}[t]", r"\centering", r"\small",
                 rf"\caption{{{tex_text(self.caption)} (revision {tex_text(self.rev)}; machine "
                 rf"{tex_text(self.machine)})}}", rf"\label{{{label}}}",
                 r"\begin{tabular}{" + "".join(c.align for c in cols) + "}", r"\toprule"]
        if any(c.group for c in cols):
            top, rules, i = [], [], 0
            while i < len(cols):
                j = i
                while j + 1 < len(cols) and cols[i].group and cols[j + 1].group == cols[i].group:
                    j += 1
                if cols[i].group:
                    top.append(rf"\multicolumn{{{j - i + 1}}}{{c}}{{{tex_text(cols[i].group)}}}")
                    rules.append(rf"\cmidrule(lr){{{i + 1}-{j + 1}}}")
                else:
                    top.append("")
                i = j + 1
            lines += [" & ".join(top) + r" \\", " ".join(rules)]
        lines.append(" & ".join(tex_text(c.head) for c in cols) + r" \\")
        lines.append(r"\midrule")
        for k, r in enumerate(self.rows):
            if r.get("_rule") and k:
                lines.append(r"\midrule")
            lines.append(" & ".join(tex_text(self.cell(c, r.get(c.key))) for c in cols) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}", ""]
        return "\n".join(lines)


def write_tables(outdir, name, tables, variant_keys=None):
    """name.csv (one header; a `variant` column where there are several tables) and name.tex
    (one booktabs table per element of tables). Returns the two file names."""
    rows, fields = [], OrderedDict()
    for i, t in enumerate(tables):
        extra = {"variant": variant_keys[i]} if variant_keys else None
        for r in t.csv_rows(extra):
            rows.append(r)
            for k in r:
                fields[k] = 1
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), restval="", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    tex = "\n".join(t.tex(f"tab:{name}" + (f"-{variant_keys[i]}" if variant_keys else ""))
                    for i, t in enumerate(tables))
    files = []
    for ext, text in (("csv", buf.getvalue()), ("tex", tex)):
        path = os.path.join(outdir, f"{name}.{ext}")
        with open(path + ".tmp", "w") as f:
            f.write(text)
        os.replace(path + ".tmp", path)
        files.append(f"{name}.{ext}")
    return files


def plain(rows):
    """Rows without the private fields, for summary.json."""
    return [OrderedDict((k, v) for k, v in r.items() if not k.startswith("_")) for r in rows]


# ----------------------------------------------------------------------------- Table 1

def _pass_key(r):
    t = r.timings
    return (t.get("read"), t.get("voxelize"), t.get("reduce"), r.vox_from_cache)


def _from_mesh(r):
    if r.vox_from_cache is not None:
        return not r.vox_from_cache
    return (r.timings.get("read") or 0) > 0


def _mesh_to_structures(runs):
    """Read + voxelize + reduce of each pass that made the default structures (the pass that
    voxelized the mesh always counted), plus one encode per structure. (seconds, count)."""
    chosen = [pick([r for r in runs if r.structure == s and r.timings]) for s in PAPER_ORDER]
    chosen = [r for r in chosen if r is not None]
    mesh = [r for r in runs if r.timings and _from_mesh(r)]
    if not chosen or not mesh:
        return None, len(chosen)
    passes = {_pass_key(r): r for r in chosen}
    if not any(_from_mesh(r) for r in passes.values()):
        passes[_pass_key(mesh[0])] = mesh[0]
    total = 0.0
    for r in passes.values():
        for ph in ("read", "voxelize", "reduce"):
            if r.timings.get(ph) is None:
                return None, len(chosen)
            total += r.timings[ph]
    for r in chosen:
        if r.timings.get("encode") is None:
            return None, len(chosen)
        total += r.timings["encode"]
    return total, len(chosen)


def table1(runs, paper, paper_scene):
    by = defaultdict(list)
    for r in runs:
        by[(r.scene, r.res)].append(r)
    ss = [r for r in runs if r.structure == "ssvdag"]
    modes = [m for m in ("symvox", "exact", "paper") if any(r.matching == m for r in ss)]
    modes += sorted({r.matching for r in ss} - set(modes))
    any_paper = any(paper_scene(s) for s, _ in by)
    rows, shared = [], defaultdict(lambda: [0, 0])
    prev = None
    for scene, res in sorted(by, key=lambda k: (k[0], k[1] or 0)):
        rs = by[(scene, res)]
        row = OrderedDict(scene=scene, resolution=res_label(res), resolution_voxels=res, _runs=rs,
                          _rule=scene != prev)
        prev = scene
        vox = next((r.voxels for r in rs if r.voxels), None)
        row["voxels_M"] = vox / 1e6 if vox else None
        ps = paper_scene(scene)
        pb = paper.build.get((ps, res)) if ps else None
        if any_paper:
            row["paper_voxels_M"] = num((pb or {}).get("nonempty_voxels_millions"))
            row["voxels_ratio"] = ratio(row["voxels_M"], row["paper_voxels_M"])
            row["paper_s"] = num((pb or {}).get("svdag_to_ssvdag_seconds"))
        for m in modes:
            r = pick([x for x in rs if x.structure == "ssvdag" and x.matching == m and x.timings])
            red, enc = (r.timings.get("reduce"), r.timings.get("encode")) if r else (None, None)
            t = red + enc if red is not None and enc is not None else None
            row[f"svdag_to_ssvdag_s_{m}"] = t
            row[f"reduce_s_{m}"], row[f"encode_s_{m}"] = red, enc
            if r is not None and t is not None:
                same = any(x.structure in ("svdag", "esvdag", "svo") and _pass_key(x) == _pass_key(r) for x in rs)
                row[f"reduction_shared_{m}"] = same
                shared[m][0] += same
                shared[m][1] += 1
            if any_paper:
                row[f"paper_ratio_{m}"] = ratio(t, row["paper_s"])
        row["mesh_to_structures_s"], row["structures"] = _mesh_to_structures(rs)
        peak = [r for r in rs if r.peak_rss]
        top = max(peak, key=lambda r: r.peak_rss) if peak else None
        row["peak_rss_MiB"] = top.peak_rss / MIB if top else None
        row["peak_rss_scope"] = (top.rec.get("build", {}).get("peak_rss_scope") or "process") if top else None
        rows.append(row)
    cols = [Col("scene", "scene", "text"), Col("resolution", "res", "text"),
            Col("voxels_M", "voxels (M)", sig=3, maxdec=4)]
    if any_paper:
        cols += [Col("paper_voxels_M", "voxels (M)", group="paper", maxdec=2),
                 Col("voxels_ratio", "voxels ours/paper", "fixed", dec=3)]
    for m in modes:
        cols.append(Col(f"svdag_to_ssvdag_s_{m}", f"SVDAG->SSVDAG s ({m})", maxdec=3))
    if any_paper:
        cols.append(Col("paper_s", "SVDAG->SSVDAG s", group="paper", maxdec=2))
        cols += [Col(f"paper_ratio_{m}", f"s ours/paper ({m})", "fixed", dec=2) for m in modes]
    cols += [Col("mesh_to_structures_s", "mesh->structures s", maxdec=2), Col("structures", "structures", "int"),
             Col("peak_rss_MiB", "peak RSS MiB", "int")]
    notes = ["SVDAG->SSVDAG s = `build.timings_s.reduce` + `build.timings_s.encode` of the SSVDAG record of "
             "that matching (refs ordering, pointer compaction on where recorded). `reduce` is the time spent "
             "in the bottom-up reducer while the voxels stream in (the voxelizer's own time excluded) plus its "
             "close: our reducer hash-conses each level straight from the voxel stream, so it also builds what "
             "the paper's figure starts from (the SVDAG levels); `encode` is the frequency ordering and pointer "
             "compaction into the SSVDAG arrays, in memory (writing the file is not included). The paper times node reduction plus pointer compaction from a "
             "built SVDAG, out of core, on " + (paper.machine or "its machine") + "."]
    for m in modes:
        n, tot = shared[m]
        if tot:
            how = ("shares its pass with the plain graph (SVDAG/ESVDAG) and the SVO counts, so its `reduce` "
                   "includes them" if n == tot else
                   "is a pass of its own (the symmetric graph only)" if n == 0 else
                   f"shares its pass with the plain graph in {n} of {tot} rows")
            notes.append(f"The `{m}` reduction {how}.")
    notes.append("mesh->structures s = read + voxelize + reduce of every pass that made the structures counted "
                 "in `structures` (one per format, default options; the pass that voxelized the mesh is always "
                 "counted) plus each one's encode; `-` where the voxels of every record came from an earlier "
                 "sweep's cache. Peak RSS: the largest `build.peak_rss_bytes` of the scene and resolution"
                 + ("; records without `build.peak_rss_scope` = \"group\" hold the process's peak so far "
                    "(getrusage), which includes earlier groups of the same sweep process: an upper bound"
                    if any(r.get("peak_rss_scope") == "process" for r in rows) else
                    " (the peak of that (scene, level) group's builds)") + ".")
    return Table("table1", "Table 1: build (one row per scene and resolution)", cols, rows, notes, runs,
                 caption="Build: non-empty voxels, SVDAG->SSVDAG time per matching, mesh->structures time and "
                         "peak RSS"), modes


# ----------------------------------------------------------------------------- Table 2

def index(runs):
    idx = defaultdict(list)
    for r in runs:
        if r.structure in PAPER_ORDER and r.bytes is not None:
            idx[(r.scene, r.res, r.structure)].append(r)
    return idx


def variants(runs):
    dag = [r for r in runs if r.structure in PAPER_ORDER and r.bytes is not None]
    vs = [v for v in VARIANTS if v.present(dag)]
    return vs or ([VARIANTS[1]] if dag else [])


def cells(v, idx):
    """(scene, res, structure) -> the run of variant v."""
    out = {}
    for k, rs in idx.items():
        r = v.select(rs)
        if r is not None:
            out[k] = r
    return out


def table2(v, idx):
    c = cells(v, idx)
    scenes = sorted({k[0] for k in c})
    ress = sorted({k[1] for k in c if k[1]})
    tops = {sc: max(k[1] for k in c if k[0] == sc and k[1]) for sc in scenes}
    same_top = len(set(tops.values())) == 1
    rows, used = [], []
    for sc in scenes:
        first = True
        for s in PAPER_ORDER:
            rs = [c.get((sc, res, s)) for res in ress]
            if not any(rs):
                continue
            row = OrderedDict(scene=sc, structure=PAPER_NAME[s], _rule=first, _runs=[r for r in rs if r])
            first = False
            for res, r in zip(ress, rs):
                row[f"nodes_M_{res_label(res)}"] = r.nodes / 1e6 if r and r.nodes is not None else None
                row[f"MiB_{res_label(res)}"] = r.mib if r else None
            rt = c.get((sc, tops[sc], s))
            row["bits_per_voxel"] = rt.bpv if rt else None
            row["bits_per_voxel_resolution"] = res_label(tops[sc])
            dev = {o for r in rs if r for o in ((r.ordering,) if r.ordering not in (None, "refs") else ())
                   + (("no compaction",) if r.compaction is False else ())}
            row["options"] = ", ".join(sorted(dev)) or None
            rows.append(row)
            used += row["_runs"]
    cols = [Col("scene", "scene", "text"), Col("structure", "structure", "text")]
    for res in ress:
        g = f"{res_label(res)}^3"
        cols += [Col(f"nodes_M_{res_label(res)}", "nodes (M)", group=g, maxdec=6),
                 Col(f"MiB_{res_label(res)}", "MiB", group=g, maxdec=6)]
    cols.append(Col("bits_per_voxel", "bits/voxel" + (f" @{res_label(ress[-1])}^3" if same_top else "")))
    if not same_top:
        cols.append(Col("bits_per_voxel_resolution", "bits/voxel at", "text"))
    if any(r["options"] for r in rows):
        cols.append(Col("options", "options", "text"))
    notes = ["Nodes: `structure.nodes` of the record (the construction graph down to the 2^3 grids, root "
             "counted, as the paper's Table 2 counts); MiB: node data bytes / 2^20; bits/voxel at the scene's "
             "largest resolution. Matching applies to USSVDAG and SSVDAG only; ordering `refs` and pointer "
             "compaction on unless the options column says otherwise."]
    return Table(f"table2_{v.key}", f"Table 2 ({v.title}): memory", cols, rows, notes, used,
                 caption=f"Memory, {v.short}: nodes (M) and MiB per resolution, bits/voxel"), c


# ----------------------------------------------------------------------------- the paper's cells

def paper_cells(vs, cell_sets, paper, paper_scene):
    """For every paper scene among ours: each Table 2 cell of the paper beside ours, with ratios."""
    tables = []
    for sc in sorted({k[0] for c in cell_sets for k in c}):
        ps = paper_scene(sc)
        if not ps:
            continue
        rows, used, missing = [], [], set()
        for v, c in zip(vs, cell_sets):
            first = True
            for s in PAPER_ORDER:
                for res in sorted({k[1] for k in c if k[0] == sc and k[2] == s and k[1]}):
                    r = c[(sc, res, s)]
                    pn, pm = paper.nodes_m(ps, s, res), paper.mib(ps, s, res)
                    pb = num((paper.mem.get((ps, s, res)) or {}).get("bits_per_voxel_64K"))
                    on = r.nodes / 1e6 if r.nodes is not None else None
                    rows.append(OrderedDict(variant=v.short, structure=PAPER_NAME[s], resolution=res_label(res),
                                            resolution_voxels=res, paper_nodes_M=pn, nodes_M=on,
                                            nodes_ratio=ratio(on, pn), paper_MiB=pm, MiB=r.mib,
                                            MiB_ratio=ratio(r.mib, pm), paper_bits_per_voxel=pb,
                                            bits_per_voxel=r.bpv,
                                            bits_per_voxel_ratio=ratio(r.bpv, pb), _rule=first, _runs=[r]))
                    first = False
                    used.append(r)
            missing |= {res for (p, st, res) in paper.mem if p == ps} - {k[1] for k in c if k[0] == sc}
        cols = [Col("variant", "ours", "text"), Col("structure", "structure", "text"), Col("resolution", "res", "text"),
                Col("paper_nodes_M", "paper", group="nodes (M)"), Col("nodes_M", "ours", group="nodes (M)"),
                Col("nodes_ratio", "ours/paper", "fixed", dec=3, group="nodes (M)"),
                Col("paper_MiB", "paper", group="MiB"), Col("MiB", "ours", group="MiB"),
                Col("MiB_ratio", "ours/paper", "fixed", dec=3, group="MiB"),
                Col("paper_bits_per_voxel", "paper", group="bits/voxel"), Col("bits_per_voxel", "ours", group="bits/voxel"),
                Col("bits_per_voxel_ratio", "ours/paper", "fixed", dec=3, group="bits/voxel")]
        notes = [f"`{sc}` = the paper's {ps}. The paper prints nodes to 0.1 M and MiB to 0.1 (SVO 0.01), so "
                 "ratios of small cells are coarse; its bits/voxel are given at 64K^3 only. Paper's Table 1 cells "
                 "(voxels, seconds) are in Table 1 above."]
        if missing:
            notes.append("Paper resolutions with no record of ours: " +
                         ", ".join(f"{res_label(x)}^3" for x in sorted(missing)) + ".")
        tables.append(Table(f"paper_cells_{sc}", f"{ps}: the paper's Table 2 beside ours (`{sc}`)", cols, rows, notes,
                            used, caption=f"{ps}: the paper's Table 2 cells beside ours, per matching and leaf "
                                          f"accounting, with ratios"))
    return tables


def paper_resolution(h):
    """The paper headline's resolution in voxels per axis ("64K" -> 65536), or None."""
    r = str(h.get("resolution", "64K"))
    try:
        return int(r[:-1]) * 1024 if r.upper().endswith("K") else int(r)
    except ValueError:
        return None


def headline(vs, cell_sets, paper):
    h = paper.headline or {}
    rows, used = [], []
    for v, c in zip(vs, cell_sets):
        q = defaultdict(dict)   # res -> scene -> (ss, us)
        for (sc, res, s), r in c.items():
            base = c.get((sc, res, "svdag"))
            if s in ("ssvdag", "ussvdag") and base is not None and base.bytes:
                q[res].setdefault(sc, {})[s] = (ratio(r.bytes, base.bytes), r, base)
        if not q:
            continue
        scenes = {sc for d in q.values() for sc in d}
        top = max(q)
        common = [res for res in q if set(q[res]) == scenes]
        # The largest resolution, the paper's (its headline's, 64K^3), and the largest
        # every scene reaches, each once.
        pick_res = []
        for res in [top, paper_resolution(h)] + ([max(common)] if common else []):
            if res in q and res not in pick_res:
                pick_res.append(res)
        for res in pick_res:
            row = OrderedDict(variant=v.short, resolution=res_label(res), resolution_voxels=res,
                              scenes=len(q[res]), scene_names=sorted(q[res]), _runs=[])
            for s, key in (("ssvdag", "ssvdag_over_svdag"), ("ussvdag", "ussvdag_over_svdag")):
                xs = [d[s][0] for d in q[res].values() if s in d]
                row[f"{s}_pct"] = 100 * statistics.mean(xs) if xs else None
                row[f"{s}_scenes"] = len(xs)
                row[f"paper_{s}_pct"] = 100 * num(h.get(key)) if num(h.get(key)) is not None else None
                for d in q[res].values():
                    if s in d:
                        row["_runs"] += [d[s][1], d[s][2]]
            row["_rule"] = True
            rows.append(row)
            used += row["_runs"]
    if not rows:
        return None
    pres = h.get("resolution", "64K")
    cols = [Col("variant", "ours", "text"), Col("resolution", "res", "text"), Col("scenes", "scenes", "int"),
            Col("ssvdag_pct", "ours", "fixed", dec=1, group="SSVDAG % of SVDAG"),
            Col("paper_ssvdag_pct", f"paper @{pres}^3", "fixed", dec=1, group="SSVDAG % of SVDAG"),
            Col("ussvdag_pct", "ours", "fixed", dec=1, group="USSVDAG % of SVDAG"),
            Col("paper_ussvdag_pct", f"paper @{pres}^3", "fixed", dec=1, group="USSVDAG % of SVDAG")]
    notes = ["Ours: the mean over our scenes of (structure bytes / SVDAG bytes), both of the same matching and leaf "
             "accounting, at the largest resolution present, at the paper's, and at the largest one every "
             "scene reaches, each where present. The paper's: its stated averages over its six scenes at "
             f"{pres}^3 ({h.get('source', 'paper text')})."]
    return Table("headline", "Headline: memory relative to SVDAG, averaged over the scenes", cols, rows, notes, used,
                 caption="SSVDAG and USSVDAG memory as a percentage of SVDAG's, averaged over the scenes")
