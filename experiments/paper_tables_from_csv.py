#!/usr/bin/env python3
"""Converts the SSVDAG paper's tables (../shared/paper/*.csv) into experiments/paper_tables.json,
the data file experiments/report.py reads. Run once; the JSON is committed.

    experiments/paper_tables_from_csv.py [--paper-dir ../shared/paper] [--out experiments/paper_tables.json]

Values are copied as printed in the paper (no rounding, no derived figures), except that the
resolution label ("2K") also gets its voxels per axis (2048) and number cells become numbers;
the headline averages stated in the text (52.4 %, 79.6 %) are read from ssvdag-i3d2016.txt
and stored as fractions.
"""
import argparse
import csv
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PAPER = ("A. Jaspe Villanueva, F. Marton, E. Gobbetti: SSVDAGs: Symmetry-aware Sparse Voxel DAGs. "
         "I3D 2016")
# From the paper's text (section 6), not in the CSV files.
MACHINE = "Intel Core i7-3820 (4 cores), 64 GB RAM, NVIDIA GeForce GTX 980 4GB; out-of-core build"


# The headline averages are stated in the paper's text (section 6), not in a table: read them
# from the extracted text (ssvdag-i3d2016.txt), as fractions of SVDAG's memory at 64K^3.
HEADLINE_PATTERNS = {
    "ussvdag_over_svdag": r"USSVDAG\s*structure,\s*on\s*average,\s*occupies\s*at\s*64K3\s*resolution\s*only\s*([0-9.]+)\s*%",
    "ssvdag_over_svdag": r"average\s*reduction\s*in\s*size\s*to\s*about\s*([0-9.]+)\s*%\s*of\s*the\s*SVDAG",
}


def headline(text_path):
    """{"resolution_voxels": 65536, "ssvdag_over_svdag": 0.524, ...} from the paper's text."""
    with open(text_path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    out = {"source": os.path.basename(text_path) + ", section 6", "resolution": "64K", "resolution_voxels": 65536}
    for key, pat in HEADLINE_PATTERNS.items():
        m = re.search(pat, text)
        if not m:
            raise SystemExit(f"{text_path}: the paper's {key} average not found")
        out[key] = round(float(m.group(1)) / 100, 6)
    return out


def resolution_voxels(label):
    label = label.strip()
    if label.upper().endswith("K"):
        return int(label[:-1]) * 1024
    return int(label)


def number(cell):
    cell = cell.strip()
    if cell == "":
        return None
    try:
        return int(cell)
    except ValueError:
        return float(cell)


def read_csv(path, numeric):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                row[k] = number(v) if k in numeric else v.strip()
            if "resolution" in row:
                row["resolution_voxels"] = resolution_voxels(row["resolution"])
            rows.append(row)
    return rows


def dumps_rows_per_line(obj):
    """JSON with one table row per line (diff-friendly); plain json.loads reads it."""
    parts = []
    for k, v in obj.items():
        if isinstance(v, list) and v and isinstance(v[0], dict):
            rows = ",\n".join("  " + json.dumps(r) for r in v)
            parts.append(f" {json.dumps(k)}: [\n{rows}\n ]")
        else:
            parts.append(f" {json.dumps(k)}: {json.dumps(v)}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paper-dir", default=os.path.join(ROOT, "..", "shared", "paper"))
    ap.add_argument("--out", default=os.path.join(HERE, "paper_tables.json"))
    a = ap.parse_args(argv)
    d = a.paper_dir
    out = {
        "paper": PAPER,
        "machine": MACHINE,
        "generated_by": "experiments/paper_tables_from_csv.py",
        "sources": ["table1_build.csv", "table2_memory.csv", "render_fps.csv", "ssvdag-i3d2016.txt"],
        "notes": {
            "table1_build": "seconds for SVDAG -> SSVDAG (node reduction plus pointer compaction) and "
                            "non-empty voxels in millions",
            "table2_memory": "nodes in millions (construction graph, 2^3 leaves) and MiB; "
                             "bits_per_voxel_64K only on the 64K rows",
            "render_fps": "Powerplant 64K^3, 1280x720, hard shadows",
            "headline": "the paper's stated averages over its scenes at 64K^3, memory as a fraction of SVDAG's",
        },
        "table1_build": read_csv(os.path.join(d, "table1_build.csv"),
                                 {"svdag_to_ssvdag_seconds", "nonempty_voxels_millions"}),
        "table2_memory": read_csv(os.path.join(d, "table2_memory.csv"),
                                  {"nodes_millions", "memory_MiB", "bits_per_voxel_64K"}),
        "render_fps": read_csv(os.path.join(d, "render_fps.csv"), {"fps"}),
        "headline": headline(os.path.join(d, "ssvdag-i3d2016.txt")),
    }
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(dumps_rows_per_line(out))
    os.replace(tmp, a.out)
    print(f"{a.out}: {len(out['table1_build'])} Table 1 rows, {len(out['table2_memory'])} Table 2 rows, "
          f"{len(out['render_fps'])} fps rows")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
