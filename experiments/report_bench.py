#!/usr/bin/env python3
"""The Google Benchmark section of the sweep report (experiments/report.py)."""
import json
import os
from collections import OrderedDict

from report_records import ROOT, N, fint, fsig, md_table, num


def bench(rep, path, explicit):
    """The Google Benchmark section of report `rep` (report.py's Report): only from a JSON
    of a Release build of the records' revision, else left out with a note."""
    rep.add("## Google Benchmark", "")
    if path is None:
        rep.add("Skipped (`--no-bench`).", "")
        return
    if not os.path.exists(path):
        rep.add(f"No Google Benchmark JSON at `{os.path.relpath(path, ROOT) if not explicit else path}`.", "")
        rep.note_missing(f"Google Benchmark JSON ({path})")
        return
    try:
        with open(path) as f:
            d = json.load(f)
        if not isinstance(d, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as e:
        rep.warnings.append(f"{path}: unreadable benchmark JSON ({e})")
        rep.add(f"`{path}` could not be read ({e}).", "")
        return
    ctx = d.get("context", {}) if isinstance(d.get("context"), dict) else {}
    revs = sorted({str(r.tool.get("git_revision")) for r in rep.runs if r.tool.get("git_revision")})
    brev, build = ctx.get("git_revision"), ctx.get("ssvdag_build")
    why = None
    if build != "release":
        why = (f"ssvdag was not built for release there (`ssvdag_build`: {build or 'not recorded'}; "
               f"benchmark library build: {ctx.get('library_build_type', '?')})")
    elif brev not in revs:
        why = f"it is of revision {brev or 'unknown'}, these records of {', '.join(revs) or 'an unknown revision'}"
    if why:
        rep.add(f"Left out: `{path}` does not describe this run: {why}. Run `benchmarks/run_benchmarks.sh` "
                 "with a Release build (scripts/setup.sh's default) of the same revision, then the report again.",
                 "")
        rep.note_missing(f"Google Benchmark JSON of a Release build of {', '.join(revs) or 'this revision'}")
        rep.summary["bench"] = OrderedDict(path=path, left_out=why)
        return
    bs = [b for b in d.get("benchmarks", []) if isinstance(b, dict) and b.get("name")]
    agg = [b for b in bs if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"]
    sel = agg or [b for b in bs if b.get("run_type", "iteration") == "iteration"]
    std = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
           "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
           "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}
    rep.add(f"`{path}`: {len(sel)} benchmarks" + (" (medians of repetitions)" if agg else "") +
             f"; {ctx.get('host_name', '?')}, {fint(ctx.get('num_cpus'))} CPUs @ {fint(ctx.get('mhz_per_cpu'))} "
             f"MHz, {ctx.get('date', '?')}, git {ctx.get('git_revision', '?')}, "
             f"ssvdag build {build}, benchmark library build {ctx.get('library_build_type', '?')}.", "")
    rows, out = [], []
    for b in sel:
        counters = OrderedDict((k, num(v)) for k, v in b.items() if k not in std and num(v) is not None)
        unit = b.get("time_unit", "ns")
        to_ms = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}.get(unit)
        rt, ct = num(b.get("real_time")), num(b.get("cpu_time"))
        rows.append([b["name"].replace("|", "\\|"), N(rt * to_ms if rt is not None and to_ms else None),
                     N(ct * to_ms if ct is not None and to_ms else None), fint(b.get("iterations")),
                     ", ".join(f"{k} {fsig(v, 3)}" for k, v in counters.items()) or "-",
                     "error: " + str(b.get("error_message", "")) if b.get("error_occurred") else ""])
        out.append(OrderedDict(name=b["name"], real_time=num(b.get("real_time")), cpu_time=num(b.get("cpu_time")),
                               time_unit=unit, iterations=num(b.get("iterations")), counters=counters,
                               error=b.get("error_message") if b.get("error_occurred") else None))
    rep.add(md_table(["benchmark", "real time ms", "CPU time ms", "iterations", "counters", ""], rows, "lrrrll"), "")
    rep.summary["bench"] = OrderedDict(path=path, context=ctx, benchmarks=out)
