#!/usr/bin/env python3
"""Tests of experiments/ab_embree.py, with a stand-in for `ssvdag accuracy`."""
import json
import os
import stat
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import ab_embree  # noqa: E402
from report_stats import HAVE_SCIPY  # noqa: E402

# Prints one accuracy record whose voxel frames take `ratio` times the Embree frames
# (ratio: 2 for the svdag structure, 3 otherwise, 1.5 x on the third frame), and logs
# its arguments; exits 3 for the camera "broken".
FAKE = r'''#!/usr/bin/env python3
import json, os, sys
a = sys.argv[1:]
with open(os.environ["AB_LOG"], "a") as f:
    f.write(" ".join(a) + "\n")
cam = a[a.index("--camera") + 1]
if cam == "broken":
    sys.stderr.write("no such view\n")
    sys.exit(3)
ratio = 2.0 if a[a.index("--structure") + 1] == "svdag" else 3.0
mesh = [0.1, 0.1, 0.1, 0.1, 0.1]
vox = [ratio * m * (1.5 if i == 2 else 1.0) for i, m in enumerate(mesh)]
print("a table line")
print(json.dumps({"voxel_frame_seconds": vox, "mesh_frame_seconds": mesh, "level": int(a[a.index("-L") + 1]),
                  "tool": {"name": "ssvdag", "git_revision": "fakefakefake"}, "machine": {"hardware_threads": 2}}))
'''


class AbEmbree(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.fake = os.path.join(self.tmp.name, "fake_ssvdag")
        with open(self.fake, "w") as f:
            f.write(FAKE)
        os.chmod(self.fake, os.stat(self.fake).st_mode | stat.S_IEXEC)
        self.log = os.path.join(self.tmp.name, "log")

    def tearDown(self):
        self.tmp.cleanup()

    def run_script(self, *args):
        env = dict(os.environ, AB_LOG=self.log)
        return subprocess.run([sys.executable, os.path.join(HERE, "ab_embree.py"), "--binary", self.fake] + list(args),
                              capture_output=True, text=True, env=env)

    def test_parse_case(self):
        self.assertEqual(ab_embree.parse_case("c=conference/conference.obj.gz:13:ssvdag:center"),
                         ("c", "conference/conference.obj.gz", 13, "ssvdag", "center"))
        # A mesh path with a colon keeps it: the last three fields are split off.
        self.assertEqual(ab_embree.parse_case("x=a:b.obj:11:svdag:top")[1], "a:b.obj")
        for bad in ("conference.obj:11:svdag:center", "c=conference.obj:11,13:svdag:center", "c=m:11:svdag",
                    "c=m:11::center"):
            with self.assertRaises(ValueError):
                ab_embree.parse_case(bad)

    def test_round_is_the_median_of_paired_frame_ratios(self):
        r = ab_embree.round_of({"voxel_frame_seconds": [0.2, 0.9, 0.4], "mesh_frame_seconds": [0.1, 0.3, 0.1]})
        self.assertAlmostEqual(r[0], 3.0)   # ratios 2, 3, 4
        self.assertAlmostEqual(r[1], 0.4)
        self.assertAlmostEqual(r[2], 0.1)
        with self.assertRaises(ValueError):
            ab_embree.round_of({"voxel_frame_seconds": [0.2], "mesh_frame_seconds": [0.1, 0.1]})
        with self.assertRaises(ValueError):
            ab_embree.round_of({"voxel_frame_seconds": [0.2], "mesh_frame_seconds": [0.0]})

    def test_end_to_end(self):
        out_json = os.path.join(self.tmp.name, "rounds.json")
        p = self.run_script("--rounds", "4", "--json", out_json, "a=m.obj:11:svdag:center", "b=m.obj:12:ssvdag:top",
                            "--", "--width", "64", "-j", "1")
        self.assertEqual(p.returncode, 0, p.stderr)
        lines = p.stdout.strip().splitlines()
        self.assertEqual(len([x for x in lines if x.startswith("round ")]), 4)
        self.assertIn("a: voxel / Embree 2.00", p.stdout)
        self.assertIn("b: voxel / Embree 3.00", p.stdout)
        self.assertIn("4 rounds", p.stdout)
        if HAVE_SCIPY:
            self.assertIn("[2.00, 2.00]", p.stdout)   # every round's median is 2
        with open(self.log) as f:
            calls = f.read().splitlines()
        # Every call passes the common options; the order alternates between rounds.
        self.assertEqual(len(calls), 8)
        self.assertTrue(all(c.endswith("--json --width 64 -j 1") for c in calls))
        order = ["--structure svdag " in c for c in calls]
        self.assertEqual(order, [True, False, False, True, True, False, False, True])
        with open(out_json) as f:
            rec = json.load(f)
        self.assertEqual(rec["cases"]["b"]["levels"], 12)
        self.assertEqual(rec["tool"]["git_revision"], "fakefakefake")
        self.assertIn("fakefakefake", lines[0])
        self.assertEqual(rec["machine"]["hardware_threads"], 2)
        self.assertEqual(len(rec["cases"]["a"]["rounds"]), 4)

    def test_a_failing_run_is_an_error(self):
        p = self.run_script("--rounds", "1", "a=m.obj:11:svdag:broken")
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("no such view", p.stderr)

    def test_bad_cases_are_usage_errors(self):
        p = self.run_script("a=m.obj:11:svdag:center", "a=m.obj:12:svdag:center")
        self.assertEqual(p.returncode, 2)
        self.assertIn("distinct", p.stderr)
        p = self.run_script("m.obj:11:svdag:center")
        self.assertEqual(p.returncode, 2)


if __name__ == "__main__":
    unittest.main()
