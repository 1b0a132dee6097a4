#!/usr/bin/env python3
"""Exact vs paper matching: USSVDAG/SSVDAG node counts and SSVDAG bytes from pairs of
build records <name>_L<levels>_exact.json / _paper.json in a directory."""
import glob
import json
import os
import sys


def main(d):
    print()
    print("| scene | L | voxels | SVDAG nodes | SSVDAG nodes exact | paper | exact/paper | SSVDAG bits/voxel exact | paper |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for e in sorted(glob.glob(os.path.join(d, "*_exact.json"))):
        p = e.replace("_exact.json", "_paper.json")
        if not os.path.exists(p):
            continue
        re_, rp = json.load(open(e)), json.load(open(p))
        se, sp = re_["structures"]["ssvdag"], rp["structures"]["ssvdag"]
        name = os.path.basename(e).rsplit("_L", 1)[0]
        print(f"| {name} | {re_['levels']} | {re_['voxels']:,} | {re_['structures']['svdag']['nodes']:,} "
              f"| {se['nodes']:,} | {sp['nodes']:,} | {se['nodes'] / sp['nodes']:.4f} "
              f"| {se['bits_per_voxel']:.4f} | {sp['bits_per_voxel']:.4f} |")


if __name__ == "__main__":
    main(sys.argv[1])
