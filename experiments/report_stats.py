#!/usr/bin/env python3
"""Spread of the sweep report's timings (experiments/report.py), with Debian's numpy and
scipy (python3-numpy, python3-scipy; scripts/setup.sh installs them):

- median_ci: the median of repeated measurements (timed builds, frames) and a 95 %
  percentile-bootstrap confidence interval of it (scipy.stats.bootstrap);
- paired_ratio: the ratio of two structures' times from interleaved frames (frame k of
  each in the same round, on the same rays): the median of the per-round ratios, its 95 %
  bootstrap interval, and whether the interval excludes 1 (a ratio whose interval
  contains 1 is not significant);
- paired: which two trace records were interleaved (RECORD_FORMAT.md, `trace.interleaved`).

Without numpy/scipy the medians are still given and the intervals are None.
"""
import statistics

try:
    import numpy as np
    from scipy import stats as _stats
    HAVE_SCIPY = True
except Exception:  # ImportError, or a broken installation
    HAVE_SCIPY = False

CONFIDENCE = 0.95
RESAMPLES = 2000
MIN_SAMPLES = 3   # fewer repeats than this give no interval


def _clean(xs):
    return [float(x) for x in (xs or []) if isinstance(x, (int, float)) and not isinstance(x, bool) and x == x]


def median_ci(xs):
    """(median, low, high) of the samples; low and high are None below MIN_SAMPLES samples
    or without scipy. The bootstrap is seeded: the same records give the same report."""
    xs = _clean(xs)
    if not xs:
        return None, None, None
    med = statistics.median(xs)
    if len(xs) < MIN_SAMPLES or not HAVE_SCIPY:
        return med, None, None
    if max(xs) == min(xs):
        return med, med, med
    r = _stats.bootstrap((np.asarray(xs),), np.median, confidence_level=CONFIDENCE, n_resamples=RESAMPLES,
                         method="percentile", random_state=0)
    return med, float(r.confidence_interval.low), float(r.confidence_interval.high)


def paired_ratio(a, b):
    """a and b: the per-round times of two interleaved structures (same length). Returns
    (median ratio a/b, low, high, significant) or None where they cannot be paired;
    significant is None where there is no interval."""
    a, b = _clean(a), _clean(b)
    if not a or len(a) != len(b) or not all(b):
        return None
    q = [x / y for x, y in zip(a, b)]
    med, lo, hi = median_ci(q)
    sig = None if lo is None else not (lo <= 1.0 <= hi)
    return med, lo, hi, sig


def interleaved(trace):
    """(tuple of the run ids of one round, position) of a trace record, or None."""
    il = trace.get("interleaved") if isinstance(trace, dict) else None
    if not isinstance(il, dict) or not isinstance(il.get("runs"), list):
        return None
    return tuple(str(x) for x in il["runs"]), il.get("position")


def paired(ta, ida, tb, idb):
    """Whether trace records ta (run ida) and tb (run idb) were traced in the same rounds."""
    ia, ib = interleaved(ta), interleaved(tb)
    return bool(ia and ib and ia[0] == ib[0] and ida in ia[0] and idb in ia[0])


def interval_text(lo, hi, fmt):
    return "-" if lo is None else f"[{fmt(lo)}, {fmt(hi)}]"


def significance_text(sig):
    return {True: "yes", False: "n.s.", None: "-"}[sig]
