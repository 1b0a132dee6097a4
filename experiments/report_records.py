#!/usr/bin/env python3
"""Records and helpers of the sweep report (experiments/report.py): loading and merging
run records, formatting, the paper's reference tables."""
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


def load_formats(path=None):
    """The structure registry as `ssvdag formats --json` prints it: from `path`, else
    $SSVDAG_FORMATS (what `ssvdag report` passes, from the running binary), else the
    committed experiments/formats.json (a test keeps it equal to the binary's output)."""
    path = path or os.environ.get("SSVDAG_FORMATS") or os.path.join(HERE, "formats.json")
    with open(path) as fh:
        return json.load(fh)["formats"]


FORMATS = load_formats()
STRUCTS = [f["name"] for f in FORMATS]  # registry order: rows and series
# Structures over a merged graph (not the SVO, not the unmerged tree).
DAGS = [f["name"] for f in FORMATS if f["graph"] in ("plain", "reflective")]
COMPACT = {f["name"] for f in FORMATS if "ordering" in f["options"]}   # ordering, pointer compaction apply
SYMMETRIC = {f["name"] for f in FORMATS if "matching" in f["options"]}  # reflections merged: matching applies
PAPER_NAME = {"svo": "SVO", "svdag": "SVDAG", "esvdag": "ESVDAG", "ussvdag": "USSVDAG", "ssvdag": "SSVDAG"}
# Leaf accounting (../shared/paper/NOTES.md): the paper's SVDAG and USSVDAG store 2^3 leaves
# (one 32-bit word each), its ESVDAG and SSVDAG 64-bit 4^3 leaves. A record without a
# `leaf_size` was built with 4^3 leaves (all records before the option existed).
LEAF_PAPER = {f["name"]: f["default_leaf_size"] for f in FORMATS
              if f["default_leaf_size"] is not None and f["default_build"]}
LEAF_ABSENT = 4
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


def ms(seconds):
    """Seconds as milliseconds (None stays None)."""
    s = num(seconds)
    return None if s is None else s * 1e3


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


class Num:
    """A number cell of md_table: every Num of a column gets one format (decimals from the
    column's smallest non-zero value, 3 significant digits there, at most 6 decimals, no
    exponent). Several numbers make one cell through `fmt` (an interval: "[{}, {}]")."""

    def __init__(self, *xs, fmt=None, suffix=""):
        self.xs = [num(x) for x in xs]
        self.fmt = fmt or " ".join(["{}"] * len(xs))
        self.suffix = suffix

    def text(self, dec):
        return self.fmt.format(*(f"{x:,.{dec}f}" for x in self.xs)) + self.suffix


def N(x, suffix=""):
    """A number cell, or "-" where x is not a number."""
    return "-" if num(x) is None else Num(x, suffix=suffix)


def NI(lo, hi):
    """An interval cell "[lo, hi]", or "-"."""
    return "-" if num(lo) is None or num(hi) is None else Num(lo, hi, fmt="[{}, {}]")


def column_decimals(cells, sig=3, maxdec=6):
    xs = [abs(x) for c in cells if isinstance(c, Num) for x in c.xs if x]
    if not xs:
        return 0
    return max(0, min(maxdec, sig - 1 - int(math.floor(math.log10(min(xs))))))


def md_table(headers, rows, align=None):
    align = align or ("l" + "r" * (len(headers) - 1))
    out = ["| " + " | ".join(headers) + " |",
           "|" + "|".join("---" if a == "l" else "---:" for a in align) + "|"]
    dec = [column_decimals([r[i] for r in rows if i < len(r)]) for i in range(len(headers))]
    for r in rows:
        out.append("| " + " | ".join(c.text(dec[i]) if isinstance(c, Num) else str(c) for i, c in enumerate(r)) + " |")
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
        self.leaf = self.leaf_size(rec, cfg, st) if self.structure in LEAF_PAPER else None
        # The root cube's placement on the bounding box (the config names it only when it
        # is not the default, centred).
        p = cfg.get("placement")
        self.placement = p if isinstance(p, str) else "centred"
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

    def leaf_size(self, rec, cfg, st):
        """2 or 4: config.leaf_size, else structure.leaf_size (or result.leaf_size), else 4.
        A per-structure map ({"svdag": 2, ...}) is read at this record's structure."""
        for holder in (cfg, st, rec.get("result") if isinstance(rec.get("result"), dict) else {}):
            v = holder.get("leaf_size")
            if isinstance(v, dict):
                v = v.get(self.structure)
            v = num(v)
            if v in (2.0, 4.0):
                return int(v)
        return LEAF_ABSENT

    def paper_leaves(self):
        return self.leaf is None or self.leaf == LEAF_PAPER[self.structure]

    # How far the options are from the defaults (exact matching, refs ordering, compaction on,
    # the paper's leaf size).
    def deviation(self):
        d = (0 if self.paper_leaves() else 1) + (self.placement != "centred")
        if self.structure in SYMMETRIC and self.matching != "exact":
            d += 1
        if self.structure in COMPACT:
            d += (self.ordering != "refs") + (self.compaction is False)
        return d

    def options_key(self):
        return (self.matching, self.ordering, self.compaction, self.leaf, self.placement)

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
        if not self.paper_leaves():
            extra.append(f"{self.leaf}^3 leaves")
        if self.placement != "centred":
            extra.append(f"{self.placement} root")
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
        self.headline = {}
        try:
            with open(path) as f:
                d = json.load(f)
            self.t1 = d.get("table1_build", [])
            self.t2 = d.get("table2_memory", [])
            self.fps = d.get("render_fps", [])
            self.machine = d.get("machine", "")
            self.headline = d.get("headline") if isinstance(d.get("headline"), dict) else {}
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
