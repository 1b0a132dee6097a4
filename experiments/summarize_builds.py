#!/usr/bin/env python3
"""Prints a Markdown table of build.json records: voxels, nodes, MiB, bits/voxel per
structure, and the SSVDAG/SVDAG and USSVDAG/SVDAG memory ratios."""
import json
import sys

ORDER = ["svo", "svdag", "esvdag", "ussvdag", "ssvdag"]


def main(paths):
    print("| scene | res | voxels | structure | nodes | MiB | bits/voxel |")
    print("|---|---:|---:|---|---:|---:|---:|")
    ratios = []
    for p in paths:
        r = json.load(open(p))
        st = r["structures"]
        for name in ORDER:
            if name not in st:
                continue
            s = st[name]
            print(f"| {r['input']['spec']} | {r['resolution']} | {r['voxels']:,} | {name}"
                  f"{' (' + s['matching'] + ')' if name in ('ussvdag', 'ssvdag') else ''} | {s['nodes']:,} "
                  f"| {s['mib']:.3f} | {s['bits_per_voxel']:.4f} |")
        if "svdag" in st:
            row = [r["input"]["spec"], r["resolution"]]
            for n in ("ssvdag", "ussvdag"):
                row.append(f"{st[n]['bytes'] / st['svdag']['bytes']:.3f}" if n in st else "-")
            row.append(f"{r['timings_s']['total']:.2f}")
            row.append(f"{r['peak_rss_bytes'] / 2**20:.0f}")
            ratios.append(row)
    if ratios:
        print()
        print("| scene | res | SSVDAG/SVDAG bytes | USSVDAG/SVDAG bytes | build s | peak RSS MiB |")
        print("|---|---:|---:|---:|---:|---:|")
        for row in ratios:
            print("| " + " | ".join(str(x) for x in row) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
