/* CUBE48 layout: the compact layout of SSVDAG (structures/ssvdag/ssvdag_layout.h) over the
   48-symmetry DAG (cube48_reduce.h), each pointer carrying a 6-bit transform
   (cube48_group.h) instead of a 3-bit reflection, so its offsets are 3 bits shorter.

   Buffer of 32-bit words, read as 16-bit half-words where noted:
     word 0              n = L - 1 stored levels (0 .. L-2; level L-2 holds 4^3 bricks)
     word 1              bits 0-5: transform of the root pointer; bits 6-7: 0;
                         bit 8 + l: level l is wide (its long pointers take three
                         half-words, below); levels of up to 2^27 level-words never are
     word 2 + l          start of level l, in half-words from the buffer start
                         (the brick level starts on an 8-byte boundary)
   Inner levels are arrays of half-words, the brick level of 64-bit bricks. Nodes are
   sorted, most referenced first, so that the first 2^10 level-words of each level are
   reached by short pointers.

   Inner node: a 16-bit header, then the pointers of the present children in slot order.
     15 14 13 12 ...            3  2  1  0
     +-----+-----+----- ... -----+-----+-----+
     | s=7 | s=6 |      ...      | s=1 | s=0 |   2-bit code per child slot s
     +-----+-----+----- ... -----+-----+-----+
     code 00: empty, nothing stored
     code 01: one half-word:   [15:10] transform, [9:0] offset
     code 1b: two half-words, high half first: [31:26] transform, [25:0] offset bits 0-25;
              the code's low bit b is offset bit 26 (offsets below 2^27);
              into a wide level, three half-words instead: [47:42] transform, [41:32] 0,
              [31:0] offset, and b = 0 (a level past 2^27 level-words: 64K^3 scanned meshes)
   An offset counts level-words of the child level from that level's start (a brick is
   one level-word). A child's geometry is its pointer's transform applied to the stored
   node; along a path the transforms compose (the path's transform after the pointer's).
   4^3 brick (level L-2): 64 bits, half-words 0-1 voxels 0-31, 2-3 voxels 32-63; voxel
   x | y << 1 | z << 2 of child slot s is bit 8 s + that index. */
#ifndef SSV_CUBE48_LAYOUT_H
#define SSV_CUBE48_LAYOUT_H
#include "structures/common/layout_shim.h"

#define CUBE48_SHORT_OFFSET_LIMIT 1024u       /* 2^10 level-words */
#define CUBE48_LONG_OFFSET_LIMIT 134217728u   /* 2^27 level-words */

/* Field packers, used by the encoder so the bits are written where this header reads them. */
SSV_FUNC ssv_uint cube48_pack_code_short(ssv_uint slot) { return 1u << (2u * slot); }
SSV_FUNC ssv_uint cube48_pack_code_long(ssv_uint slot, ssv_uint offset) { return (2u | (offset >> 26u)) << (2u * slot); }
SSV_FUNC ssv_uint cube48_pack_short(ssv_uint t, ssv_uint offset) { return (t << 10u) | offset; }
SSV_FUNC ssv_uint cube48_pack_long(ssv_uint t, ssv_uint offset) { return (t << 26u) | (offset & 0x3FFFFFFu); }

SSV_FUNC ssv_uint cube48_level_count(SSV_BUF buf) { return ssv_read_head32(buf, 0u); }
SSV_FUNC ssv_uint cube48_level_start(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 2u + level); }
SSV_FUNC ssv_uint cube48_root(SSV_BUF buf) { return cube48_level_start(buf, 0u); }
SSV_FUNC ssv_uint cube48_root_tag(SSV_BUF buf) { return ssv_read_head32(buf, 1u) & 63u; }
/* 1 if level `level` is wide (pointers into it that are long take three half-words). */
SSV_FUNC ssv_uint cube48_wide(SSV_BUF buf, ssv_uint level) { return (ssv_read_head32(buf, 1u) >> (8u + level)) & 1u; }
SSV_FUNC ssv_uint cube48_pack_wide(ssv_uint level) { return 1u << (8u + level); }
/* The first of a wide long pointer's three half-words; the offset's high and low halves follow. */
SSV_FUNC ssv_uint cube48_pack_wide_head(ssv_uint t) { return t << 10u; }

/* Half-words taken by the pointers of slots below `slot`, from the header codes, for
   long pointers of 2 half-words, or 3 where `wide` (the children's level is wide). */
SSV_FUNC ssv_uint cube48_pointer_halves_before(ssv_uint header, ssv_uint slot, ssv_uint wide) {
  ssv_uint n = ssv_code_halves_before(header, slot);
  return wide != 0u ? n + ssv_popcount(header & 0xAAAAu & ((1u << (2u * slot)) - 1u)) : n;
}
SSV_FUNC ssv_uint cube48_node_halves(ssv_uint header, ssv_uint wide) { return 1u + cube48_pointer_halves_before(header, 8u, wide); }

SSV_FUNC ssv_uint cube48_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  ssv_uint h = ssv_read16(buf, node);
  ssv_uint m = 0u;
  for (ssv_uint s = 0u; s < 8u; ++s)
    if (((h >> (2u * s)) & 3u) != 0u) m |= 1u << s;
  return m;
}

/* 1 if stored child `slot` is present (its code is not 00): the traversal's test at every
   descent, without gathering the whole mask. */
SSV_FUNC ssv_uint cube48_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return ((ssv_read16(buf, node) >> (2u * slot)) & 3u) != 0u ? 1u : 0u;
}

/* Half-word index of stored child `slot` (present) of the inner node at half-word `node`
   of `level`, and the pointer's transform in `tag`. */
SSV_FUNC ssv_uint cube48_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint h = ssv_read16(buf, node);
  ssv_uint code = (h >> (2u * slot)) & 3u;
  ssv_uint child_level = level + 1u;
  ssv_uint wide = cube48_wide(buf, child_level);
  ssv_uint p = node + 1u + cube48_pointer_halves_before(h, slot, wide);
  ssv_uint offset;
  if (code == 1u) {
    ssv_uint v = ssv_read16(buf, p);
    tag = v >> 10u;
    offset = v & 0x3FFu;
  } else if (wide != 0u) {
    tag = ssv_read16(buf, p) >> 10u;
    offset = (ssv_read16(buf, p + 1u) << 16u) | ssv_read16(buf, p + 2u);
  } else {
    ssv_uint v = (ssv_read16(buf, p) << 16u) | ssv_read16(buf, p + 1u);
    tag = v >> 26u;
    offset = (v & 0x3FFFFFFu) | ((code & 1u) << 26u);
  }
  ssv_uint scale = child_level + 1u == cube48_level_count(buf) ? 4u : 1u;
  return cube48_level_start(buf, child_level) + offset * scale;
}

/* The 4^3 brick at half-word `node` of level L-2, in its stored frame. */
SSV_FUNC void cube48_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  lo = ssv_read32(buf, node >> 1u);
  hi = ssv_read32(buf, (node >> 1u) + 1u);
}

/* The traversal's transform interface (raytrace/shaders/traverse.h). Transform t = 8p + r
   maps a point x to y, y[i] = x[perm_p(i)] mirrored on the axes of r (cube48_group.h,
   whose tables the tests hold these against). perm_p(0) = p / 2; the other two axes in
   increasing order for even p, decreasing for odd p. */
SSV_FUNC ssv_uint cube48_perm(ssv_uint p, ssv_uint i) {
  ssv_uint a0 = p >> 1u;
  ssv_uint lo = a0 == 0u ? 1u : 0u;
  ssv_uint hi = a0 == 2u ? 1u : 2u;
  if (i == 0u) return a0;
  if ((i == 1u) == ((p & 1u) == 0u)) return lo;
  return hi;
}

/* Where child slot s (x | y << 1 | z << 2) of a node goes under t. */
SSV_FUNC ssv_uint cube48_apply_slot(ssv_uint t, ssv_uint s) {
  ssv_uint p = t >> 3u;
  ssv_uint y = 0u;
  for (ssv_uint i = 0u; i < 3u; ++i) y |= ((s >> cube48_perm(p, i)) & 1u) << i;
  return y ^ (t & 7u);
}

/* The stored slot that slot a of a node seen through `state` holds: state^-1(a). */
SSV_FUNC ssv_uint cube48_slot(ssv_uint state, ssv_uint a) {
  ssv_uint p = state >> 3u;
  ssv_uint b = a ^ (state & 7u);
  ssv_uint s = 0u;
  for (ssv_uint i = 0u; i < 3u; ++i) s |= ((b >> i) & 1u) << cube48_perm(p, i);
  return s;
}

/* a after b: (a o b)(x) = a(b(x)); y[i] = x[pb(pa(i))] mirrored by ra[i] ^ rb[pa(i)]. */
SSV_FUNC ssv_uint cube48_compose(ssv_uint a, ssv_uint b) {
  ssv_uint pa = a >> 3u;
  ssv_uint pb = b >> 3u;
  ssv_uint c0 = cube48_perm(pb, cube48_perm(pa, 0u));
  ssv_uint c1 = cube48_perm(pb, cube48_perm(pa, 1u));
  ssv_uint c2 = cube48_perm(pb, cube48_perm(pa, 2u));
  ssv_uint r = a & 7u;
  for (ssv_uint i = 0u; i < 3u; ++i) r ^= ((b >> cube48_perm(pa, i)) & 1u) << i;
  return 8u * (2u * c0 + (c1 > c2 ? 1u : 0u)) + r;
}

/* A 2^3 grid (bit s = voxel at slot s) transformed by t. */
SSV_FUNC ssv_uint cube48_apply8(ssv_uint t, ssv_uint g) {
  ssv_uint moved = 0u;
  for (ssv_uint s = 0u; s < 8u; ++s)
    if (((g >> s) & 1u) != 0u) moved |= 1u << cube48_apply_slot(t, s);
  return moved;
}

#endif
