#!/usr/bin/env python3
"""Report of one or more sweep directories: Markdown tables in the layout of the SSVDAG
paper's Tables 1 and 2, an ablation table, trace and accuracy tables, PNG plots, and a
machine-readable summary.

    experiments/report.py DIR [DIR2 ...] [--out OUTDIR] [--bench FILE | --no-bench]
                          [--paper-tables FILE]

Reads DIR/records/*.json (experiments/RECORD_FORMAT.md, schema_version 1) of every DIR,
merges them by run_id (a later DIR on the command line wins; within a DIR, files in name
order), and writes OUTDIR/report.md, OUTDIR/summary.json and OUTDIR/*.png (default OUTDIR:
the first DIR). Records of an unknown schema_version or kind are skipped with a warning;
unknown fields are ignored; missing fields leave cells empty ("-") and are listed at the end
of the report. The paper's figures come from experiments/paper_tables.json (generated once
by experiments/paper_tables_from_csv.py). Needs python3 and, for the plots, matplotlib
(Debian: python3-matplotlib); without matplotlib the report is written without plots.
"""
import argparse
import json
import math
import os
import re
import statistics
import sys
from collections import OrderedDict, defaultdict

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DEFAULT_BENCH = os.path.join(ROOT, "results", "bench", "ssvdag_bench.json")
DEFAULT_PAPER = os.path.join(HERE, "paper_tables.json")

SCHEMA_VERSIONS = {1}
STRUCTS = ["svo", "psvo", "svdag", "esvdag", "ussvdag", "ssvdag"]
DAGS = ["svdag", "esvdag", "ussvdag", "ssvdag"]
COMPACT = {"esvdag", "ssvdag"}      # frequency-ordered compact layout: ordering, pointer compaction apply
SYMMETRIC = {"ussvdag", "ssvdag"}   # reflections merged: matching applies
PAPER_NAME = {"svo": "SVO", "svdag": "SVDAG", "esvdag": "ESVDAG", "ussvdag": "USSVDAG", "ssvdag": "SSVDAG"}
PHASES = ["read", "voxelize", "reduce", "encode", "write"]
MIB = float(1 << 20)

# Our scene names (normalised: lower case, letters and digits only, a "stanford" prefix
# dropped) that are the paper's scenes. Only explicit names count: "sponza" alone is not
# enough, since the shipped sponza-dabrovic is the 2002 Dabrovic Sponza, not Crytek Sponza.
PAPER_ALIASES = {
    "powerplant": "Powerplant", "boeing777": "Boeing 777", "boeing": "Boeing 777",
    "lucy": "Lucy", "david": "David 1mm", "david1mm": "David 1mm",
    "sanmiguel": "San Miguel", "cryteksponza": "Crytek Sponza", "sponzacrytek": "Crytek Sponza",
}
NOT_PAPER = {
    "sponzadabrovic": "the 2002 Dabrovic Sponza, not the paper's Crytek Sponza",
    "sponza": "a Sponza of unknown origin; not assumed to be the paper's Crytek Sponza",
}


# ----------------------------------------------------------------------------- helpers

def get(d, *path, default=None):
    for p in path:
        if isinstance(d, dict) and p in d:
            d = d[p]
        else:
            return default
    return default if d is None else d


def num(x):
    """x as a finite float, else None (bools, strings, NaN are not numbers here)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def pos(x):
    x = num(x)
    return x if x is not None and x > 0 else None


def ratio(a, b):
    a, b = num(a), num(b)
    return a / b if a is not None and b else None


def res_label(n):
    if n is None:
        return "-"
    n = int(n)
    return f"{n // 1024}K" if n >= 1024 and n % 1024 == 0 else str(n)


def fsig(x, sig=3):
    """x with about `sig` significant digits, no exponent."""
    x = num(x)
    if x is None:
        return "-"
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.{max(0, sig - 1)}e}"
    digits = max(0, sig - 1 - int(math.floor(math.log10(abs(x)))))
    return f"{x:,.{digits}f}"


def fint(x):
    x = num(x)
    return "-" if x is None else f"{int(round(x)):,}"


def ffix(x, d=3):
    x = num(x)
    return "-" if x is None else f"{x:.{d}f}"


def fms(seconds):
    s = num(seconds)
    return "-" if s is None else fsig(s * 1e3, 3)


def fmega(x):
    x = num(x)
    return "-" if x is None else fsig(x / 1e6, 3)


def tick(v):
    """A log-axis tick label: 0.002, 5, 20k, 3M, 1G."""
    for div, unit in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(v) >= div:
            return f"{v / div:g}{unit}"
    return f"{v:g}"


def slug(s):
    return re.sub(r"[^A-Za-z0-9]+", "_", s).strip("_") or "scene"


def md_table(headers, rows, align=None):
    align = align or ("l" + "r" * (len(headers) - 1))
    out = ["| " + " | ".join(headers) + " |",
           "|" + "|".join("---" if a == "l" else "---:" for a in align) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def norm_name(s):
    s = re.sub(r"[^a-z0-9]", "", s.lower())
    return s[len("stanford"):] if s.startswith("stanford") and len(s) > len("stanford") else s


def mesh_stem(spec):
    base = spec.replace("\\", "/").rstrip("/").split("/")[-1]
    for ext in (".gz", ".zip"):
        if base.lower().endswith(ext):
            base = base[: -len(ext)]
    return os.path.splitext(base)[0]


def short_scene(spec):
    if spec.startswith("proc:"):
        return spec
    parts = [p for p in spec.replace("\\", "/").split("/") if p]
    return parts[-2] if len(parts) >= 2 else mesh_stem(spec)


# ----------------------------------------------------------------------------- records

class Run:
    """One sweep record, read defensively: every accessor returns None when absent."""

    def __init__(self, rec, path):
        self.rec = rec
        self.path = path
        cfg = rec.get("config") if isinstance(rec.get("config"), dict) else {}
        self.cfg = cfg
        st = rec.get("structure") if isinstance(rec.get("structure"), dict) else {}
        self.st = st
        self.run_id = str(rec.get("run_id") or os.path.splitext(os.path.basename(path))[0])
        self.sweep = rec.get("sweep") if isinstance(rec.get("sweep"), str) else None
        self.spec = str(cfg.get("scene") or get(rec, "input", "spec") or "?")
        self.scene = short_scene(self.spec)   # replaced by a unique display name after loading
        self.levels = num(cfg.get("levels"))
        r = num(cfg.get("resolution"))
        if r is None and self.levels is not None:
            r = float(2 ** int(self.levels))
        self.res = int(r) if r else None
        s = cfg.get("structure")
        self.structure = s.lower() if isinstance(s, str) else None
        self.voxels = pos(rec.get("voxels"))
        self.nodes = num(st.get("nodes"))
        self.bytes = num(st.get("bytes"))
        mib = num(st.get("mib"))
        self.mib = mib if mib is not None else (self.bytes / MIB if self.bytes is not None else None)
        bpv = num(st.get("bits_per_voxel"))
        if bpv is None and self.bytes is not None and self.voxels:
            bpv = 8.0 * self.bytes / self.voxels
        self.bpv = bpv
        # Options that apply to this structure (the others are reported as None).
        m = cfg.get("matching") if cfg.get("matching") is not None else st.get("matching")
        self.matching = (m if isinstance(m, str) else "exact") if self.structure in SYMMETRIC else "identity"
        if self.structure in COMPACT:
            o = cfg.get("ordering") if cfg.get("ordering") is not None else st.get("ordering")
            self.ordering = o if isinstance(o, str) else "refs"
            pc = cfg.get("pointer_compaction")
            if not isinstance(pc, bool):
                pc = st.get("pointer_compaction")
            self.compaction = pc if isinstance(pc, bool) else True
        else:
            self.ordering = None
            self.compaction = None
        b = rec.get("build") if isinstance(rec.get("build"), dict) else {}
        t = b.get("timings_s") if isinstance(b.get("timings_s"), dict) else {}
        self.timings = {k: num(v) for k, v in t.items() if num(v) is not None}
        self.total = self.timings.get("total")
        self.peak_rss = pos(b.get("peak_rss_bytes"))
        self.threads = num(b.get("threads"))
        self.calibration = pos(b.get("calibration_s"))
        self.cached = b.get("cached") is True
        v = b.get("voxelization_from_cache")
        self.vox_from_cache = v if isinstance(v, bool) else None
        v = b.get("verified_lossless")
        self.verified = v if isinstance(v, bool) else None
        tc = cfg.get("trace") if isinstance(cfg.get("trace"), dict) else None
        tr = rec.get("trace") if isinstance(rec.get("trace"), dict) else None
        self.trace_cfg = tc
        self.trace = tr
        self.reference = rec.get("reference_storage") if isinstance(rec.get("reference_storage"), dict) else None
        self.accuracy = rec.get("accuracy") if isinstance(rec.get("accuracy"), dict) else None
        self.machine = rec.get("machine") if isinstance(rec.get("machine"), dict) else {}
        self.tool = rec.get("tool") if isinstance(rec.get("tool"), dict) else {}

    # How far the options are from the defaults (exact matching, refs ordering, compaction on).
    def deviation(self):
        d = 0
        if self.structure in SYMMETRIC and self.matching != "exact":
            d += 1
        if self.structure in COMPACT:
            d += (self.ordering != "refs") + (self.compaction is False)
        return d

    def options_key(self):
        return (self.matching, self.ordering, self.compaction)

    def label(self):
        s = self.structure or "?"
        extra = []
        if self.structure in SYMMETRIC and self.matching != "exact":
            extra.append(self.matching)
        if self.structure in COMPACT:
            if self.ordering != "refs":
                extra.append(self.ordering)
            if self.compaction is False:
                extra.append("no compaction")
        return s + (f" ({', '.join(extra)})" if extra else "")

    def camera(self):
        return get(self.trace_cfg or {}, "camera") or get(self.accuracy or {}, "camera")

    def backend(self):
        return get(self.trace or {}, "backend") or get(self.trace_cfg or {}, "backend")

    def image(self):
        w = get(self.trace_cfg or {}, "width") or get(self.trace or {}, "width")
        h = get(self.trace_cfg or {}, "height") or get(self.trace or {}, "height")
        return f"{int(w)}x{int(h)}" if num(w) and num(h) else None

    def shadows(self):
        s = get(self.trace_cfg or {}, "shadows")
        return s if isinstance(s, bool) else None

    def frame_seconds(self):
        t = pos(get(self.trace or {}, "median_frame_seconds"))
        if t is None:
            fps = pos(get(self.trace or {}, "fps"))
            t = 1.0 / fps if fps else None
        return t

    def fps(self):
        f = pos(get(self.trace or {}, "fps"))
        if f is None:
            t = pos(get(self.trace or {}, "median_frame_seconds"))
            f = 1.0 / t if t else None
        return f


def load(dirs, warn):
    """Records of all dirs merged by run_id; returns (runs, stats)."""
    merged = OrderedDict()
    stats = {"files": 0, "skipped": 0, "replaced": 0}
    for d in dirs:
        rd = os.path.join(d, "records")
        if not os.path.isdir(rd):
            if os.path.basename(os.path.normpath(d)) == "records" and os.path.isdir(d):
                rd = d
            else:
                warn(f"{d}: no records/ folder")
                continue
        for name in sorted(os.listdir(rd)):
            if not name.endswith(".json"):
                continue
            path = os.path.join(rd, name)
            stats["files"] += 1
            try:
                with open(path) as f:
                    rec = json.load(f)
            except (OSError, ValueError) as e:
                warn(f"{path}: unreadable ({e.__class__.__name__}: {e}), skipped")
                stats["skipped"] += 1
                continue
            if not isinstance(rec, dict):
                warn(f"{path}: not a JSON object, skipped")
                stats["skipped"] += 1
                continue
            sv = rec.get("schema_version")
            if isinstance(sv, bool) or sv not in SCHEMA_VERSIONS:
                warn(f"{path}: unknown schema_version {sv!r}, skipped")
                stats["skipped"] += 1
                continue
            kind = rec.get("kind")
            if kind is not None and kind != "sweep_run":
                warn(f"{path}: kind {kind!r} is not a sweep_run, skipped")
                stats["skipped"] += 1
                continue
            run = Run(rec, path)
            if run.run_id in merged:
                stats["replaced"] += 1
                del merged[run.run_id]
            merged[run.run_id] = run
    runs = list(merged.values())
    # Unique display names: the mesh's folder, or the full spec where two specs share one.
    by_name = defaultdict(set)
    for r in runs:
        by_name[r.scene].add(r.spec)
    for r in runs:
        if len(by_name[r.scene]) > 1:
            r.scene = r.spec
    return runs, stats


def sort_struct(s):
    return STRUCTS.index(s) if s in STRUCTS else len(STRUCTS)


def pick(runs):
    """The run with the most default options (the latest on a tie)."""
    best = None
    for r in runs:
        if best is None or r.deviation() <= best.deviation():
            best = r
    return best


def median_or_none(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


# ----------------------------------------------------------------------------- paper

class Paper:
    def __init__(self, path, warn):
        self.ok = False
        self.t1, self.t2, self.fps = [], [], []
        self.machine = ""
        try:
            with open(path) as f:
                d = json.load(f)
            self.t1 = d.get("table1_build", [])
            self.t2 = d.get("table2_memory", [])
            self.fps = d.get("render_fps", [])
            self.machine = d.get("machine", "")
            self.ok = True
        except (OSError, ValueError) as e:
            warn(f"{path}: paper tables unreadable ({e}); no paper figures in the report")
        self.scenes = list(OrderedDict((r.get("scene"), 1) for r in self.t2 + self.t1 if r.get("scene")))
        self.mem = {}
        for r in self.t2:
            k = (r.get("scene"), str(r.get("structure", "")).lower(), r.get("resolution_voxels"))
            self.mem[k] = r
        self.build = {(r.get("scene"), r.get("resolution_voxels")): r for r in self.t1}

    def match(self, spec, name):
        """The paper scene that our scene is, or None."""
        for cand in (name, short_scene(spec), mesh_stem(spec)):
            n = norm_name(cand)
            if n in NOT_PAPER:
                return None
            if n in PAPER_ALIASES and PAPER_ALIASES[n] in self.scenes:
                return PAPER_ALIASES[n]
        return None

    def mib(self, scene, struct, res):
        return num(get(self.mem.get((scene, struct, res), {}), "memory_MiB"))

    def nodes_m(self, scene, struct, res):
        return num(get(self.mem.get((scene, struct, res), {}), "nodes_millions"))

    def resolutions(self):
        return sorted({r.get("resolution_voxels") for r in self.t2 if num(r.get("resolution_voxels"))})


# ----------------------------------------------------------------------------- report

class Report:
    def __init__(self, runs, stats, paper, outdir, dirs, warnings):
        self.runs = runs
        self.stats = stats
        self.paper = paper
        self.outdir = outdir
        self.dirs = dirs
        self.warnings = warnings
        self.md = []
        self.summary = OrderedDict()
        self.missing = []
        self.plots = []
        self.plt = None
        self.plot_error = None

    def add(self, *lines):
        self.md.extend(lines)

    def note_missing(self, what):
        if what not in self.missing:
            self.missing.append(what)

    def scenes(self):
        return sorted({r.scene for r in self.runs})

    def scene_res(self, runs=None):
        return sorted({(r.scene, r.res) for r in (runs if runs is not None else self.runs)},
                      key=lambda k: (k[0], k[1] or 0))

    def spec_of(self, scene):
        return next(r.spec for r in self.runs if r.scene == scene)

    def paper_scene(self, scene):
        return self.paper.match(self.spec_of(scene), scene)

    # ------------------------------------------------------------------ header
    def header(self):
        runs = self.runs
        sweeps = sorted({r.sweep for r in runs if r.sweep})
        revs = sorted({str(r.tool.get("git_revision")) for r in runs if r.tool.get("git_revision")})
        tools = sorted({f"{r.tool.get('name', '?')} {r.tool.get('version', '?')}" for r in runs if r.tool})
        machines = OrderedDict()
        for r in runs:
            m = r.machine
            if not m:
                continue
            mem = pos(m.get("memory_bytes"))
            desc = (f"{m.get('hostname', '?')}: {m.get('cpu', '?')}, {fint(m.get('hardware_threads'))} threads, "
                    f"{fsig(mem / 2**30, 3) + ' GiB' if mem else '? GiB'}, {m.get('os', '?')}")
            machines[desc] = machines.get(desc, 0) + 1
        gpus, cpus = OrderedDict(), OrderedDict()
        for r in runs:
            if r.trace and r.trace.get("device"):
                g = str(r.trace.get("device"))
                if r.trace.get("driver"):
                    g += f", driver {r.trace.get('driver')}"
                if "llvmpipe" in g.lower() or "softpipe" in g.lower():
                    g += " (software rasteriser, not a GPU)"
                into = cpus if str(r.backend() or "").lower() == "cpu" else gpus
                into[g] = into.get(g, 0) + 1
        self.add("# ssvdag sweep report", "",
                 f"Generated by `experiments/report.py` from {', '.join(f'`{d}`' for d in self.dirs)}.", "")
        rows = [
            ["sweeps", ", ".join(sweeps) or "-"],
            ["git revisions", ", ".join(revs) or "-"],
            ["tool", ", ".join(tools) or "-"],
            ["machines", "<br>".join(f"{k} ({v} records)" for k, v in machines.items()) or "-"],
            ["GPUs seen", "<br>".join(f"{k} ({v} records)" for k, v in gpus.items()) or "none"],
            ["CPU trace devices", "<br>".join(f"{k} ({v} records)" for k, v in cpus.items()) or "none"],
            ["records", f"{len(runs)} used ({self.stats['files']} files read, {self.stats['skipped']} skipped, "
                        f"{self.stats['replaced']} replaced by a later file with the same run_id)"],
            ["scenes", ", ".join(self.scenes()) or "-"],
            ["verified lossless", (f"{sum(r.verified is True for r in runs)} of {len(runs)} records say so"
                                   + (f", {sum(r.verified is False for r in runs)} say not" if any(
                                       r.verified is False for r in runs) else "")
                                   if any(r.verified is not None for r in runs) else "not recorded")],
            ["resolutions", ", ".join(res_label(x) for x in sorted({r.res for r in runs if r.res})) or "-"],
        ]
        if any(rv.endswith("-dirty") for rv in revs):
            rows.append(["note", "a `-dirty` revision was built with uncommitted changes"])
        self.add(md_table(["", ""], rows, "ll"), "")
        self.summary["header"] = OrderedDict(
            dirs=self.dirs, sweeps=sweeps, git_revisions=revs, tools=tools, machines=list(machines),
            gpus=list(gpus), cpu_trace_devices=list(cpus), records=len(runs), files=self.stats["files"], skipped=self.stats["skipped"],
            replaced=self.stats["replaced"], scenes=self.scenes())
        self.paper_statement()

    def paper_statement(self):
        ours = self.scenes()
        matched = {s: self.paper_scene(s) for s in ours}
        hits = {s: p for s, p in matched.items() if p}
        self.add("## Scenes and the paper's scenes", "")
        ps = ", ".join(self.paper.scenes) if self.paper.ok else "(paper tables not available)"
        self.add(f"The paper (Villanueva, Marton, Gobbetti, I3D 2016) measured: {ps}.", "")
        notes = []
        for s in ours:
            n = norm_name(s)
            if n in NOT_PAPER:
                notes.append(f"`{s}` is {NOT_PAPER[n]}")
        if not hits:
            self.add("**None of the scenes in these records is one of the paper's scenes**, so no row "
                     "below compares our numbers with the paper's for the same model. The paper's figures "
                     "are shown only as separate reference tables (other models, other voxelizer, "
                     f"other machine: {self.paper.machine or 'see the paper'}).")
        else:
            self.add("Scenes that are paper scenes (their paper figures appear beside ours; the voxelizers "
                     "differ, so voxel and node counts differ slightly): "
                     + ", ".join(f"`{s}` = {p}" for s, p in hits.items()) + ". All other scenes have no "
                     "paper counterpart; the paper's figures for those are reference only.")
        if notes:
            self.add("", "Note: " + "; ".join(notes) + ".")
        self.add("")
        self.summary["paper_scene_match"] = {s: p for s, p in matched.items()}

    # ------------------------------------------------------------------ table 1
    def table1(self):
        self.add("## Table 1 layout: build", "")
        with_t = [r for r in self.runs if r.total is not None]
        if not with_t:
            self.add("No record has `build.timings_s.total`; no build table.", "")
            self.note_missing("build.timings_s (no build table, no build-time plot)")
            self.summary["table1"] = []
            return
        if len(with_t) < len(self.runs):
            self.note_missing(f"build.timings_s.total in {len(self.runs) - len(with_t)} of {len(self.runs)} records")
        phases = [p for p in PHASES if any(p in r.timings for r in with_t)]
        multi_machine = len({r.machine.get("hostname") for r in with_t}) > 1
        has_cal = any(r.calibration for r in with_t)
        has_vc = any(r.vox_from_cache for r in with_t)
        if not has_cal:
            self.note_missing("build.calibration_s (no calibration-normalised throughput)")
        rows, out = [], []
        for scene, res in self.scene_res(with_t):
            grp = [r for r in with_t if r.scene == scene and r.res == res]
            builds = OrderedDict()
            for r in grp:
                key = (json.dumps(r.timings, sort_keys=True), r.peak_rss, r.machine.get("hostname"),
                       r.vox_from_cache)
                builds.setdefault(key, []).append(r)
            pscene = self.paper_scene(scene)
            pb = self.paper.build.get((pscene, res)) if pscene else None
            def labels(rs):
                return sorted({r.label() for r in rs}, key=lambda s: (sort_struct(s.split()[0]), s))
            for rs in sorted(builds.values(), key=lambda rs: [(sort_struct(s.split()[0]), s) for s in labels(rs)]):
                r0 = rs[0]
                structs = labels(rs)
                voxels = r0.voxels
                thr = voxels / r0.total if voxels and r0.total else None
                cal = median_or_none([r.calibration for r in rs])
                norm = thr * cal if thr and cal else None
                row = OrderedDict(scene=scene, resolution=res, voxels=voxels, structures=structs,
                                  machine=r0.machine.get("hostname"),
                                  timings_s={p: r0.timings.get(p) for p in phases + ["total"]},
                                  peak_rss_bytes=r0.peak_rss, threads=r0.threads,
                                  throughput_voxels_per_s=thr, calibration_s=cal,
                                  total_over_calibration=(r0.total / cal if cal else None),
                                  voxels_per_calibration=norm,
                                  voxelization_from_cache=r0.vox_from_cache,
                                  cached_records=sum(r.cached for r in rs), records=len(rs))
                if pb:
                    row["paper"] = {"scene": pscene, "svdag_to_ssvdag_seconds": pb.get("svdag_to_ssvdag_seconds"),
                                    "nonempty_voxels_millions": pb.get("nonempty_voxels_millions")}
                out.append(row)
                cells = [scene, res_label(res), fmega(voxels), ", ".join(structs)]
                if multi_machine:
                    cells.append(row["machine"] or "-")
                if has_vc:
                    cells.append({True: "yes", False: "no", None: "-"}[r0.vox_from_cache])
                cells += [ffix(r0.timings.get(p), 2) for p in phases]
                cells += [ffix(r0.total, 2), fsig(r0.peak_rss / MIB, 3) if r0.peak_rss else "-",
                          fint(r0.threads), fmega(thr)]
                if has_cal:
                    cells += [ffix(cal, 3), ffix(row["total_over_calibration"], 1), fmega(norm)]
                if any(self.paper_scene(s) for s in self.scenes()):
                    cells += [fsig(get(pb or {}, "nonempty_voxels_millions"), 3),
                              fsig(get(pb or {}, "svdag_to_ssvdag_seconds"), 3)]
                rows.append(cells)
        hdr = ["scene", "res", "voxels (M)", "structures"] + (["machine"] if multi_machine else []) + \
              (["voxels from cache"] if has_vc else [])
        hdr += [f"{p} s" for p in phases] + ["total s", "peak RSS MiB", "threads", "Mvoxels/s"]
        if has_cal:
            hdr += ["calibration s", "total / calibration", "Mvoxels per calibration"]
        if any(self.paper_scene(s) for s in self.scenes()):
            hdr += ["paper voxels (M)", "paper SVDAG->SSVDAG s"]
        align = "llrl" + "l" * (multi_machine + has_vc) + "r" * (len(hdr) - 4 - multi_machine - has_vc)
        self.add(md_table(hdr, rows, align), "")
        self.add("One row per distinct set of build timings (records that share one cached build are one row; "
                 "where each structure's encoding is timed on its own, each structure is a row). `voxelize` is "
                 "the wall time not spent in the reduction (the two run as a pipeline)"
                 + ("; where the voxels came from the cache, `voxelize` is the time to decode them and the total "
                    "is not a from-mesh build time" if has_vc else "") + ". Throughput = voxels / total." + (" Mvoxels per calibration = throughput x `build.calibration_s` (the time of a "
                             "fixed workload in the same process): compare it between machines as a ratio."
                             if has_cal else ""), "")
        self.add("The paper's Table 1 times only the SVDAG -> SSVDAG conversion (out of core, "
                 f"{self.paper.machine or 'the paper machine'}); our `total` runs from reading the mesh to "
                 "encoding, and the nearest phase to the paper's figure is `reduce` + `encode`.", "")
        self.summary["table1"] = out
        self.plot_build(out)

    # ------------------------------------------------------------------ table 2
    def structure_runs(self):
        """(scene, res, structure) -> the default-options run with a structure size."""
        g = defaultdict(list)
        for r in self.runs:
            if r.structure and r.bytes is not None:
                g[(r.scene, r.res, r.structure)].append(r)
        return {k: pick(v) for k, v in g.items()}

    def references(self):
        """(scene, res) -> reference_storage object (the latest record that has one)."""
        ref = {}
        for r in self.runs:
            if r.reference:
                ref[(r.scene, r.res)] = (r.reference, r.voxels)
        return ref

    def table2(self):
        self.add("## Table 2 layout: memory", "")
        sr = self.structure_runs()
        if not sr:
            self.add("No record has `structure.bytes`; no memory table.", "")
            self.note_missing("structure (nodes, bytes): no memory, ratio or ablation tables")
            self.summary["table2"] = []
            self.summary["ratios"] = []
            return
        refs = self.references()
        if not refs:
            self.note_missing("reference_storage (no OpenVDB / zstd SVO rows)")
        ref_rows = [("openvdb_file_bits_per_voxel", "OpenVDB file"),
                    ("openvdb_memory_bits_per_voxel", "OpenVDB memory"),
                    ("svo_zstd_bits_per_voxel", "SVO + zstd")]
        out = []
        self.add("Nodes in millions (construction graph, 2^3 leaves) and MiB of node data per structure and "
                 "resolution; bits/voxel at the scene's top resolution. Reference storage rows (where "
                 "recorded) give MiB = bits/voxel x voxels / 8 / 2^20. Options: exact matching, `refs` "
                 "ordering, pointer compaction on, unless a row's label says otherwise (the ablation table "
                 "has every variant).", "")
        for scene in self.scenes():
            ress = sorted({k[1] for k in sr if k[0] == scene and k[1]})
            if not ress:
                continue
            top = ress[-1]
            pscene = self.paper_scene(scene)
            self.add(f"### {scene}", "")
            vox = {res: next((r.voxels for k, r in sr.items() if k[0] == scene and k[1] == res and r.voxels), None)
                   for res in ress}
            self.add("Voxels: " + ", ".join(f"{res_label(res)} {fint(vox[res])}" for res in ress) + "", "")
            hdr = ["structure"] + [f"{res_label(res)} {c}" for res in ress for c in ("nodes M", "MiB")] + \
                  [f"bits/voxel @{res_label(top)}"]
            rows = []
            structs = sorted({k[2] for k in sr if k[0] == scene}, key=sort_struct)
            for s in structs:
                cells = [PAPER_NAME.get(s, s.upper())]
                lab = None
                rec_row = OrderedDict(scene=scene, row=s, by_resolution=OrderedDict())
                for res in ress:
                    r = sr.get((scene, res, s))
                    if r is not None and r.label() != s:
                        lab = r.label()
                    cells += [fsig(r.nodes / 1e6, 3) if r is not None and r.nodes is not None else "-",
                              fsig(r.mib, 3) if r is not None else "-"]
                    if r is not None:
                        rec_row["by_resolution"][str(res)] = OrderedDict(
                            nodes=r.nodes, bytes=r.bytes, mib=r.mib, bits_per_voxel=r.bpv, voxels=r.voxels,
                            options=r.label())
                own = [res for res in ress if (scene, res, s) in sr]
                rt = sr[(scene, own[-1], s)]
                cells.append(fsig(rt.bpv, 3) + ("" if own[-1] == top else f" @{res_label(own[-1])}"))
                if lab:
                    cells[0] += f" [{lab}]"
                rows.append(cells)
                out.append(rec_row)
            for key, name in ref_rows:
                vals = {res: refs.get((scene, res)) for res in ress}
                if not any(v and num(v[0].get(key)) is not None for v in vals.values()):
                    continue
                cells = [name + (f" (level {fint(next(v[0].get('svo_zstd_level') for v in vals.values() if v))})"
                                 if key.startswith("svo_zstd") and any(v and v[0].get("svo_zstd_level") for v in
                                                                       vals.values()) else "")]
                rec_row = OrderedDict(scene=scene, row=name, by_resolution=OrderedDict())
                for res in ress:
                    v = vals[res]
                    bpv = num(v[0].get(key)) if v else None
                    voxels = (v[1] if v and v[1] else vox[res])
                    mib = bpv * voxels / 8 / MIB if bpv is not None and voxels else None
                    cells += ["-", fsig(mib, 3)]
                    if bpv is not None:
                        rec_row["by_resolution"][str(res)] = OrderedDict(bits_per_voxel=bpv, mib=mib)
                v = vals[top]
                cells.append(fsig(num(v[0].get(key)) if v else None, 3))
                rows.append(cells)
                out.append(rec_row)
            if pscene:
                for s in structs:
                    if s not in PAPER_NAME:
                        continue
                    cells = [f"paper {pscene} {PAPER_NAME[s]}"]
                    for res in ress:
                        cells += [fsig(self.paper.nodes_m(pscene, s, res), 3), fsig(self.paper.mib(pscene, s, res), 3)]
                    cells.append(fsig(num(get(self.paper.mem.get((pscene, s, 65536), {}), "bits_per_voxel_64K")), 3)
                                 + " @64K")
                    rows.append(cells)
            self.add(md_table(hdr, rows), "")
            self.plot_memory(scene, ress, structs, sr, refs, ref_rows, vox)
        self.summary["table2"] = out
        self.ratios(sr)

    def ratios(self, sr):
        self.add("### Memory ratios to SVDAG", "")
        rows, out = [], []
        by_res = defaultdict(lambda: defaultdict(list))
        for scene, res in sorted({(k[0], k[1]) for k in sr}, key=lambda k: (k[0], k[1] or 0)):
            base = sr.get((scene, res, "svdag"))
            if base is None or not base.bytes:
                self.note_missing(f"SVDAG baseline for {scene} {res_label(res)} (no memory ratios there)")
                continue
            row = OrderedDict(scene=scene, resolution=res, svdag_mib=base.mib)
            cells = [scene, res_label(res), fsig(base.mib, 3)]
            for s in ("esvdag", "ussvdag", "ssvdag"):
                r = sr.get((scene, res, s))
                q = ratio(r.bytes, base.bytes) if r is not None else None
                row[f"{s}_over_svdag"] = q
                cells.append(ffix(q, 3))
                if q is not None:
                    by_res[res][s].append(q)
            nq = None
            r = sr.get((scene, res, "ssvdag")) or sr.get((scene, res, "ussvdag"))
            if r is not None:
                nq = ratio(r.nodes, base.nodes)
            row["symmetric_nodes_over_svdag"] = nq
            cells.append(ffix(nq, 3))
            rows.append(cells)
            out.append(row)
        for res in sorted(by_res):
            n = max(len(v) for v in by_res[res].values())
            if n < 2:
                continue
            cells = [f"mean of {n} scenes", res_label(res), ""]
            for s in ("esvdag", "ussvdag", "ssvdag"):
                v = by_res[res].get(s, [])
                cells.append(ffix(statistics.mean(v), 3) if v else "-")
            cells.append("")
            rows.append(cells)
        if rows:
            self.add(md_table(["scene", "res", "SVDAG MiB", "ESVDAG/SVDAG", "**USSVDAG/SVDAG**",
                               "**SSVDAG/SVDAG**", "symmetric nodes/SVDAG nodes"], rows, "llrrrrr"), "")
            self.add("Ratios of node-data bytes, same scene and resolution.", "")
        else:
            self.add("No scene has an SVDAG record to compare with.", "")
        self.summary["ratios"] = out
        self.paper_ratios({k[1] for k in sr})

    def paper_ratios(self, our_res):
        if not self.paper.ok:
            return
        ress = [65536] + [r for r in sorted(our_res) if r and r != 65536 and r in self.paper.resolutions()]
        self.add("### Reference: the paper's Table 2 ratios (the paper's scenes, not ours)", "")
        rows, out = [], []
        acc = defaultdict(list)
        for ps in self.paper.scenes:
            cells = [ps]
            row = OrderedDict(scene=ps)
            for res in ress:
                for s in ("ssvdag", "ussvdag", "esvdag") if res == 65536 else ("ssvdag", "ussvdag"):
                    q = ratio(self.paper.mib(ps, s, res), self.paper.mib(ps, "svdag", res))
                    cells.append(ffix(q, 3))
                    row[f"{s}_over_svdag_{res_label(res)}"] = q
                    if q is not None:
                        acc[(s, res)].append(q)
            rows.append(cells)
            out.append(row)
        cells = ["mean"]
        for res in ress:
            for s in ("ssvdag", "ussvdag", "esvdag") if res == 65536 else ("ssvdag", "ussvdag"):
                v = acc.get((s, res))
                cells.append(ffix(statistics.mean(v), 3) if v else "-")
        rows.append(cells)
        hdr = ["paper scene"]
        for res in ress:
            hdr += [f"SSVDAG/SVDAG @{res_label(res)}", f"USSVDAG/SVDAG @{res_label(res)}"] + \
                   ([f"ESVDAG/SVDAG @{res_label(res)}"] if res == 65536 else [])
        self.add(md_table(hdr, rows), "")
        self.add("From the paper's MiB figures (printed to 0.1 MiB, so low-resolution ratios are coarse). "
                 "The paper states 52.4% (SSVDAG) and 79.6% (USSVDAG) of SVDAG at 64K^3 on average.", "")
        self.summary["paper_ratios"] = out

    # ------------------------------------------------------------------ ablation
    def ablation(self):
        self.add("## Ablation: symmetry x pointer compaction x matching x ordering", "")
        dag = [r for r in self.runs if r.structure in DAGS and r.bytes is not None]
        if not dag:
            self.add("No DAG record with a structure size.", "")
            self.summary["ablation"] = []
            return
        variants = OrderedDict()
        for r in dag:
            variants[(r.scene, r.res, r.structure) + r.options_key()] = r
        base = self.structure_runs()
        rows, out = [], []

        def key(k):
            return (k[0], k[1] or 0, k[2] in COMPACT, k[2] in SYMMETRIC, k[3] or "", str(k[5]), k[4] or "")
        for k in sorted(variants, key=key):
            r = variants[k]
            b = base.get((r.scene, r.res, "svdag"))
            row = OrderedDict(scene=r.scene, resolution=r.res, structure=r.structure,
                              layout="compact" if r.structure in COMPACT else "svdag",
                              symmetry=r.structure in SYMMETRIC, matching=r.matching, ordering=r.ordering,
                              pointer_compaction=r.compaction, nodes=r.nodes, bytes=r.bytes,
                              bits_per_voxel=r.bpv,
                              bytes_over_svdag=ratio(r.bytes, b.bytes) if b else None,
                              nodes_over_svdag=ratio(r.nodes, b.nodes) if b else None)
            out.append(row)
            onoff = {True: "on", False: "off", None: "-"}
            rows.append([r.scene, res_label(r.res), PAPER_NAME.get(r.structure, r.structure), row["layout"],
                         "on" if row["symmetry"] else "off", r.matching, onoff[r.compaction], r.ordering or "-",
                         fint(r.nodes), fint(r.bytes), fsig(r.bpv, 3), ffix(row["bytes_over_svdag"], 3),
                         ffix(row["nodes_over_svdag"], 3)])
        self.add(md_table(["scene", "res", "structure", "layout", "symmetry", "matching", "pointer compaction",
                           "ordering", "nodes", "bytes", "bits/voxel", "bytes/SVDAG", "nodes/SVDAG"],
                          rows, "llllllllrrrrr"), "")
        self.summary["ablation"] = out
        self.factors(variants)

    def factors(self, variants):
        """One factor at a time, the others at their defaults."""
        def v(scene, res, s, matching=None, ordering=None, compaction=None):
            if s in SYMMETRIC:
                matching = matching or "exact"
            else:
                matching = "identity"
            if s in COMPACT:
                ordering = ordering or "refs"
                compaction = True if compaction is None else compaction
            else:
                ordering = compaction = None
            return variants.get((scene, res, s, matching, ordering, compaction))

        specs = [
            ("symmetry, SVDAG layout: USSVDAG / SVDAG bytes", lambda a, b: v(a, b, "ussvdag"), lambda a, b: v(a, b, "svdag"), "bytes"),
            ("symmetry, compact layout: SSVDAG / ESVDAG bytes", lambda a, b: v(a, b, "ssvdag"), lambda a, b: v(a, b, "esvdag"), "bytes"),
            ("compact layout: ESVDAG / SVDAG bytes", lambda a, b: v(a, b, "esvdag"), lambda a, b: v(a, b, "svdag"), "bytes"),
            ("pointer compaction: SSVDAG on / off bytes", lambda a, b: v(a, b, "ssvdag"),
             lambda a, b: v(a, b, "ssvdag", compaction=False), "bytes"),
            ("pointer compaction: ESVDAG on / off bytes", lambda a, b: v(a, b, "esvdag"),
             lambda a, b: v(a, b, "esvdag", compaction=False), "bytes"),
            ("matching: SSVDAG exact / paper nodes", lambda a, b: v(a, b, "ssvdag"),
             lambda a, b: v(a, b, "ssvdag", matching="paper"), "nodes"),
            ("matching: USSVDAG exact / paper nodes", lambda a, b: v(a, b, "ussvdag"),
             lambda a, b: v(a, b, "ussvdag", matching="paper"), "nodes"),
            ("ordering: SSVDAG refs-per-word / refs bytes", lambda a, b: v(a, b, "ssvdag", ordering="refs-per-word"),
             lambda a, b: v(a, b, "ssvdag"), "bytes"),
            ("ordering: ESVDAG refs-per-word / refs bytes", lambda a, b: v(a, b, "esvdag", ordering="refs-per-word"),
             lambda a, b: v(a, b, "esvdag"), "bytes"),
        ]
        keys = sorted({(k[0], k[1]) for k in variants}, key=lambda k: (k[0], k[1] or 0))
        present = []
        for name, num_f, den_f, field in specs:
            vals = OrderedDict()
            for sc, res in keys:
                a, b = num_f(sc, res), den_f(sc, res)
                if a is not None and b is not None:
                    vals[(sc, res)] = ratio(getattr(a, field), getattr(b, field))
            if vals:
                present.append((name, vals))
        if not present:
            return
        self.add("One factor at a time (the other options at their defaults; < 1: the factor saves):", "")
        hdr = ["factor"] + [f"{sc} {res_label(res)}" for sc, res in keys]
        rows = [[name] + [ffix(vals.get(k), 3) for k in keys] for name, vals in present]
        self.add(md_table(hdr, rows), "")
        self.summary["ablation_factors"] = [OrderedDict(factor=n, values=[OrderedDict(scene=k[0], resolution=k[1], ratio=q)
                                                                         for k, q in vals.items()])
                                            for n, vals in present]

    # ------------------------------------------------------------------ trace
    def trace_table(self):
        self.add("## Trace", "")
        tr = [r for r in self.runs if r.trace and r.frame_seconds()]
        cfg_only = [r for r in self.runs if r.trace_cfg and not (r.trace and r.frame_seconds())]
        if cfg_only:
            self.note_missing(f"trace results (fps / median_frame_seconds) in {len(cfg_only)} records whose "
                              "config asks for a trace")
        if not tr:
            self.add("No record has trace results.", "")
            self.note_missing("trace (no trace table)")
            self.summary["trace"] = []
            self.paper_fps()
            return

        def tkey(r):
            return (r.scene, r.res, r.camera() or "-", r.backend() or "-", r.image() or "-", r.shadows())
        groups = defaultdict(list)
        for r in tr:
            groups[tkey(r)].append(r)
        rows, out, piv_rows = [], [], []
        pscene_any = any(self.paper_scene(s) for s in self.scenes())
        for k in sorted(groups, key=lambda k: (k[0], k[1] or 0, k[2], k[3], k[4], str(k[5]))):
            rs = sorted(groups[k], key=lambda r: (sort_struct(r.structure), r.deviation(), r.label()))
            by_s = defaultdict(list)
            for r in rs:
                by_s[r.structure].append(r)
            base = pick(by_s["svdag"]) if by_s.get("svdag") else None
            bt = base.frame_seconds() if base else None
            pscene = self.paper_scene(k[0])
            for r in rs:
                q = ratio(r.frame_seconds(), bt)
                row = OrderedDict(scene=k[0], resolution=k[1], camera=k[2], backend=k[3], image=k[4],
                                  shadows=k[5], device=get(r.trace, "device"), structure=r.structure,
                                  options=r.label(), median_frame_seconds=r.frame_seconds(), fps=r.fps(),
                                  rays_per_second=num(get(r.trace, "rays_per_second")), time_over_svdag=q)
                pf = self.paper_fps_for(pscene, k[1], k[2], r.structure) if pscene else None
                if pf is not None:
                    row["paper_fps"] = pf
                out.append(row)
                cells = [k[0], res_label(k[1]), k[2], k[3], get(r.trace, "device") or "-", k[4],
                         {True: "yes", False: "no", None: "-"}[k[5]], r.label(), fms(r.frame_seconds()),
                         fsig(r.fps(), 3), fmega(row["rays_per_second"]), ffix(q, 3)]
                if pscene_any:
                    cells.append(fsig(pf, 3))
                rows.append(cells)
            defaults = {s: pick(v) for s, v in by_s.items()}
            pc = [k[0], res_label(k[1]), k[2], k[3], k[4]]
            for s in ("svdag", "ussvdag", "ssvdag"):
                pc.append(fsig(defaults[s].fps(), 3) if s in defaults else "-")
            for s in ("ussvdag", "ssvdag", "esvdag", "psvo"):
                pc.append(ffix(ratio(defaults[s].frame_seconds(), bt), 3) if s in defaults and bt else "-")
            piv_rows.append(pc)
        hdr = ["scene", "res", "camera", "backend", "device", "image", "shadows", "structure", "frame ms", "fps",
               "Mrays/s", "time/SVDAG"] + (["paper fps"] if pscene_any else [])
        self.add(md_table(hdr, rows, "llllllll" + "r" * (len(hdr) - 8)), "")
        self.add("time/SVDAG: median frame time over the SVDAG's, same scene, resolution, camera, backend and "
                 "image (> 1: slower than SVDAG). Rays/s count primary and shadow rays as the tracer reports.", "")
        self.add("Per camera and backend (default options):", "")
        self.add(md_table(["scene", "res", "camera", "backend", "image", "SVDAG fps", "USSVDAG fps", "SSVDAG fps",
                           "**USSVDAG/SVDAG time**", "**SSVDAG/SVDAG time**", "ESVDAG/SVDAG time",
                           "PSVO/SVDAG time"], piv_rows, "lllll" + "r" * 7), "")
        self.summary["trace"] = out
        self.paper_fps()

    def paper_fps_for(self, pscene, res, camera, struct):
        for r in self.paper.fps:
            if (r.get("scene") == pscene and r.get("resolution_voxels") == res and r.get("view") == camera
                    and str(r.get("structure", "")).lower() == struct):
                return num(r.get("fps"))
        return None

    def paper_fps(self):
        if not self.paper.ok or not self.paper.fps:
            return
        self.add("### Reference: the paper's frame rates (Powerplant, not one of our scenes)", "")
        views = OrderedDict()
        for r in self.paper.fps:
            views.setdefault((r.get("scene"), r.get("resolution"), r.get("view"), r.get("image"), r.get("gpu")),
                             {})[str(r.get("structure", "")).lower()] = num(r.get("fps"))
        rows, out = [], []
        for (sc, res, view, image, gpu), f in views.items():
            tu = ratio(f.get("svdag"), f.get("ussvdag"))
            ts = ratio(f.get("svdag"), f.get("ssvdag"))
            rows.append([sc, res, view, image, gpu, fsig(f.get("svdag"), 3), fsig(f.get("ussvdag"), 3),
                         fsig(f.get("ssvdag"), 3), ffix(tu, 3), ffix(ts, 3)])
            out.append(OrderedDict(scene=sc, resolution=res, view=view, image=image, gpu=gpu, fps=f,
                                   ussvdag_over_svdag_time=tu, ssvdag_over_svdag_time=ts))
        self.add(md_table(["scene", "res", "view", "image", "GPU", "SVDAG fps", "USSVDAG fps", "SSVDAG fps",
                           "USSVDAG/SVDAG time", "SSVDAG/SVDAG time"], rows, "lllll" + "r" * 5), "")
        self.add("Hard shadows on; time ratios are SVDAG fps / structure fps.", "")
        self.summary["paper_fps"] = out

    # ------------------------------------------------------------------ accuracy
    @staticmethod
    def acc_stat(a, unit, stat):
        v = num(get(a, f"depth_error_{unit}", stat))
        if v is None:
            v = num(a.get(f"depth_error_{unit}_{stat}"))
        if v is None:
            v = num(a.get(f"depth_error_{stat}_{unit}"))
        return v

    @staticmethod
    def acc_time(r):
        a = r.accuracy
        for k in ("voxel_seconds", "trace_seconds", "trace_time_s", "voxel_trace_seconds"):
            if pos(a.get(k)):
                return pos(a.get(k))
        return r.frame_seconds() if r.trace else None

    def accuracy(self):
        self.add("## Accuracy against time", "")
        acc = [r for r in self.runs if r.accuracy]
        if not acc:
            self.add("No record carries an `accuracy` object.", "")
            self.note_missing("accuracy (no accuracy table, no depth-error plot)")
            self.summary["accuracy"] = []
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
                    row[f"depth_error_{unit}_{stat}"] = self.acc_stat(a, unit, stat)
            row["trace_seconds"] = self.acc_time(r)
            row["mesh_seconds"] = pos(a.get("mesh_seconds"))
            row["voxel_over_mesh_time"] = num(a.get("voxel_over_mesh_time")) or ratio(row["trace_seconds"],
                                                                                     row["mesh_seconds"])
            out.append(row)
            rows.append([r.scene, res_label(r.res), r.label(), r.camera() or "-", fint(row["pixels"]),
                         ffix(agree, 4)] +
                        [fsig(row[f"depth_error_voxels_{s}"], 3) for s in ("mean", "p99", "max")] +
                        [fsig(row[f"depth_error_diagonal_{s}"], 3) for s in ("mean", "p99", "max")] +
                        [fms(row["trace_seconds"]), fms(row["mesh_seconds"]), ffix(row["voxel_over_mesh_time"], 2)])
        self.add(md_table(["scene", "res", "structure", "camera", "pixels", "hit agreement", "err mean vox",
                           "err p99 vox", "err max vox", "err mean diag", "err p99 diag", "err max diag",
                           "voxel trace ms", "mesh trace ms", "voxel/mesh time"], rows, "llll" + "r" * 11), "")
        self.add("Depth error: abs(t_voxel - t_mesh) along the ray against the exact mesh, in voxels and in units "
                 "of the mesh bounding-box diagonal; hit agreement: share of pixels where both hit or both miss.",
                 "")
        if not any(row["trace_seconds"] for row in out):
            self.note_missing("accuracy trace time (no depth-error plot)")
        self.summary["accuracy"] = out
        self.plot_accuracy(out)

    # ------------------------------------------------------------------ bench
    def bench(self, path, explicit):
        self.add("## Google Benchmark", "")
        if path is None:
            self.add("Skipped (`--no-bench`).", "")
            return
        if not os.path.exists(path):
            self.add(f"No Google Benchmark JSON at `{os.path.relpath(path, ROOT) if not explicit else path}`.", "")
            self.note_missing(f"Google Benchmark JSON ({path})")
            return
        try:
            with open(path) as f:
                d = json.load(f)
            if not isinstance(d, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as e:
            self.warnings.append(f"{path}: unreadable benchmark JSON ({e})")
            self.add(f"`{path}` could not be read ({e}).", "")
            return
        ctx = d.get("context", {}) if isinstance(d.get("context"), dict) else {}
        bs = [b for b in d.get("benchmarks", []) if isinstance(b, dict) and b.get("name")]
        agg = [b for b in bs if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"]
        sel = agg or [b for b in bs if b.get("run_type", "iteration") == "iteration"]
        std = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
               "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
               "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}
        self.add(f"`{path}`: {len(sel)} benchmarks" + (" (medians of repetitions)" if agg else "") +
                 f"; {ctx.get('host_name', '?')}, {fint(ctx.get('num_cpus'))} CPUs @ {fint(ctx.get('mhz_per_cpu'))} "
                 f"MHz, {ctx.get('date', '?')}, git {ctx.get('git_revision', '?')}, "
                 f"library build {ctx.get('library_build_type', '?')}.", "")
        rows, out = [], []
        for b in sel:
            counters = OrderedDict((k, num(v)) for k, v in b.items() if k not in std and num(v) is not None)
            unit = b.get("time_unit", "ns")
            rows.append([b["name"].replace("|", "\\|"), fsig(num(b.get("real_time")), 3) + f" {unit}",
                         fsig(num(b.get("cpu_time")), 3) + f" {unit}", fint(b.get("iterations")),
                         ", ".join(f"{k} {fsig(v, 3)}" for k, v in counters.items()) or "-",
                         "error: " + str(b.get("error_message", "")) if b.get("error_occurred") else ""])
            out.append(OrderedDict(name=b["name"], real_time=num(b.get("real_time")), cpu_time=num(b.get("cpu_time")),
                                   time_unit=unit, iterations=num(b.get("iterations")), counters=counters,
                                   error=b.get("error_message") if b.get("error_occurred") else None))
        self.add(md_table(["benchmark", "real time", "CPU time", "iterations", "counters", ""], rows, "lrrrll"), "")
        self.summary["bench"] = OrderedDict(path=path, context=ctx, benchmarks=out)

    # ------------------------------------------------------------------ plots
    def pyplot(self):
        if self.plt is None and self.plot_error is None:
            try:
                import matplotlib
                matplotlib.use("Agg")
                import matplotlib.pyplot as plt
                self.plt = plt
            except Exception as e:  # ImportError, or a broken installation
                self.plot_error = f"matplotlib not available ({e.__class__.__name__}: {e}); no plots"
                print(f"report.py: warning: {self.plot_error}", file=sys.stderr)
                self.note_missing(self.plot_error)
        return self.plt

    def save(self, fig, name, title):
        path = os.path.join(self.outdir, name)
        fig.savefig(path, dpi=110, bbox_inches="tight")
        self.plt.close(fig)
        self.plots.append(OrderedDict(file=name, title=title))
        self.add(f"![{title}]({name})", "")

    def style(self, ax, xlog, ylog, xbase=10):
        """Log axes with plain tick labels (1, 2, 5 per decade), a grid, the legend outside."""
        from matplotlib import ticker
        for axis, on, base in ((ax.xaxis, xlog, xbase), (ax.yaxis, ylog, 10)):
            if not on or base != 10:
                continue
            axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: tick(v)))
            axis.set_minor_locator(ticker.LogLocator(base=10, subs=tuple(range(1, 10))))
            axis.set_minor_formatter(ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))

    def plot_memory(self, scene, ress, structs, sr, refs, ref_rows, vox):
        plt = self.pyplot()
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
            self.style(ax, False, ylog)
            self.save(fig, f"{fname}_vs_resolution_{slug(scene)}.png", f"{scene}: {what} vs resolution")

    def plot_build(self, rows):
        plt = self.pyplot()
        if plt is None:
            return
        pts = [r for r in rows if r["voxels"] and r["timings_s"].get("total")]
        if not pts:
            self.note_missing("voxels with build times (no build-time plot)")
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
        self.style(ax, True, True)
        self.save(fig, "build_time_vs_voxels.png", "build time vs voxels")

    def plot_accuracy(self, rows):
        plt = self.pyplot()
        if plt is None:
            return
        unit = "diagonal" if any(pos(r["depth_error_diagonal_mean"]) for r in rows) else "voxels"
        pts = [r for r in rows if pos(r["trace_seconds"]) and pos(r[f"depth_error_{unit}_mean"])]
        if not pts:
            return
        multi_s = len({r["structure"] for r in pts}) > 1
        multi_c = len({r["camera"] for r in pts}) > 1
        groups = defaultdict(list)
        for r in pts:
            groups[(r["scene"],) + ((r["options"],) if multi_s else ()) + ((r["camera"],) if multi_c else ())].append(r)
        fig, ax = plt.subplots(figsize=(6, 4))
        for k, rs in sorted(groups.items(), key=lambda kv: tuple(str(x) for x in kv[0])):
            rs.sort(key=lambda r: r["resolution"] or 0)
            line, = ax.plot([r["trace_seconds"] for r in rs], [r[f"depth_error_{unit}_mean"] for r in rs], "-o",
                            label=" / ".join(str(x) for x in k) + " mean")
            p99 = [(r["trace_seconds"], r[f"depth_error_{unit}_p99"]) for r in rs if pos(r[f"depth_error_{unit}_p99"])]
            if p99:
                ax.plot([p[0] for p in p99], [p[1] for p in p99], "--", color=line.get_color(), alpha=0.6,
                        label=" / ".join(str(x) for x in k) + " p99")
            for r in rs:
                ax.annotate(res_label(r["resolution"]), (r["trace_seconds"], r[f"depth_error_{unit}_mean"]),
                            fontsize=6, textcoords="offset points", xytext=(3, 3))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("voxel trace time per frame (s)")
        ax.set_ylabel(f"depth error ({'scene diagonals' if unit == 'diagonal' else 'voxels'})")
        ax.set_title("depth error vs trace time")
        self.style(ax, True, True)
        self.save(fig, "depth_error_vs_trace_time.png", "depth error vs trace time")

    # ------------------------------------------------------------------ output
    def tail(self):
        self.add("## What the records did not have", "")
        if self.missing:
            self.add(*[f"- {m}" for m in self.missing])
        else:
            self.add("Nothing: every section had its data.")
        self.add("")
        if self.warnings:
            self.add("## Warnings", "", *[f"- {w}" for w in self.warnings], "")

    def write(self, bench_path, bench_explicit):
        self.header()
        if not self.runs:
            self.add("No usable records.", "")
            self.note_missing("records")
        else:
            self.table1()
            self.table2()
            self.ablation()
            self.trace_table()
            self.accuracy()
        if not self.runs:
            self.paper_ratios(set())
            self.paper_fps()
        self.bench(bench_path, bench_explicit)
        self.tail()
        self.summary["plots"] = self.plots
        self.summary["missing"] = self.missing
        self.summary["warnings"] = self.warnings
        for name, text in (("report.md", "\n".join(self.md).rstrip() + "\n"),
                           ("summary.json", json.dumps(self.summary, indent=1) + "\n")):
            path = os.path.join(self.outdir, name)
            tmp = path + ".tmp"
            with open(tmp, "w") as f:
                f.write(text)
            os.replace(tmp, path)


def main(argv):
    ap = argparse.ArgumentParser(description="Report of sweep run records (experiments/RECORD_FORMAT.md).")
    ap.add_argument("dirs", nargs="+", metavar="DIR", help="sweep output folder (holding records/)")
    ap.add_argument("--out", metavar="OUTDIR", help="where report.md, summary.json and the PNGs go (default: first DIR)")
    ap.add_argument("--bench", metavar="FILE", help=f"Google Benchmark JSON (default: {os.path.relpath(DEFAULT_BENCH, ROOT)})")
    ap.add_argument("--no-bench", action="store_true", help="no Google Benchmark section")
    ap.add_argument("--paper-tables", metavar="FILE", default=DEFAULT_PAPER, help="the paper's tables (JSON)")
    a = ap.parse_args(argv)
    warnings = []

    def warn(msg):
        warnings.append(msg)
        print(f"report.py: warning: {msg}", file=sys.stderr)

    outdir = a.out or a.dirs[0]
    os.makedirs(outdir, exist_ok=True)
    runs, stats = load(a.dirs, warn)
    paper = Paper(a.paper_tables, warn)
    rep = Report(runs, stats, paper, outdir, a.dirs, warnings)
    bench = None if a.no_bench else (a.bench or DEFAULT_BENCH)
    rep.write(bench, a.bench is not None)
    print(f"report.py: {len(runs)} records -> {os.path.join(outdir, 'report.md')} "
          f"({len(rep.plots)} plots, {len(warnings)} warnings)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
