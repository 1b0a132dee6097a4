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
                                  ("esvdag", {"pointer_compaction": False}, 1.3)):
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
                             "library_build_type": "release", "git_revision": "abc"},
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
        row = next(r for r in self.summary["table1"] if r["scene"] == "sibenik" and r["resolution"] == 2048
                   and "ssvdag" in r["structures"])
        self.assertEqual(row["voxels"], b["voxels"])
        self.assertAlmostEqual(row["timings_s"]["total"], b["timings_s"]["total"])
        self.assertAlmostEqual(row["throughput_voxels_per_s"], b["voxels"] / b["timings_s"]["total"])
        self.assertAlmostEqual(row["voxels_per_calibration"], 0.5 * b["voxels"] / b["timings_s"]["total"])
        # The exact and the paper-matching build of sibenik 2K are two builds (two rows).
        rows = [r for r in self.summary["table1"] if r["scene"] == "sibenik" and r["resolution"] == 2048]
        self.assertEqual(len(rows), 2)
        self.assertIn("| sibenik | 2K | 21.2 | ", self.md)
        self.assertIn("Mvoxels per calibration", self.md)

    def test_table2_and_ratios(self):
        b = core("sibenik_L11_exact.json")["structures"]
        q = next(r for r in self.summary["ratios"] if r["scene"] == "sibenik" and r["resolution"] == 2048)
        self.assertAlmostEqual(q["ssvdag_over_svdag"], b["ssvdag"]["bytes"] / b["svdag"]["bytes"])
        self.assertAlmostEqual(q["ussvdag_over_svdag"], b["ussvdag"]["bytes"] / b["svdag"]["bytes"])
        self.assertIn("| sibenik | 2K | 1.80 | 0.724 | 0.482 | 0.316 | 0.442 |", self.md)
        self.assertIn("### sibenik", self.md)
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
                     "depth_error_vs_trace_time.png"):
            path = os.path.join(self.out, name)
            self.assertTrue(os.path.isfile(path), name)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            self.assertIn(f"]({name})", self.md)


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
            self.assertEqual(len(summary["table1"]), 3)
            self.assertIn("voxels from cache", md)
            self.assertIn("| verified lossless | 3 of 3 records say so |", md)
            self.assertIn("| proc:statue | 512 | 1.00 | ssvdag (paper) | no | 0.30 | 0.50 | 0.40 | 0.12 | 1.32 |", md)

    def test_no_records(self):
        with tempfile.TemporaryDirectory() as t:
            p = run_report(os.path.join(t, "nothing"), "--out", t, "--no-bench")
            self.assertIn("no records/ folder", p.stderr)
            with open(os.path.join(t, "report.md")) as f:
                md = f.read()
            self.assertIn("No usable records.", md)
            self.assertIn("### Reference: the paper's Table 2 ratios", md)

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
            self.assertIn("| paper Lucy SVDAG | 0.200 | 4.00 |", md)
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
