#!/usr/bin/env python3
"""What translations would add to cube48, measured before building a structure for them.

Reads a cube48 structure file (`ssvdag build MESH -L N --structures cube48`) and counts,
at the two lowest stored levels (the 4^3 bricks and the 8^3 nodes above them), the
distinct nodes under three matchings of their voxels:
  - the 48 cube symmetries (what cube48 stores: the count must equal its node count, a
    check of this script's decoding);
  - the 48 symmetries and shifts: two nodes also match when one is the other moved by an
    integer offset with no voxel leaving the node's cube (the lossless translations of
    the I3D 2025 transform-aware DAG). The canonical form of a node is the least, over
    the 48 symmetries, of its transformed voxels moved to their bounding box's low corner.
Both relations are equivalences, so each count is the exact number of nodes that level
would store. With the 8^3 nodes merged, the bricks that only merged-away nodes referenced
go too; those of the kept nodes are counted again. With --pt (the cube48pt file of the
same build), an estimate of what the merges would save of cube48pt's bytes before any
pointer cost: the merged-away 8^3 nodes at that level's mean size in cube48pt and the
bricks no longer stored at 8 bytes, with no pointer made wider. A shift would in fact widen each pointer into the
level that has them (3 signed bits per axis into the bricks, 4 into the 8^3 nodes).

    python3 experiments/translation_potential.py out/b/cube48.ssv [--pt out/b/cube48pt.ssv] [--json]
"""
import argparse
import json
import struct
import sys

import numpy as np

CUBE48_FORMAT = 7
CUBE48PT_FORMAT = 8
PERMS = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]


def read_structure(path, want, name):
    """(levels L, nodes per level, data bytes, buffer as 32-bit words) of a structure file
    (structures/structure_file.h) of format code `want`."""
    d = open(path, "rb").read()
    if len(d) < 88 or d[:8] != b"SSVDAGS\0":
        raise ValueError(f"{path}: not a structure file")
    fmt, L = struct.unpack_from("<II", d, 12)
    if fmt != want:
        raise ValueError(f"{path}: format {fmt}, not {name} ({want})")
    data_bytes, W = struct.unpack_from("<QQ", d, 64)
    npl = struct.unpack_from(f"<{L}Q", d, 80)
    buf = np.frombuffer(d, dtype="<u4", count=W, offset=80 + 8 * L)
    return L, npl, int(data_bytes), buf


def read_cube48(path):
    """(levels L, nodes per level, buffer as 32-bit words) of a cube48 structure file."""
    L, npl, _, buf = read_structure(path, CUBE48_FORMAT, "cube48")
    return L, npl, buf


def brick_index(x, y, z):
    """Bit of voxel (x, y, z) in a 4^3 brick: byte = child slot, bit = voxel in it."""
    return 8 * ((x >> 1) | (y >> 1) << 1 | (z >> 1) << 2) + ((x & 1) | (y & 1) << 1 | (z & 1) << 2)


def bricks_as_grids(words64):
    """(N, 4, 4, 4) bool, indexed [n, x, y, z], of 64-bit bricks."""
    bits = ((words64[:, None] >> np.arange(64, dtype=np.uint64)) & np.uint64(1)).astype(bool)
    g = np.zeros((len(words64), 4, 4, 4), bool)
    for z in range(4):
        for y in range(4):
            for x in range(4):
                g[:, x, y, z] = bits[:, brick_index(x, y, z)]
    return g


def transform(g, t):
    """Grids (N, n, n, n) under cube48 transform t = 8p + r: y[i] = x[perm_p[i]], then
    y[i] = n - 1 - y[i] for each bit i of r (structures/cube48/cube48_group.h)."""
    p, r = PERMS[t // 8], t % 8
    out = g.transpose(0, 1 + p[0], 1 + p[1], 1 + p[2])
    for i in range(3):
        if r >> i & 1:
            out = np.flip(out, axis=1 + i)
    return out


def to_low_corner(g):
    """Each grid moved so that its bounding box starts at 0 on every axis (empty grids stay)."""
    n = g.shape[1]
    mins = []
    for ax in range(3):
        occ = g.any(axis=tuple(1 + a for a in range(3) if a != ax))
        mins.append(np.argmax(occ, axis=1))
    out = np.zeros_like(g)
    key = (mins[0] * n + mins[1]) * n + mins[2]
    for k in np.unique(key):
        dx, dy, dz = int(k) // (n * n), int(k) // n % n, int(k) % n
        sel = key == k
        out[sel, : n - dx, : n - dy, : n - dz] = g[sel, dx:, dy:, dz:]
    return out


def rows(g):
    """Grids as rows of big-endian 64-bit words: row order is the bits' lexicographic order."""
    packed = np.packbits(g.reshape(len(g), -1), axis=1)
    return packed.view(">u8").astype(np.uint64)


def row_min(a, b):
    """Elementwise lexicographic minimum of two (N, w) arrays of rows."""
    diff = a != b
    first = np.argmax(diff, axis=1)
    idx = np.arange(len(a))
    less = diff.any(axis=1) & (b[idx, first] < a[idx, first])
    out = a.copy()
    out[less] = b[less]
    return out


def distinct(g, keys=None):
    """Distinct grids under the 48 symmetries, and under the 48 symmetries and shifts;
    keys, when a list, receives each grid's canonical form under the latter."""
    sym = both = None
    for t in range(48):
        h = np.ascontiguousarray(transform(g, t))
        s, b = rows(h), rows(to_low_corner(h))
        sym = s if sym is None else row_min(sym, s)
        both = b if both is None else row_min(both, b)
    count = lambda r: int(len(np.unique(r, axis=0)))  # noqa: E731
    if keys is not None:
        keys.append(both)
    return {"stored": int(len(g)), "distinct_sym48": count(sym), "distinct_sym48_shift": count(both)}


def nodes8(L, npl, buf, bricks):
    """(M, 8, 8, 8) grids of level L-3 (the 8^3 nodes), decoded from cube48's half-word
    nodes (cube48_layout.h): header codes, then short or long pointers (transform, brick)."""
    n = int(buf[0])
    h16 = buf.view("<u2")
    start, end = int(buf[2 + n - 2]), int(buf[2 + n - 1])
    wide = (int(buf[1]) >> (8 + n - 1)) & 1  # the brick level past 2^27 bricks: 3-half-word pointers
    count = npl[L - 3]
    node, slot, tag, child = [], [], [], []
    p, m = start, 0
    while p < end and m < count:
        h = int(h16[p])
        q = p + 1
        for s in range(8):
            c = (h >> (2 * s)) & 3
            if c == 0:
                continue
            if c == 1:
                v = int(h16[q])
                q += 1
                t, off = v >> 10, v & 0x3FF
            elif wide:
                t, off = int(h16[q]) >> 10, (int(h16[q + 1]) << 16) | int(h16[q + 2])
                q += 3
            else:
                v = (int(h16[q]) << 16) | int(h16[q + 1])
                q += 2
                t, off = v >> 26, (v & 0x3FFFFFF) | ((c & 1) << 26)
            node.append(m)
            slot.append(s)
            tag.append(t)
            child.append(off)
        p, m = q, m + 1
    if m != count:
        raise ValueError(f"decoded {m} nodes of level {L - 3}, the file says {count}")
    node, slot, tag, child = map(np.array, (node, slot, tag, child))
    if len(child) and child.max() >= len(bricks):
        raise ValueError("a pointer past the bricks")
    g = np.zeros((count, 8, 8, 8), bool)
    for t in np.unique(tag):
        sel = tag == t
        kids = transform(bricks[child[sel]], int(t))
        for s in range(8):
            k = slot[sel] == s
            sx, sy, sz = 4 * (s & 1), 4 * (s >> 1 & 1), 4 * (s >> 2 & 1)
            g[node[sel][k], sx : sx + 4, sy : sy + 4, sz : sz + 4] = kids[k]
    return g, node, child


def read_cube48pt_bits(path, L):
    """(bits of the 8^3 level's nodes, data bytes) of a cube48pt file of L levels
    (cube48pt_layout.h: level descriptors d0, d1)."""
    levels, _, data_bytes, buf = read_structure(path, CUBE48PT_FORMAT, "a cube48pt file")
    if levels != L:
        raise ValueError(f"{path}: {levels} levels, not a cube48pt file of {L} levels")
    lv = int(buf[0]) - 2
    if int(buf[1]) & 64:  # relative (past 2^32 bits): d1 already counts from the level's start
        return int(buf[3 + 4 * lv]), data_bytes
    return int(buf[3 + 4 * lv]) - int(buf[2 + 4 * lv]), data_bytes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="a cube48 structure file (cube48.ssv)")
    ap.add_argument("--pt", help="the cube48pt file of the same build: estimate what the merges would save of its bytes")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args(argv)
    L, npl, buf = read_cube48(a.file)
    if L < 4:
        raise SystemExit(f"{a.file}: {L} levels, at least 4 needed")
    n = int(buf[0])
    bricks = bricks_as_grids(buf.view("<u8")[int(buf[2 + n - 1]) // 4 :][: npl[L - 2]].astype(np.uint64))
    g8, node, child = nodes8(L, npl, buf, bricks)
    keys = []
    out = {"file": a.file, "levels": L, "bricks_4": distinct(bricks), "nodes_8": distinct(g8, keys)}
    # With the 8^3 nodes merged, one node per class is kept: the bricks only the others
    # referenced go, and the kept ones merge among themselves.
    _, kept = np.unique(keys[0], axis=0, return_index=True)
    needed = np.unique(child[np.isin(node, kept)])
    out["bricks_4_of_kept_8"] = distinct(bricks[needed])
    for k in ("bricks_4", "nodes_8"):
        if out[k]["distinct_sym48"] != out[k]["stored"]:
            raise SystemExit(f"{a.file}: {k}: {out[k]['distinct_sym48']} distinct under the 48 symmetries, "
                             f"cube48 stores {out[k]['stored']}: decoding error")
    if a.pt:
        bits8, data_bytes = read_cube48pt_bits(a.pt, L)
        r8 = out["nodes_8"]
        saved = (r8["stored"] - r8["distinct_sym48_shift"]) * bits8 / r8["stored"] / 8 + \
            (out["bricks_4"]["stored"] - out["bricks_4_of_kept_8"]["distinct_sym48_shift"]) * 8
        # The 8^3 nodes merged away at their level's mean size, the bricks at 8 bytes; no
        # pointer made wider.
        out["cube48pt"] = {"file": a.pt, "bytes": data_bytes, "level8_bits": bits8, "saved_bytes_estimate": round(saved),
                           "fraction_estimate": saved / data_bytes}
    if a.json:
        print(json.dumps(out))
    else:
        for k, name in (("bricks_4", "4^3 bricks"), ("nodes_8", "8^3 nodes")):
            r = out[k]
            print(f"{name}: {r['stored']} stored (48 symmetries); "
                  f"48 symmetries and shifts {r['distinct_sym48_shift']} ({r['distinct_sym48_shift'] / r['stored']:.3f} x)")
        r = out["bricks_4_of_kept_8"]
        print(f"4^3 bricks of the 8^3 nodes kept: {r['stored']}; merged under symmetries and shifts {r['distinct_sym48_shift']}")
        if "cube48pt" in out:
            c = out["cube48pt"]
            print(f"cube48pt: {c['bytes']} bytes; the merges would save about {c['saved_bytes_estimate']} "
                  f"({100 * c['fraction_estimate']:.2f} %)")


if __name__ == "__main__":
    sys.exit(main())
