#!/usr/bin/env python3
"""Tests of experiments/ci_check.py on a real CI run: the committed baseline records
(results/baseline/ci, `build/ssvdag sweep experiments/ci.json`). The run compared with
itself passes, and so does the run with every stage slowed by calibration drift between
machines; with the recorded times of any single stage doubled (each stage in turn:
voxelize, reduce per matching, encode per format, trace per format) it fails, naming that
stage and no other; with every stage doubled, it fails on the run's machine factor.

    python3 experiments/test_ci_check.py
"""
import copy
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import ci_check  # noqa: E402

# CI_CHECK_RECORDS: another run's folder (holding records/) to test on.
BASELINE = os.environ.get("CI_CHECK_RECORDS") or os.path.join(os.path.dirname(HERE), "results", "baseline", "ci")
BUILD_FIELDS = ("timings_s", "timings_raw_s", "cpu_s", "cpu_raw_s")
TRACE_FIELDS = ("frame_seconds", "frame_cpu_seconds", "warmup_frame_seconds", "median_frame_seconds")


def scale(d, key, f):
    """d[key] (a number or a list of numbers) times f, where present."""
    if isinstance(d, dict) and d.get(key) is not None:
        d[key] = [x * f for x in d[key]] if isinstance(d[key], list) else d[key] * f


def slow_down(recs, fig, f=2.0):
    """A copy of recs with every recorded time of one stage figure times f, as a slowdown of
    that stage's code would record them (wall and CPU, medians and raw repeats)."""
    out = copy.deepcopy(recs)
    for r in out.values():
        c, b = r["config"], r.get("build") or {}
        if fig[0] == "trace":
            t = r.get("trace")
            if t and c["structure"] == fig[1] and c["trace"]["backend"] == fig[2]:
                for k in TRACE_FIELDS:
                    scale(t, k, f)
            continue
        if b.get("cached"):
            continue
        hit = (fig[0] == "voxelize" and not b.get("voxelization_from_cache")) or \
              (fig[0] == "reduce" and ci_check.pass_matching(c) == fig[1]) or \
              (fig[0] == "encode" and c["structure"] == fig[1])
        if hit:
            for k in BUILD_FIELDS:
                scale(b.get(k), fig[0], f)
    return out


def timed(figs):
    """The stage figures long enough to be judged (ci_check.MIN_STAGE_S)."""
    return [f for f, v in figs.items() if v[3]]


class CiCheckTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.base = ci_check.load(BASELINE)

    def check(self, new):
        lines = []
        return ci_check.check(self.base, new, ci_check.TOLERANCE, out=lines.append), "\n".join(lines)

    def test_the_baseline_is_a_real_ci_run(self):
        self.assertGreater(len(self.base), 50)
        figs, cpu = ci_check.stage_figures(self.base, self.base)
        stages = {f[0] for f in figs}
        self.assertEqual(stages, {"voxelize", "reduce", "encode", "trace"})
        self.assertEqual({f[1] for f in figs if f[0] == "reduce"}, {"exact", "paper"})
        formats = {f[1] for f in figs if f[0] == "encode"}
        self.assertTrue({"svo", "svdag", "esvdag", "ussvdag", "ssvdag", "psvo"} <= formats, formats)
        self.assertEqual({f[1] for f in figs if f[0] == "trace"}, {"svdag", "ussvdag", "ssvdag"})

    def test_unchanged_passes(self):
        failures, text = self.check(copy.deepcopy(self.base))
        self.assertEqual(failures, [], text)

    def test_any_single_stage_twice_as_slow_fails(self):
        figs, _ = ci_check.stage_figures(self.base, self.base)
        self.assertGreaterEqual(len(timed(figs)), 10)
        for fig in timed(figs):
            with self.subTest(stage=ci_check.fig_name(fig)):
                failures, text = self.check(slow_down(self.base, fig))
                self.assertEqual(len(failures), 1, text)
                self.assertIn(ci_check.fig_name(fig) + " takes 2.00x", failures[0])

    def test_everything_twice_as_slow_fails(self):
        # A slowdown of code every stage shares: no stage stands out from the others, the
        # machine factor (each stage twice its ratio to the calibration) is what fails.
        figs = ci_check.stage_figures(self.base, self.base)[0]
        new = self.base
        for fig in figs:
            new = slow_down(new, fig)
        failures, text = self.check(new)
        self.assertEqual(len(failures), 1, text)
        self.assertIn("machine factor", failures[0])
        self.assertIn("2.00x", failures[0])

    def test_a_slowdown_of_code_many_stages_share_fails_each_of_them(self):
        # The encoders (finish_encode: half the stages) or the traversal (every trace stage)
        # slow down together and each fails, the other stages still reading the machine.
        figs = sorted(timed(ci_check.stage_figures(self.base, self.base)[0]))
        for kind in ("encode", "trace"):
            shared = [f for f in figs if f[0] == kind]
            self.assertGreaterEqual(len(shared), 3)
            new = self.base
            for fig in shared:
                new = slow_down(new, fig)
            failures, text = self.check(new)
            self.assertEqual(len(failures), len(shared), text)
            for fig, failure in zip(sorted(shared, key=ci_check.fig_name), sorted(failures)):
                self.assertTrue(failure.startswith(ci_check.fig_name(fig) + " takes 2.00x"), text)

    def test_calibration_drift_between_machines_passes(self):
        # What a CI run on another machine recorded with unchanged code: every stage 1.31-1.56x
        # its baseline ratio to the calibration, and 1.3-1.8x on a machine worn by hours of
        # large builds; neither is a slowdown of the code.
        figs = sorted(ci_check.stage_figures(self.base, self.base)[0])
        for lo, hi in ((1.31, 1.56), (1.45, 1.85)):
            new = self.base
            for i, fig in enumerate(figs):
                new = slow_down(new, fig, lo + (hi - lo) * i / (len(figs) - 1))
            failures, text = self.check(new)
            self.assertEqual(failures, [], text)

    def test_a_loaded_machine_passes_and_a_slow_stage_on_it_fails(self):
        # Load inflates every stage's CPU time together (here by 40 %, the calibration not):
        # passes; one stage twice as slow on top of that fails, though its ratio to the
        # baseline alone (2 x 1.4 / 1.4 over the others) is what shows it.
        figs = ci_check.stage_figures(self.base, self.base)[0]
        loaded = self.base
        for fig in figs:
            loaded = slow_down(loaded, fig, 1.4)
        failures, text = self.check(loaded)
        self.assertEqual(failures, [], text)
        for fig in [f for f in figs if f[0] in ("voxelize", "trace")][:2]:
            failures, text = self.check(slow_down(loaded, fig, 2.0))
            self.assertEqual(len(failures), 1, text)
            self.assertIn(ci_check.fig_name(fig), failures[0])

    def test_a_stage_too_short_to_time_is_shown_not_judged(self):
        # The SVO encoder sums to well under MIN_STAGE_S: twice as slow it still is, and
        # passes, shown as too short; a hundred times as slow it is timed, and fails.
        figs = ci_check.stage_figures(self.base, self.base)[0]
        svo = ("encode", "svo")
        self.assertFalse(figs[svo][3], "the SVO encoder is long enough to time now: pick another stage")
        failures, text = self.check(slow_down(self.base, svo, 2.0))
        self.assertEqual(failures, [], text)
        self.assertIn("| encode svo |", text)
        self.assertIn("too short to time", text)
        failures, text = self.check(slow_down(self.base, svo, 100.0))
        self.assertEqual(len(failures), 1, text)
        self.assertIn("encode svo takes 100.00x", failures[0])

    def test_a_faster_stage_passes(self):
        failures, text = self.check(slow_down(self.base, ("voxelize",), 0.5))
        self.assertEqual(failures, [], text)

    def test_a_slower_calibration_hides_nothing_it_should_not(self):
        # Machine twice as slow: every stage and the calibration double, the ratios hold.
        new = copy.deepcopy(self.base)
        for fig in ci_check.stage_figures(self.base, self.base)[0]:
            new = slow_down(new, fig)
        for r in new.values():
            for k in ("calibration_s", "calibration_raw_s", "calibration_cpu_s", "calibration_cpu_raw_s"):
                scale(r["build"], k, 2.0)
        failures, text = self.check(new)
        self.assertEqual(failures, [], text)

    def test_a_changed_count_fails(self):
        new = copy.deepcopy(self.base)
        r = next(iter(new.values()))
        r["structure"]["content_hash"] = "0" * 16
        failures, _ = self.check(new)
        self.assertEqual(len(failures), 1)
        self.assertIn("content_hash changed", failures[0])

    def test_a_missing_run_fails(self):
        new = copy.deepcopy(self.base)
        new.pop(next(iter(new)))
        failures, _ = self.check(new)
        self.assertTrue(any(f.startswith("missing run") for f in failures), failures)


if __name__ == "__main__":
    unittest.main()
