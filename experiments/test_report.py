#!/usr/bin/env python3
"""Tests of experiments/report.py on sweep records synthesised from the committed
results/core/*.json build records (same figures), plus hand-made trace, accuracy,
reference-storage, ablation, malformed and minimal records.

    python3 experiments/test_report.py        (or: python3 -m unittest experiments/test_report.py)

The PNG checks need matplotlib (Debian: python3-matplotlib) in the interpreter that runs
this file; they are skipped, with a message, where it is missing.
"""
import copy
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REPORT = os.path.join(HERE, "report.py")
CORE = os.path.join(ROOT, "results", "core")
HAVE_MPL = importlib.util.find_spec("matplotlib") is not None
sys.path.insert(0, HERE)
import report_stats  # noqa: E402


def fnv1a64(text):
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def make_record(config, sweep, **fields):
    canonical = json.dumps(config, sort_keys=True, separators=(",", ":"))
    rec = {"schema_version": 1, "kind": "sweep_run", "run_id": fnv1a64(canonical), "sweep": sweep,
           "config": config}
    rec.update(fields)
    return rec


def records_from_build_json(build, sweep="core", calibration_s=0.5, trace=None):
    """One sweep record per structure of an `ssvdag build` build.json (results/README.md)."""
    out = []
    opts = build.get("options", {})
    for name, s in build["structures"].items():
        config = {
            "scene": build["input"]["spec"], "levels": build["levels"], "resolution": build["resolution"],
            "structure": name, "matching": s.get("matching", "identity"), "ordering": s.get("ordering"),
            "pointer_compaction": s.get("pointer_compaction", opts.get("pointer_compaction", True)),
            "trace": trace,
        }
        out.append(make_record(
            config, sweep,
            tool=build["tool"], machine=build["machine"],
            input={k: build["input"].get(k) for k in ("spec", "path", "sha256", "triangles", "degenerate_triangles")},
            voxels=build["voxels"],
            structure={k: s.get(k) for k in ("nodes", "nodes_per_level", "bytes", "mib", "bits_per_voxel",
                                             "content_hash")},
            build={"cached": False, "timings_s": build["timings_s"], "peak_rss_bytes": build["peak_rss_bytes"],
                   "threads": opts.get("threads"), "calibration_s": calibration_s},
            trace=None, reference_storage=None))
    return out


def core(name):
    path = os.path.join(CORE, name)
    with open(path) as f:
        return json.load(f)


def write_records(d, records, names=None):
    os.makedirs(os.path.join(d, "records"), exist_ok=True)
    for i, r in enumerate(records):
        name = names[i] if names else r["run_id"] + ".json"
        with open(os.path.join(d, "records", name), "w") as f:
            if isinstance(r, str):
                f.write(r)
            else:
                json.dump(r, f)


def run_report(*args):
    p = subprocess.run([sys.executable, REPORT, *args], capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"report.py failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    return p


def by(records, structure):
    return next(r for r in records if r["config"]["structure"] == structure)


class ReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        t = cls.tmp.name
        a, b = os.path.join(t, "a"), os.path.join(t, "b")
        recs = []
        for f in ("sibenik_L11_exact.json", "sibenik_L11_paper.json", "sibenik_L12_exact.json",
                  "conference_L11_exact.json", "sponza-dabrovic_L11_exact.json"):
            recs += records_from_build_json(core(f))
        # The paper-matching build repeats svo/svdag/esvdag with the same config: same run_id.
        cls.unique = {r["run_id"] for r in recs}
        sib11 = records_from_build_json(core("sibenik_L11_exact.json"))
        # Ablation variants (synthetic sizes): pointer compaction off, refs-per-word ordering.
        for s, change, factor in (("ssvdag", {"pointer_compaction": False}, 1.25),
                                  ("ssvdag", {"ordering": "refs-per-word"}, 0.97),
                                  ("esvdag", {"pointer_compaction": False}, 1.3),
                                  ("ssvdag", {"placement": "low-corner"}, 1.02)):
            r = copy.deepcopy(by(sib11, s))
            r["config"].update(change)
            r["run_id"] = fnv1a64(json.dumps(r["config"], sort_keys=True, separators=(",", ":")))
            r["structure"]["bytes"] = int(r["structure"]["bytes"] * factor)
            r["structure"]["mib"] = r["structure"]["bytes"] / 2**20
            r["structure"]["bits_per_voxel"] = 8 * r["structure"]["bytes"] / r["voxels"]
            recs.append(r)
        # Trace records: same scene/resolution/camera/backend, SVDAG 10 ms.
        trace_cfg = {"backend": "cpu", "camera": "overview", "width": 256, "height": 144, "frames": 3,
                     "shadows": True}
        for s, sec in (("svdag", 0.010), ("ussvdag", 0.0105), ("ssvdag", 0.012), ("psvo", 0.02)):
            if s == "psvo":
                r = copy.deepcopy(by(sib11, "svdag"))
                r["config"]["structure"] = "psvo"
            else:
                r = copy.deepcopy(by(sib11, s))
            r["config"]["trace"] = trace_cfg
            r["run_id"] = fnv1a64(json.dumps(r["config"], sort_keys=True, separators=(",", ":")))
            r["build"]["cached"] = True
            r["trace"] = {"backend": "cpu", "device": "AMD EPYC (C++ tracer)", "driver": None,
                          "clock": "steady_clock", "median_frame_seconds": sec, "fps": 1 / sec,
                          "rays_per_second": 2 * 256 * 144 / sec, "primary_rays": 256 * 144,
                          "shadow_rays": 256 * 144, "hit_pixels": 30000, "hit_voxel_hash": "00"}
            if s == "ssvdag":
                r["accuracy"] = {"camera": "overview", "pixels": 36864, "agreement": 0.998,
                                 "depth_error_voxels": {"mean": 0.61, "p99": 1.4, "max": 2.9},
                                 "depth_error_diagonal": {"mean": 1.6e-4, "p99": 3.9e-4, "max": 8e-4},
                                 "voxel_seconds": sec, "mesh_seconds": 0.004, "some_future_field": [1, 2]}
            if s == "svdag":
                r["reference_storage"] = {"openvdb_file_bits_per_voxel": 1.9, "openvdb_memory_bits_per_voxel": 3.2,
                                          "svo_zstd_bits_per_voxel": 0.42, "svo_zstd_level": 19}
            recs.append(r)
        # Accuracy at 4K for the line in the plot.
        sib12 = records_from_build_json(core("sibenik_L12_exact.json"))
        r = copy.deepcopy(by(sib12, "ssvdag"))
        r["config"]["trace"] = trace_cfg
        r["run_id"] = fnv1a64(json.dumps(r["config"], sort_keys=True, separators=(",", ":")))
        r["trace"] = {"backend": "cpu", "median_frame_seconds": 0.015, "fps": 1 / 0.015, "rays_per_second": 1e6}
        r["accuracy"] = {"camera": "overview", "pixels": 36864, "agreement": 0.999,
                         "depth_error_voxels": {"mean": 0.62, "p99": 1.5, "max": 3.0},
                         "depth_error_diagonal": {"mean": 0.8e-4, "p99": 2.0e-4, "max": 4e-4},
                         "voxel_seconds": 0.015, "mesh_seconds": 0.004}
        recs.append(r)
        # Unknown fields are ignored.
        recs[0]["unknown_top_level"] = {"x": 1}
        recs[0]["structure"]["unknown_inner"] = "y"
        cls.records = recs
        write_records(a, recs)
        # Second shard: one record again with a different sweep name (later file wins), an
        # unknown schema_version, a non-sweep kind, broken JSON, a non-object.
        dup = copy.deepcopy(recs[1])
        dup["sweep"] = "core-shard-b"
        future = copy.deepcopy(recs[2])
        future["schema_version"] = 99
        future["run_id"] = "ffffffffffffffff"
        other = copy.deepcopy(recs[3])
        other["kind"] = "something_else"
        other["run_id"] = "eeeeeeeeeeeeeeee"
        write_records(b, [dup, future, other, "{not json", "[1, 2]"],
                      [dup["run_id"] + ".json", "future.json", "other.json", "broken.json", "list.json"])
        bench = {"context": {"host_name": "vm", "num_cpus": 2, "mhz_per_cpu": 2000, "date": "2024-01-01",
                             "library_build_type": "release", "ssvdag_build": "release",
                             "git_revision": "ce77273e3066-dirty"},
                 "benchmarks": [{"name": "BM_Reduce/9", "run_type": "iteration", "iterations": 10,
                                 "real_time": 1.5e6, "cpu_time": 1.4e6, "time_unit": "ns", "svo_nodes": 3.2e7,
                                 "dag_nodes": 5000},
                                {"name": "BM_Calibration", "run_type": "iteration", "iterations": 100,
                                 "real_time": 2e5, "cpu_time": 2e5, "time_unit": "ns", "items_per_second": 5e8}]}
        cls.bench = os.path.join(t, "bench.json")
        with open(cls.bench, "w") as f:
            json.dump(bench, f)
        cls.out = os.path.join(t, "out")
        cls.proc = run_report(a, b, "--out", cls.out, "--bench", cls.bench)
        with open(os.path.join(cls.out, "report.md")) as f:
            cls.md = f.read()
        with open(os.path.join(cls.out, "summary.json")) as f:
            cls.summary = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_sections(self):
        for s in ("# ssvdag sweep report", "## Scenes and the paper's scenes", "## Table 1 layout",
                  "## Table 2 layout", "### Memory ratios to SVDAG", "### Reference: the paper's Table 2 ratios",
                  "## Ablation", "## Trace", "### Reference: the paper's frame rates", "## Accuracy against time",
                  "## Google Benchmark", "## What the records did not have", "## Warnings"):
            self.assertIn(s, self.md)

    def test_header_and_merge(self):
        h = self.summary["header"]
        self.assertEqual(h["records"], len({r["run_id"] for r in self.records}))
        self.assertEqual(h["replaced"], 1)  # same-run_id records in one dir share one file name
        self.assertEqual(h["skipped"], 4)
        self.assertIn("core-shard-b", h["sweeps"])
        self.assertIn("core", h["sweeps"])
        self.assertIn("ce77273e3066-dirty", h["git_revisions"])
        self.assertIn("| CPU trace devices | AMD EPYC (C++ tracer) (4 records) |", self.md)
        self.assertEqual(h["gpus"], [])
        self.assertIn("unknown schema_version 99", self.proc.stderr)
        self.assertIn("unknown schema_version 99", self.md)

    def test_paper_scenes_statement(self):
        self.assertIn("None of the scenes in these records is one of the paper's scenes", self.md)
        self.assertIn("`sponza-dabrovic` is the 2002 Dabrovic Sponza, not the paper's Crytek Sponza", self.md)
        self.assertTrue(all(v is None for v in self.summary["paper_scene_match"].values()))

    def test_table1(self):
        b = core("sibenik_L11_exact.json")
        # The paper layout: one row per scene and resolution.
        t1 = self.summary["table1"]
        keys = [(r["scene"], r["resolution_voxels"]) for r in t1]
        self.assertEqual(len(keys), len(set(keys)))
        self.assertEqual(set(keys), {(r["config"]["scene"].split("/")[0], r["config"]["resolution"])
                                     for r in self.records})
        row = next(r for r in t1 if r["scene"] == "sibenik" and r["resolution_voxels"] == 2048)
        self.assertAlmostEqual(row["voxels_M"], b["voxels"] / 1e6)
        self.assertAlmostEqual(row["svdag_to_ssvdag_s_exact"], b["timings_s"]["reduce"] + b["timings_s"]["encode"])
        self.assertTrue(row["reduction_shared_exact"])
        self.assertAlmostEqual(row["peak_rss_MiB"], max(
            core(f)["peak_rss_bytes"] for f in ("sibenik_L11_exact.json", "sibenik_L11_paper.json")) / 2**20)
        self.assertIn("| sibenik | 2K | 21.2 | ", self.md)
        # The per-build detail beside it.
        row = next(r for r in self.summary["builds"] if r["scene"] == "sibenik" and r["resolution"] == 2048
                   and "ssvdag" in r["structures"])
        self.assertEqual(row["voxels"], b["voxels"])
        self.assertAlmostEqual(row["timings_s"]["total"], b["timings_s"]["total"])
        self.assertAlmostEqual(row["throughput_voxels_per_s"], b["voxels"] / b["timings_s"]["total"])
        self.assertAlmostEqual(row["voxels_per_calibration"], 0.5 * b["voxels"] / b["timings_s"]["total"])
        # The exact and the paper-matching build of sibenik 2K are two builds (two rows).
        rows = [r for r in self.summary["builds"] if r["scene"] == "sibenik" and r["resolution"] == 2048]
        self.assertEqual(len(rows), 2)
        self.assertIn("| sibenik | 2K | 21.2 | ", self.md)
        self.assertIn("Mvoxels per calibration", self.md)

    def test_table2_and_ratios(self):
        b = core("sibenik_L11_exact.json")["structures"]
        q = next(r for r in self.summary["ratios"] if r["scene"] == "sibenik" and r["resolution"] == 2048)
        self.assertAlmostEqual(q["ssvdag_over_svdag"], b["ssvdag"]["bytes"] / b["svdag"]["bytes"])
        self.assertAlmostEqual(q["ussvdag_over_svdag"], b["ussvdag"]["bytes"] / b["svdag"]["bytes"])
        self.assertIn("| sibenik | 2K | 1.798 | 0.724 | 0.482 | 0.316 | 0.442 |", self.md)
        # Table 2: rows scene x structure; these records have no leaf_size: all 4^3 leaves.
        t2 = self.summary["table2"]
        self.assertEqual([t["variant"] for t in t2], ["exact_all4_leaves"])
        rows = {(r["scene"], r["structure"]): r for r in t2[0]["rows"]}
        self.assertEqual({k[1] for k in rows if k[0] == "sibenik"}, {"SSVDAG", "USSVDAG", "ESVDAG", "SVDAG", "SVO"})
        self.assertAlmostEqual(rows[("sibenik", "SSVDAG")]["MiB_2K"], b["ssvdag"]["bytes"] / 2**20)
        self.assertAlmostEqual(rows[("sibenik", "SVDAG")]["nodes_M_2K"], b["svdag"]["nodes"] / 1e6)
        self.assertIsNone(rows[("conference", "SVDAG")]["MiB_4K"])
        self.assertIn("all 4^3 leaves", self.md)
        self.assertIn("OpenVDB file", self.md)
        self.assertIn("SVO + zstd (level 19)", self.md)
        # The paper's 64K ratios as a reference: Powerplant 85.8 / 167.3 and 130.5 / 167.3.
        pp = next(r for r in self.summary["paper_ratios"] if r["scene"] == "Powerplant")
        self.assertAlmostEqual(pp["ssvdag_over_svdag_64K"], 85.8 / 167.3)
        self.assertAlmostEqual(pp["ussvdag_over_svdag_64K"], 130.5 / 167.3)
        self.assertIn("| Powerplant | 0.513 | 0.780 | 0.649 |", self.md)
        self.assertIn("SSVDAG/SVDAG @2K", self.md)

    def test_ablation(self):
        ab = [r for r in self.summary["ablation"] if r["scene"] == "sibenik" and r["resolution"] == 2048]
        kinds = {(r["structure"], r["matching"], r["ordering"], r["pointer_compaction"]) for r in ab}
        for k in (("svdag", "identity", None, None), ("ussvdag", "exact", None, None), ("ussvdag", "paper", None, None),
                  ("ssvdag", "exact", "refs", True), ("ssvdag", "paper", "refs", True),
                  ("ssvdag", "exact", "refs", False), ("ssvdag", "exact", "refs-per-word", True),
                  ("esvdag", "identity", "refs", False)):
            self.assertIn(k, kinds)
        f = {x["factor"]: x["values"] for x in self.summary["ablation_factors"]}
        on_off = next(v["ratio"] for v in f["pointer compaction: SSVDAG on / off bytes"]
                      if v["scene"] == "sibenik" and v["resolution"] == 2048)
        self.assertAlmostEqual(on_off, 1 / 1.25, places=4)
        self.assertIn("matching: SSVDAG exact / paper nodes", f)
        # The root placement axis: its own ablation row and factor, never mixed with the centred run.
        self.assertIn(("ssvdag", "low-corner"), {(r["structure"], r["placement"]) for r in ab})
        placed = next(v["ratio"] for v in f["root placement: SSVDAG low-corner / centred bytes"]
                      if v["scene"] == "sibenik" and v["resolution"] == 2048)
        self.assertAlmostEqual(placed, 1.02, places=4)

    def test_trace(self):
        t = {r["structure"]: r for r in self.summary["trace"] if r["resolution"] == 2048}
        self.assertAlmostEqual(t["ssvdag"]["time_over_svdag"], 1.2)
        self.assertAlmostEqual(t["ussvdag"]["time_over_svdag"], 1.05)
        self.assertIn("| sibenik | 2K | overview | cpu | 256x144 | 100 | 95.2 | 83.3 | 1.050 | 1.200 | - | 2.000 |",
                      self.md)
        pf = {r["view"]: r for r in self.summary["paper_fps"]}
        self.assertAlmostEqual(pf["overview"]["ssvdag_over_svdag_time"], 87 / 74)

    def test_accuracy(self):
        acc = self.summary["accuracy"]
        self.assertEqual(len(acc), 2)
        self.assertAlmostEqual(acc[0]["depth_error_voxels_p99"], 1.4)
        self.assertAlmostEqual(acc[0]["voxel_over_mesh_time"], 0.012 / 0.004)

    def test_bench(self):
        self.assertIn("BM_Reduce/9", self.md)
        self.assertIn("svo_nodes 32,000,000", self.md)
        self.assertEqual(len(self.summary["bench"]["benchmarks"]), 2)

    @unittest.skipUnless(HAVE_MPL, "matplotlib is not installed (Debian: python3-matplotlib)")
    def test_plots(self):
        for name in ("mib_vs_resolution_sibenik.png", "bpv_vs_resolution_sibenik.png",
                     "mib_vs_resolution_conference.png", "build_time_vs_voxels.png",
                     "accuracy_by_scene.png"):
            path = os.path.join(self.out, name)
            self.assertTrue(os.path.isfile(path), name)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            self.assertIn(f"]({name})", self.md)


    def test_table_files(self):
        import csv
        for name in ("table1", "table2", "headline"):
            self.assertIn(f"{name}.csv", self.summary["files"])
            with open(os.path.join(self.out, f"{name}.csv")) as f:
                rows = list(csv.DictReader(f))
            with open(os.path.join(self.out, f"{name}.tex")) as f:
                tex = f.read()
            self.assertTrue(rows, name)
            self.assertEqual({r["git_revision"] for r in rows}, {"ce77273e3066-dirty"})
            self.assertTrue(all(r["machine"].startswith("vm (AMD EPYC") for r in rows))
            for cmd in (r"\begin{tabular}", r"\toprule", r"\midrule", r"\bottomrule", r"\caption{",
                        "revision ce77273e3066-dirty"):
                self.assertIn(cmd, tex, name)
            self.assertEqual(tex.count(r"\begin{table*}"), tex.count(r"\end{table*}"))
            self.assertIn(f"[`{name}.csv`]({name}.csv)", self.md)
        with open(os.path.join(self.out, "table1.csv")) as f:
            t1 = list(csv.DictReader(f))
        self.assertEqual(len(t1), len(self.summary["table1"]))
        # One number format per column: the same number of decimals in every cell.
        for col in ("voxels_M", "svdag_to_ssvdag_s_exact", "mesh_to_structures_s", "peak_rss_MiB"):
            decimals = {len(r[col].split(".")[1]) if "." in r[col] else 0 for r in t1 if r[col]}
            self.assertEqual(len(decimals), 1, col)
        with open(os.path.join(self.out, "table2.csv")) as f:
            t2 = list(csv.DictReader(f))
        self.assertEqual(len(t2), len(self.summary["table2"][0]["rows"]))
        sib = next(r for r in t2 if r["scene"] == "sibenik" and r["structure"] == "SSVDAG")
        self.assertAlmostEqual(float(sib["MiB_2K"]), core("sibenik_L11_exact.json")["structures"]["ssvdag"]["mib"],
                               places=2)

    def test_shards_merge_to_the_unsharded_report(self):
        # Records of whole (scene, level) groups split over two shard folders, as `--shard` writes them.
        with tempfile.TemporaryDirectory() as t:
            groups = sorted({(r["config"]["scene"], r["config"]["levels"]) for r in self.records})
            shard = {g: i % 2 for i, g in enumerate(groups)}
            for i in (0, 1):
                write_records(os.path.join(t, f"s{i}"), [r for r in self.records
                                                         if shard[(r["config"]["scene"], r["config"]["levels"])] == i])
            write_records(os.path.join(t, "all"), self.records)
            run_report(os.path.join(t, "all"), "--out", os.path.join(t, "one"), "--no-bench")
            run_report(os.path.join(t, "s0"), os.path.join(t, "s1"), "--out", os.path.join(t, "merged"), "--no-bench")
            for name in ("table1.csv", "table2.csv", "headline.csv", "table1.tex", "table2.tex"):
                with open(os.path.join(t, "one", name)) as f, open(os.path.join(t, "merged", name)) as g:
                    self.assertEqual(f.read(), g.read(), name)
            with open(os.path.join(t, "one", "summary.json")) as f, open(os.path.join(t, "merged", "summary.json")) as g:
                a, b = json.load(f), json.load(g)
            for k in ("table1", "table2", "ratios", "ablation", "paper_cells", "headline"):
                self.assertEqual(a[k], b[k], k)


def paper_json():
    with open(os.path.join(HERE, "paper_tables.json")) as f:
        return json.load(f)


class CrytekSponzaTest(unittest.TestCase):
    """Records of the paper's scene in every variant: symvox matching with the paper's leaf sizes,
    exact with the paper's, exact with all 4^3 leaves; leaf_size in the config, in the structure
    object, or absent (= 4). Sizes are the paper's cells times a known factor per variant."""
    VARIANTS = [  # structure, matching, leaf, where leaf_size is recorded, factor on the paper's cell
        ("svo", "identity", None, None, 1.05),
        ("svdag", "identity", 2, "config", 1.01),
        ("svdag", "identity", 4, "structure", 0.68),
        ("esvdag", "identity", 4, None, 0.99),
        ("ussvdag", "symvox", 2, "config", 1.0),
        ("ussvdag", "exact", 2, "config", 0.97),
        ("ussvdag", "exact", 4, "structure", 0.72),
        ("ssvdag", "symvox", 4, "config", 1.02),
        ("ssvdag", "exact", 4, None, 0.95),
    ]

    @classmethod
    def setUpClass(cls):
        cls.paper = paper_json()
        mem = {(r["structure"].lower(), r["resolution_voxels"]): r for r in cls.paper["table2_memory"]
               if r["scene"] == "Crytek Sponza"}
        t1 = {r["resolution_voxels"]: r for r in cls.paper["table1_build"] if r["scene"] == "Crytek Sponza"}
        machine = {"hostname": "box", "cpu": "Test CPU", "hardware_threads": 8, "memory_bytes": 2**34, "os": "Linux"}
        recs = []
        cls.expect = {}
        for levels in (11, 12):
            res = 2 ** levels
            voxels = int(t1[res]["nonempty_voxels_millions"] * 1e6 * 1.02)
            for i, (s, m, leaf, where, factor) in enumerate(cls.VARIANTS):
                p = mem[(s, res)]
                nbytes = int(p["memory_MiB"] * factor * 2**20)
                config = {"scene": "crytek-sponza/crytek-sponza.obj.gz", "levels": levels, "resolution": res,
                          "structure": s, "matching": m, "ordering": "refs" if s in ("esvdag", "ssvdag") else None,
                          "pointer_compaction": True, "trace": None}
                st = {"nodes": int(p["nodes_millions"] * 1e6 * factor), "bytes": nbytes, "mib": nbytes / 2**20,
                      "bits_per_voxel": 8 * nbytes / voxels}
                if where == "config":
                    config["leaf_size"] = leaf
                elif where == "structure":
                    st["leaf_size"] = leaf
                symvox = m == "symvox"
                timings = ({"read": 0.0, "voxelize": 0.2 * levels, "reduce": 0.15 * levels, "encode": 0.03 * i}
                           if symvox else
                           {"read": 0.5, "voxelize": 0.1 * levels, "reduce": 0.2 * levels, "encode": 0.01 * (i + 1)})
                timings["total"] = sum(timings.values())
                recs.append(make_record(config, "paper", tool={"name": "ssvdag", "version": "0.1.0",
                                                               "git_revision": "abcdef123456"},
                                        machine=machine, voxels=voxels, structure=st,
                                        build={"timings_s": timings, "voxelization_from_cache": symvox,
                                               "peak_rss_bytes": (100 + i) * 2**20 * levels,
                                               "peak_rss_scope": "group"}))
                cls.expect[(s, m, leaf, res)] = (nbytes, factor)
        # A second scene for the averages: 2K only, exact matching, paper leaves.
        for s, leaf, q in (("svdag", 2, 1.0), ("ussvdag", 2, 0.8), ("ssvdag", 4, 0.5)):
            recs.append(make_record({"scene": "sibenik/sibenik.obj", "levels": 11, "resolution": 2048, "structure": s,
                                     "matching": "exact" if s != "svdag" else "identity", "leaf_size": leaf,
                                     "ordering": "refs" if s == "ssvdag" else None, "pointer_compaction": True,
                                     "trace": None}, "paper", voxels=10**7,
                                    structure={"nodes": 10**5, "bytes": int(2**22 * q)},
                                    tool={"git_revision": "abcdef123456"}, machine=machine))
        cls.recs = recs
        cls.tmp = tempfile.TemporaryDirectory()
        write_records(cls.tmp.name, recs)
        run_report(cls.tmp.name, "--no-bench")
        with open(os.path.join(cls.tmp.name, "report.md")) as f:
            cls.md = f.read()
        with open(os.path.join(cls.tmp.name, "summary.json")) as f:
            cls.summary = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_variants_labelled(self):
        self.assertEqual([t["variant"] for t in self.summary["table2"]],
                         ["symvox_paper_leaves", "exact_paper_leaves", "exact_all4_leaves"])
        self.assertIn("paper leaves: SVDAG/USSVDAG 2^3, ESVDAG/SSVDAG 4^3", self.md)
        self.assertIn("exact matching; all 4^3 leaves", self.md)
        self.assertIn("symvox matching; paper leaves", self.md)

    def test_table2_cells_per_variant(self):
        t2 = {t["variant"]: {(r["scene"], r["structure"]): r for r in t["rows"]} for t in self.summary["table2"]}
        for variant, picks in (("symvox_paper_leaves", {"SVDAG": ("svdag", "identity", 2),
                                                        "USSVDAG": ("ussvdag", "symvox", 2),
                                                        "SSVDAG": ("ssvdag", "symvox", 4)}),
                               ("exact_paper_leaves", {"SVDAG": ("svdag", "identity", 2),
                                                       "USSVDAG": ("ussvdag", "exact", 2),
                                                       "SSVDAG": ("ssvdag", "exact", 4)}),
                               ("exact_all4_leaves", {"SVDAG": ("svdag", "identity", 4),
                                                      "USSVDAG": ("ussvdag", "exact", 4),
                                                      "ESVDAG": ("esvdag", "identity", 4),
                                                      "SVO": ("svo", "identity", None)})):
            for name, (s, m, leaf) in picks.items():
                for res in (2048, 4096):
                    got = t2[variant][("crytek-sponza", name)][f"MiB_{res // 1024}K"]
                    self.assertAlmostEqual(got, self.expect[(s, m, leaf, res)][0] / 2**20, msg=(variant, name, res))

    def test_paper_cells_beside_ours(self):
        pc = next(t for t in self.summary["paper_cells"] if "crytek" in t["table"])["rows"]
        self.assertEqual(len(pc), 3 * 5 * 2)
        mem = {(r["structure"], r["resolution_voxels"]): r for r in self.paper["table2_memory"]
               if r["scene"] == "Crytek Sponza"}
        for variant, s, m, leaf in (("symvox, paper leaves", "ssvdag", "symvox", 4),
                                    ("exact, paper leaves", "ussvdag", "exact", 2),
                                    ("exact, all 4^3 leaves", "svdag", "identity", 4)):
            for res in (2048, 4096):
                row = next(r for r in pc if r["variant"] == variant and r["structure"] == s.upper()
                           and r["resolution_voxels"] == res)
                p = mem[(s.upper(), res)]
                nbytes, factor = self.expect[(s, m, leaf, res)]
                self.assertEqual(row["paper_MiB"], p["memory_MiB"])
                self.assertEqual(row["paper_nodes_M"], p["nodes_millions"])
                self.assertAlmostEqual(row["MiB_ratio"], nbytes / 2**20 / p["memory_MiB"])
                self.assertAlmostEqual(row["MiB_ratio"], factor, places=4)
                self.assertIn(f"| {variant} | {s.upper()} | {res // 1024}K | ", self.md)
        self.assertIn("### Crytek Sponza: the paper's Table 2 beside ours (`crytek-sponza`)", self.md)
        self.assertIn("paper_cells_crytek_sponza.tex", self.summary["files"])
        with open(os.path.join(self.tmp.name, "paper_cells_crytek_sponza.tex")) as f:
            tex = f.read()
        self.assertIn(r"\multicolumn{3}{c}{MiB}", tex)
        self.assertIn("symvox, paper leaves", tex)
        self.assertIn("Paper resolutions with no record of ours: 8K^3, 16K^3, 32K^3, 64K^3.", self.md)

    def test_table1_beside_the_paper(self):
        t1 = {(r["scene"], r["resolution_voxels"]): r for r in self.summary["table1"]}
        self.assertEqual(len(t1), 3)
        paper = {r["resolution_voxels"]: r for r in self.paper["table1_build"] if r["scene"] == "Crytek Sponza"}
        by = {(r["config"]["structure"], r["config"]["matching"], r["config"]["levels"]): r for r in self.recs
              if r["config"]["scene"].startswith("crytek")}
        for levels in (11, 12):
            res = 2 ** levels
            row = t1[("crytek-sponza", res)]
            for m in ("symvox", "exact"):
                t = by[("ssvdag", m, levels)]["build"]["timings_s"]
                self.assertAlmostEqual(row[f"svdag_to_ssvdag_s_{m}"], t["reduce"] + t["encode"])
                self.assertAlmostEqual(row[f"paper_ratio_{m}"], (t["reduce"] + t["encode"]) /
                                       paper[res]["svdag_to_ssvdag_seconds"])
            self.assertEqual(row["paper_s"], paper[res]["svdag_to_ssvdag_seconds"])
            self.assertAlmostEqual(row["voxels_ratio"], by[("svo", "identity", levels)]["voxels"] / 1e6 /
                                   paper[res]["nonempty_voxels_millions"])
            self.assertFalse(row["reduction_shared_symvox"])
            self.assertTrue(row["reduction_shared_exact"])
            # mesh -> structures: the pass that read the mesh plus one encode per default structure.
            mesh = by[("svo", "identity", levels)]["build"]["timings_s"]
            chosen = [by[k]["build"]["timings_s"]["encode"] for k in
                      (("svo", "identity", levels), ("svdag", "identity", levels), ("esvdag", "identity", levels),
                       ("ussvdag", "exact", levels), ("ssvdag", "exact", levels))
                      if k[:2] != ("svdag", "identity") and k[:2] != ("ussvdag", "exact")]
            leaf2 = [r["build"]["timings_s"]["encode"] for r in self.recs if r["config"]["levels"] == levels
                     and r["config"]["scene"].startswith("crytek") and r["config"].get("leaf_size") == 2
                     and r["config"]["matching"] != "symvox"]
            self.assertAlmostEqual(row["mesh_to_structures_s"],
                                   mesh["read"] + mesh["voxelize"] + mesh["reduce"] + sum(chosen) + sum(leaf2))
            self.assertEqual(row["structures"], 5)
            self.assertAlmostEqual(row["peak_rss_MiB"], max(r["build"]["peak_rss_bytes"] for r in self.recs
                                                            if r["config"]["levels"] == levels and "build" in r
                                                            and r["config"]["scene"].startswith("crytek")) / 2**20)
        self.assertIn("SVDAG->SSVDAG s (symvox)", self.md)
        self.assertIn("s ours/paper (symvox)", self.md)
        self.assertIn("Records: revision abcdef123456; machine box (Test CPU, 8 threads, 16.0 GiB).", self.md)
        self.assertIn("(the peak of that (scene, level) group's builds)", self.md)

    def test_headline_averages(self):
        hl = self.summary["headline"]
        h = self.paper["headline"]
        ex = [r for r in hl if r["variant"] == "exact, paper leaves"]
        self.assertEqual([r["resolution"] for r in ex], ["4K", "2K"])  # largest present, largest common
        e = self.expect
        cry = {res: (e[("ssvdag", "exact", 4, res)][0] / e[("svdag", "identity", 2, res)][0],
                     e[("ussvdag", "exact", 2, res)][0] / e[("svdag", "identity", 2, res)][0]) for res in (2048, 4096)}
        self.assertEqual(ex[0]["scenes"], 1)
        self.assertAlmostEqual(ex[0]["ssvdag_pct"], 100 * cry[4096][0])
        self.assertEqual(ex[1]["scenes"], 2)
        sib = {r["config"]["structure"]: r["structure"]["bytes"] for r in self.recs
               if r["config"]["scene"].startswith("sibenik")}
        self.assertAlmostEqual(ex[1]["ssvdag_pct"], 100 * (cry[2048][0] + sib["ssvdag"] / sib["svdag"]) / 2)
        self.assertAlmostEqual(ex[1]["ussvdag_pct"], 100 * (cry[2048][1] + sib["ussvdag"] / sib["svdag"]) / 2)
        for r in hl:
            self.assertAlmostEqual(r["paper_ssvdag_pct"], 100 * h["ssvdag_over_svdag"])
            self.assertAlmostEqual(r["paper_ussvdag_pct"], 100 * h["ussvdag_over_svdag"])
        self.assertIn(f"| {100 * h['ssvdag_over_svdag']:.1f} |", self.md)

    def test_leaf_ablation_factor(self):
        f = {x["factor"]: x["values"] for x in self.summary["ablation_factors"]}
        v = next(x["ratio"] for x in f["leaf grouping: SVDAG 4^3 / 2^3 leaves bytes"]
                 if x["scene"] == "crytek-sponza" and x["resolution"] == 2048)
        e = self.expect
        self.assertAlmostEqual(v, e[("svdag", "identity", 4, 2048)][0] / e[("svdag", "identity", 2, 2048)][0])
        self.assertIn("matching: SSVDAG exact / symvox nodes", f)


class RobustnessTest(unittest.TestCase):
    def test_minimal_records(self):
        with tempfile.TemporaryDirectory() as t:
            recs = [{"schema_version": 1, "kind": "sweep_run", "run_id": "0000000000000001",
                     "config": {"scene": "proc:plant"}},
                    {"schema_version": 1, "run_id": "0000000000000002",
                     "config": {"scene": "proc:plant", "levels": 8, "structure": "ssvdag", "trace": {"backend": "gl"}},
                     "structure": {"bytes": 1000}, "voxels": 0, "build": {"timings_s": {"total": "n/a"}},
                     "trace": {"fps": None}, "accuracy": {"depth_error_voxels": None}, "reference_storage": [1]},
                    {"schema_version": 1, "config": None, "structure": None, "build": None, "trace": "x"}]
            write_records(t, recs, ["a.json", "b.json", "c.json"])
            run_report(t, "--no-bench")
            with open(os.path.join(t, "report.md")) as f:
                md = f.read()
            self.assertIn("## What the records did not have", md)
            self.assertIn("build.timings_s", md)
            self.assertIn("SVDAG baseline for proc:plant 256", md)
            self.assertTrue(os.path.isfile(os.path.join(t, "summary.json")))

    def test_per_structure_encode_timings(self):
        # Each structure's encoding timed on its own, a second build from cached voxels.
        with tempfile.TemporaryDirectory() as t:
            recs = []
            for s, enc, from_cache in (("svdag", 0.05, False), ("ssvdag", 0.12, False), ("ussvdag", 0.07, True)):
                read, vox = (0.0, 0.02) if from_cache else (0.3, 0.5)
                recs.append(make_record(
                    {"scene": "proc:statue", "levels": 9, "resolution": 512, "structure": s,
                     "matching": "identity" if s == "svdag" else "paper", "ordering": "refs" if s == "ssvdag" else None,
                     "pointer_compaction": True, "trace": None}, "ci",
                    voxels=1000000, structure={"nodes": 1000, "bytes": 20000 if s == "svdag" else 9000},
                    build={"cached": False, "voxelization_from_cache": from_cache, "verified_lossless": True,
                           "timings_s": {"read": read, "voxelize": vox, "reduce": 0.4, "encode": enc,
                                         "total": read + vox + 0.4 + enc},
                           "peak_rss_bytes": 5e7, "threads": 2, "calibration_s": 0.25}))
            write_records(t, recs)
            run_report(t, "--no-bench")
            with open(os.path.join(t, "report.md")) as f:
                md = f.read()
            with open(os.path.join(t, "summary.json")) as f:
                summary = json.load(f)
            self.assertEqual(len(summary["builds"]), 3)
            self.assertEqual(len(summary["table1"]), 1)
            self.assertIn("voxels from cache", md)
            self.assertIn("| verified lossless | 3 of 3 records say so |", md)
            # One number format per column: decimals from the column's smallest value.
            self.assertIn("| proc:statue | 512 | 1.00 | ssvdag (paper) | no | 0.300 | 0.5000 | 0.400 | 0.1200 | 1.320 |",
                          md)

    def test_bench_of_another_run_is_left_out(self):
        with tempfile.TemporaryDirectory() as t:
            rec = make_record({"scene": "proc:plant", "levels": 8, "structure": "svdag"}, "ci",
                              tool={"git_revision": "1234567890ab"}, structure={"bytes": 100, "nodes": 3},
                              voxels=10)
            write_records(t, [rec])
            for ctx, why in (({"git_revision": "1234567890ab", "ssvdag_build": "debug"}, "not built for release"),
                             ({"git_revision": "1234567890ab"}, "not recorded"),
                             ({"git_revision": "ffffffffffff", "ssvdag_build": "release"}, "revision ffffffffffff")):
                bench = os.path.join(t, "bench.json")
                with open(bench, "w") as f:
                    json.dump({"context": ctx, "benchmarks": [{"name": "BM_X", "real_time": 1, "time_unit": "ns"}]}, f)
                run_report(t, "--bench", bench)
                with open(os.path.join(t, "report.md")) as f:
                    md = f.read()
                self.assertIn("Left out: `" + bench, md)
                self.assertIn(why, md)
                self.assertNotIn("BM_X", md)

    def test_intervals_and_paired_ratios(self):
        # Interleaved frames: SSVDAG 1.2x SVDAG's in every round (significant), USSVDAG within
        # noise of it (not significant); three timed builds.
        with tempfile.TemporaryDirectory() as t:
            svdag = [0.0100, 0.0102, 0.0099, 0.0101, 0.0100, 0.0098, 0.0103]
            noise = [1.01, 0.99, 1.0, 1.02, 0.98, 1.01, 0.99]
            frames = {"svdag": svdag, "ssvdag": [1.2 * x for x in svdag],
                      "ussvdag": [x * q for x, q in zip(svdag, noise)]}
            trace_cfg = {"backend": "cpu", "camera": "overview", "width": 64, "height": 36, "frames": 7, "shadows": True}
            recs = []
            for s in ("svdag", "ssvdag", "ussvdag"):
                cfg = {"scene": "proc:plant", "levels": 8, "structure": s, "trace": trace_cfg,
                       "leaf_size": 2 if s != "ssvdag" else None}
                recs.append(make_record(cfg, "ci", tool={"git_revision": "1234567890ab"}, voxels=1000,
                                        structure={"bytes": 100, "nodes": 3},
                                        build={"timings_s": {"total": 1.0}, "calibration_s": 0.5,
                                               "timings_raw_s": {"total": [1.1, 1.0, 0.9]},
                                               "repeats": {"timed_builds": 3, "warmup": True}},
                                        trace={"backend": "cpu", "frame_seconds": frames[s],
                                               "median_frame_seconds": sorted(frames[s])[3]}))
            ids = [r["run_id"] for r in recs]
            for i, r in enumerate(recs):
                r["trace"]["interleaved"] = {"runs": ids, "position": i}
            write_records(t, recs)
            run_report(t, "--no-bench")
            with open(os.path.join(t, "summary.json")) as f:
                summary = json.load(f)
            with open(os.path.join(t, "report.md")) as f:
                md = f.read()
            tr = {r["structure"]: r for r in summary["trace"]}
            self.assertAlmostEqual(tr["ssvdag"]["time_over_svdag"], 1.2)
            self.assertTrue(tr["ssvdag"]["paired_with_svdag"])
            self.assertAlmostEqual(tr["ussvdag"]["time_over_svdag"], 1.0)
            if report_stats.HAVE_SCIPY:
                self.assertTrue(tr["ssvdag"]["time_over_svdag_significant"])
                self.assertFalse(tr["ussvdag"]["time_over_svdag_significant"])
                lo, hi = tr["ussvdag"]["time_over_svdag_ci95"]
                self.assertLessEqual(lo, 1.0)
                self.assertGreaterEqual(hi, 1.0)
                self.assertIn("1.000 n.s.", md)
                lo, hi = tr["svdag"]["frame_seconds_ci95"]
                self.assertTrue(min(svdag) <= lo <= 0.0100 <= hi <= max(svdag))
                self.assertEqual(summary["builds"][0]["total_ci95_s"], [0.9, 1.1])
            self.assertIn("Records: revision 1234567890ab; machine", md)

    def test_no_records(self):
        with tempfile.TemporaryDirectory() as t:
            os.makedirs(os.path.join(t, "empty", "records"))
            write_records(os.path.join(t, "junk"), ["{not json"], ["a.json"])
            for d in ("nothing", "empty", "junk"):
                out = os.path.join(t, "out-" + d)
                p = subprocess.run([sys.executable, REPORT, os.path.join(t, d), "--out", out, "--no-bench"],
                                   capture_output=True, text=True)
                self.assertEqual(p.returncode, 3, d)
                self.assertIn("error: no usable sweep records", p.stderr)
                self.assertFalse(os.path.exists(os.path.join(out, "report.md")), d)

    def test_paper_scene_beside_ours(self):
        with tempfile.TemporaryDirectory() as t:
            recs = []
            for s, nodes, nbytes in (("svdag", 180000, 4000000), ("ssvdag", 120000, 1500000)):
                recs.append(make_record({"scene": "lucy/lucy.ply", "levels": 11, "resolution": 2048, "structure": s,
                                         "matching": "exact" if s == "ssvdag" else "identity",
                                         "ordering": "refs" if s == "ssvdag" else None,
                                         "pointer_compaction": True, "trace": None}, "lucy",
                                        voxels=6000000, structure={"nodes": nodes, "bytes": nbytes},
                                        build={"timings_s": {"total": 3.0}}))
            write_records(t, recs)
            run_report(t, "--no-bench")
            with open(os.path.join(t, "report.md")) as f:
                md = f.read()
            self.assertIn("`lucy` = Lucy", md)
            self.assertIn("### Lucy: the paper's Table 2 beside ours (`lucy`)", md)
            self.assertIn("| exact, all 4^3 leaves | SVDAG | 2K | 0.200 | 0.180 | 0.900 | 4.00 | 3.81 | 0.954 |", md)
            self.assertIn("paper SVDAG->SSVDAG s", md)

    def test_paper_tables_up_to_date(self):
        paper_dir = os.path.join(ROOT, "..", "shared", "paper")
        if not os.path.isdir(paper_dir):
            self.skipTest(f"{paper_dir} not present")
        with tempfile.TemporaryDirectory() as t:
            out = os.path.join(t, "p.json")
            subprocess.run([sys.executable, os.path.join(HERE, "paper_tables_from_csv.py"), "--paper-dir", paper_dir,
                            "--out", out], check=True, capture_output=True)
            with open(out) as f, open(os.path.join(HERE, "paper_tables.json")) as g:
                self.assertEqual(json.load(f), json.load(g))


if __name__ == "__main__":
    unittest.main()
