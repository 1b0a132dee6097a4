#!/usr/bin/env python3
"""Where the voxel tracer's depth error comes from, from `ssvdag accuracy --hits-csv P`.

For each CSV (one level), splits the pixels both tracers hit into those within the planar
bound (the voxel hit is at most |n|_1/|n.d| voxels before the mesh hit: quantisation of
the surface the mesh ray hits) and those past it (the first voxel was set by other
geometry), and lists the axis-aligned planes that cover the most pixels: for such a plane
at grid coordinate c, a conservative voxel set ends at ceil(c) (ray coming from above) or
floor(c) (from below), so the error along the normal is 1 - frac(c) or frac(c), a property
of where the plane falls in the grid at that level, not of the level itself.

    raytrace/accuracy/accuracy_hits.py /tmp/conf-L11.csv /tmp/conf-L13.csv [--planes 4]
"""
import argparse
import sys

import numpy as np


def analyse(path, planes):
    a = np.genfromtxt(path, delimiter=",", names=True)
    hit = (a["t_voxel"] >= 0) & (a["t_mesh"] >= 0)
    a = a[hit]
    n = np.stack([a["mesh_nx"], a["mesh_ny"], a["mesh_nz"]], axis=1)
    p = np.stack([a["mesh_hit_x"], a["mesh_hit_y"], a["mesh_hit_z"]], axis=1)
    err = (a["t_mesh"] - a["t_voxel"]) * a["dir_length"]
    d = np.stack([a["dir_x"], a["dir_y"], a["dir_z"]], axis=1)
    cos = np.abs((n * d).sum(axis=1))
    # Errors are along the ray, in voxels; the hit points are in grid (voxel) units. Along
    # the normal an error is err * |n.d|; as a share of the planar bound, err |n.d| / |n|_1.
    l1 = np.abs(n).sum(axis=1)
    axis = np.argmax(np.abs(n), axis=1)
    aligned = np.abs(n).max(axis=1) > 0.9999
    print(f"{path}: {len(a)} pixels hit by both; median error {np.median(err):.3f} voxels, mean {err.mean():.3f}")
    for k in range(3):
        m = aligned & (axis == k)
        if not m.any():
            continue
        c = p[m, k]
        keys, inv, cnt = np.unique(np.round(c, 2), return_inverse=True, return_counts=True)
        for j in np.argsort(-cnt)[:planes]:
            mm = inv == j
            frac = float(np.median(c[mm] - np.floor(c[mm])))
            along = np.median((err * cos)[m][mm])
            print(f"  plane {'xyz'[k]} = {keys[j]:.2f}: {cnt[j]} pixels, median error {np.median(err[m][mm]):.3f} voxels"
                  f" along the ray, {along:.3f} along the normal; frac {frac:.3f}: a ray from above stops"
                  f" 1 - frac = {1 - frac:.3f} before it, one from below frac")
    m = ~aligned & (l1 > 0)
    if m.any():
        share = np.median(err[m] * cos[m] / l1[m])
        print(f"  oblique surfaces: {m.sum()} pixels, median error {np.median(err[m]):.3f} voxels along the ray,"
              f" {share:.3f} of the planar bound")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--planes", type=int, default=3, help="planes listed per axis")
    args = ap.parse_args()
    for f in args.csv:
        analyse(f, args.planes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
