/* CUBE48TR layout: cube48pt's buffer (cube48pt_layout.h) with aliases, its flag set: the
   8^3 nodes of level A = L-3 that are another node of A shifted by (ux, uy, uz) (each in
   -7 .. 7, no voxel leaving the cube) are stored as a 20 + a bit record instead of a node,
   after A's table:

     alias j, at bit (A's table end) + j (20 + a), a = bits 23-28 of A's d2:
       [0, 8)        child mask in the alias's frame (read as any node's mask)
       [8, 8+a)      offset of the shifted node M from A's first node (a real node)
       [8+a, 20+a)   ux + 7 | (uy + 7) << 4 | (uz + 7) << 8
     brick level d2: the number of aliases

   Voxel v of an alias is voxel v - u of M. Its children are virtual bricks: the child at
   slot s (alias frame) of alias j has the node id E + 8 j + s, E being the end of the real
   bricks (the brick level's d1: above every brick position), and transform 0; the leaf read
   of such an id assembles the brick from the up to eight bricks of M it overlaps, each seen
   through its pointer's transform. The rest of the format interface is cube48pt's.

   Why (conference at 8K^3, experiments/translation_potential.py): 8.9 % of cube48's 8^3
   nodes are shifts of others, at about 87 bits a node in cube48pt against a 44-bit alias;
   shifted bricks are rarer (4.9 %) and would save 64 - 32 bits each at best. */
#ifndef SSV_CUBE48TR_LAYOUT_H
#define SSV_CUBE48TR_LAYOUT_H
#include "structures/common/layout_shim.h"
#include "structures/cube48pt/cube48pt_layout.h"

SSV_FUNC ssv_uint cube48tr_root(SSV_BUF buf) { return cube48pt_root(buf); }
SSV_FUNC ssv_uint cube48tr_root_tag(SSV_BUF buf) { return cube48pt_root_tag(buf); }
SSV_FUNC ssv_uint cube48tr_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) { return cube48pt_child_mask(buf, level, node); }
SSV_FUNC ssv_uint cube48tr_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return cube48pt_has_child(buf, level, node, slot);
}

/* The record width of level A's aliases. */
SSV_FUNC ssv_uint cube48tr_alias_record(SSV_BUF buf, ssv_uint level) { return 20u + cube48pt_alias_bits(cube48pt_widths(buf, level)); }

/* cube48pt_child, and for an alias of level A its virtual brick at `slot`. */
SSV_FUNC ssv_uint cube48tr_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint n = cube48pt_level_count(buf);
  if (level + 2u == n) {
    ssv_uint a0 = cube48pt_alias_start(buf, level);
    if (node >= a0) {
      tag = 0u;
      return cube48pt_table_start(buf, n - 1u) + 8u * ((node - a0) / cube48tr_alias_record(buf, level)) + slot;
    }
  }
  return cube48pt_child(buf, level, node, slot, tag);
}

/* The 4^3 brick of leaf id `node` in its stored frame: a stored brick, or the virtual brick
   (slot s of alias j) made of the voxels of M it covers. */
SSV_FUNC void cube48tr_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  ssv_uint n = cube48pt_level_count(buf);
  ssv_uint end = cube48pt_table_start(buf, n - 1u);
  if (node < end) {
    cube48pt_leaf(buf, node, lo, hi);
    return;
  }
  ssv_uint A = n - 2u;
  ssv_uint base = cube48pt_base(buf, A);
  ssv_uint a = cube48pt_alias_bits(cube48pt_widths(buf, A));
  ssv_uint p = cube48pt_alias_start(buf, A) + ((node - end) >> 3u) * cube48tr_alias_record(buf, A);
  ssv_uint s = node & 7u;
  ssv_uint m = cube48pt_level_start(buf, A) + cube48pt_bits(buf, base, p + 8u, a);
  ssv_uint u = cube48pt_bits(buf, base, p + 8u + a, 12u);
  /* The brick's low corner in M's voxels, per axis. */
  int c[3];
  c[0] = 4 * int(s & 1u) - (int(u & 15u) - 7);
  c[1] = 4 * int((s >> 1u) & 1u) - (int((u >> 4u) & 15u) - 7);
  c[2] = 4 * int((s >> 2u) & 1u) - (int((u >> 8u) & 15u) - 7);
  lo = 0u;
  hi = 0u;
  ssv_uint mask = cube48pt_child_mask(buf, A, m);
  for (ssv_uint k = 0u; k < 8u; ++k) {
    if (((mask >> k) & 1u) == 0u) continue;
    /* M's child k covers M's voxels [4 kx, 4 kx + 4) per axis; the overlap, in the brick's. */
    int b0[3];
    int b1[3];
    bool any = true;
    for (int x = 0; x < 3; ++x) {
      int o = 4 * int((k >> ssv_uint(x)) & 1u) - c[x];
      b0[x] = o > 0 ? o : 0;
      b1[x] = o < 0 ? o + 4 : 4;
      if (b0[x] >= b1[x]) any = false;
    }
    if (!any) continue;
    ssv_uint t = 0u;
    ssv_uint bp = cube48pt_child(buf, A, m, k, t);
    ssv_uint blo = 0u;
    ssv_uint bhi = 0u;
    cube48pt_leaf(buf, bp, blo, bhi);
    /* A voxel of child k's frame maps to its stored frame axis by axis: axis i, mirrored
       when bit i of t is set, becomes stored axis perm(i) (cube48_slot, on coordinates). */
    ssv_uint p3 = t >> 3u;
    ssv_uint sh0 = cube48_perm(p3, 0u);
    ssv_uint sh1 = cube48_perm(p3, 1u);
    ssv_uint sh2 = cube48_perm(p3, 2u);
    ssv_uint f0 = (t & 1u) != 0u ? 3u : 0u;
    ssv_uint f1 = (t & 2u) != 0u ? 3u : 0u;
    ssv_uint f2 = (t & 4u) != 0u ? 3u : 0u;
    for (int z = b0[2]; z < b1[2]; ++z)
      for (int y = b0[1]; y < b1[1]; ++y)
        for (int x = b0[0]; x < b1[0]; ++x) {
          /* q: the voxel in child k's frame; sq: in its stored frame, as x | y << 2 | z << 4. */
          ssv_uint sq = ((((ssv_uint(x + c[0]) & 3u) ^ f0) << (2u * sh0)) | (((ssv_uint(y + c[1]) & 3u) ^ f1) << (2u * sh1)) |
                         (((ssv_uint(z + c[2]) & 3u) ^ f2) << (2u * sh2)));
          ssv_uint sv = ((sq >> 1u) & 1u) << 3u | ((sq >> 3u) & 1u) << 4u | ((sq >> 5u) & 1u) << 5u | (sq & 1u) | ((sq >> 1u) & 2u) | ((sq >> 2u) & 4u);
          if ((((sv < 32u ? blo : bhi) >> (sv & 31u)) & 1u) == 0u) continue;
          ssv_uint bx = ssv_uint(x);
          ssv_uint by = ssv_uint(y);
          ssv_uint bz = ssv_uint(z);
          ssv_uint v = 8u * ((bx >> 1u) | ((by >> 1u) << 1u) | ((bz >> 1u) << 2u)) + ((bx & 1u) | ((by & 1u) << 1u) | ((bz & 1u) << 2u));
          if (v < 32u) lo |= 1u << v;
          else hi |= 1u << (v - 32u);
        }
  }
}

SSV_FUNC ssv_uint cube48tr_compose(ssv_uint a, ssv_uint b) { return cube48_compose(a, b); }
SSV_FUNC ssv_uint cube48tr_slot(ssv_uint state, ssv_uint a) { return cube48_slot(state, a); }

#endif
