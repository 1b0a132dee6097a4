#!/usr/bin/env python3
"""Tests of experiments/translation_potential.py: its transforms follow cube48's
convention, shifted copies merge and only they do, and on a real cube48 file (built by
SSVDAG_EXE when set) its decoding reproduces cube48's node counts.

    SSVDAG_EXE=build/ssvdag python3 experiments/test_translation_potential.py
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
import contextlib
import io

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import translation_potential as tp  # noqa: E402


def grid(n, *voxels):
    g = np.zeros((1, n, n, n), bool)
    for x, y, z in voxels:
        g[0, x, y, z] = True
    return g


class Transforms(unittest.TestCase):
    def test_point_convention(self):
        # t = 8p + r with p = 3 (perm (1, 2, 0)), r = 5: y = (x1, x2, x0) = (0, 2, 1), then
        # axes 0 and 2 mirrored in a cube of side 4: (3, 2, 2).
        out = tp.transform(grid(4, (1, 0, 2)), 8 * 3 + 5)
        self.assertEqual([tuple(v) for v in np.argwhere(out[0])], [(3, 2, 2)])

    def test_all_48_distinct(self):
        g = grid(4, (0, 0, 0), (1, 0, 0), (1, 2, 0), (1, 2, 3))  # no symmetry of its own
        rows = {tp.rows(np.ascontiguousarray(tp.transform(g, t))).tobytes() for t in range(48)}
        self.assertEqual(len(rows), 48)

    def test_brick_bits(self):
        # Bit 8 s + v: slot s = (x>>1 | y>>1 << 1 | z>>1 << 2), voxel v of that 2^3 grid.
        g = tp.bricks_as_grids(np.array([1 << (8 * 5 + 3)], dtype=np.uint64))
        self.assertEqual([tuple(v) for v in np.argwhere(g[0])], [(3, 1, 2)])


class Matching(unittest.TestCase):
    def test_shift_merges_only_lossless_copies(self):
        a = grid(4, (0, 0, 0), (1, 0, 0))
        b = grid(4, (2, 1, 3), (3, 1, 3))  # a moved by (2, 1, 3)
        c = grid(4, (0, 0, 0), (2, 0, 0))  # a different shape
        r = tp.distinct(np.concatenate([a, b, c]))
        self.assertEqual(r["stored"], 3)
        self.assertEqual(r["distinct_sym48"], 3)
        self.assertEqual(r["distinct_sym48_shift"], 2)

    def test_symmetry_then_shift(self):
        a = grid(8, (0, 0, 0), (0, 1, 0), (1, 0, 0))
        b = tp.transform(grid(8, (3, 3, 4), (3, 4, 4), (4, 3, 4)), 8 * 2 + 6)  # moved, then a symmetry
        r = tp.distinct(np.concatenate([a, np.ascontiguousarray(b)]))
        self.assertEqual(r["distinct_sym48"], 2)
        self.assertEqual(r["distinct_sym48_shift"], 1)


@unittest.skipUnless(os.environ.get("SSVDAG_EXE"), "SSVDAG_EXE not set")
class RealFile(unittest.TestCase):
    def test_decoding_matches_cube48(self):
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([os.environ["SSVDAG_EXE"], "build", "proc:statue", "-L", "8", "--structures",
                            "cube48,cube48pt", "-j1", "-o", d, "-q"], check=True)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):  # exits if the counts differ
                tp.main([os.path.join(d, "cube48.ssv"), "--pt", os.path.join(d, "cube48pt.ssv"), "--json"])
            r = json.loads(out.getvalue())
            npl = json.load(open(os.path.join(d, "build.json")))["structures"]["cube48"]["nodes_per_level"]
            self.assertEqual(r["bricks_4"]["stored"], npl[-2])
            self.assertEqual(r["nodes_8"]["stored"], npl[-3])
            for k in ("bricks_4", "nodes_8"):
                self.assertLessEqual(r[k]["distinct_sym48_shift"], r[k]["distinct_sym48"])
                self.assertGreater(r[k]["distinct_sym48_shift"], 0)
            kept = r["bricks_4_of_kept_8"]
            self.assertLessEqual(kept["stored"], r["bricks_4"]["stored"])
            self.assertLessEqual(kept["distinct_sym48_shift"], kept["stored"])
            c = r["cube48pt"]
            self.assertEqual(c["bytes"], json.load(open(os.path.join(d, "build.json")))["structures"]["cube48pt"]["bytes"])
            self.assertGreaterEqual(c["saved_bytes_estimate"], 0)
            self.assertLess(c["fraction_estimate"], 1.0)
            with self.assertRaisesRegex(ValueError, "not a cube48pt"):
                tp.read_cube48pt_bits(os.path.join(d, "cube48.ssv"), r["levels"])

    def test_not_cube48(self):
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([os.environ["SSVDAG_EXE"], "build", "proc:statue", "-L", "6", "--structures", "svdag",
                            "-j1", "-o", d, "-q"], check=True)
            with self.assertRaisesRegex(ValueError, "not cube48"):
                tp.read_cube48(os.path.join(d, "svdag.ssv"))


if __name__ == "__main__":
    unittest.main()
