/* Compact layout of SSVDAG (Villanueva et al. 2016), also used by ESVDAG with every tag
   zero (structures/esvdag/esvdag_layout.h). Shared by encoder, C++ decoder and GLSL.

   Buffer of 32-bit words, read as 16-bit half-words where noted:
     word 0              n = number of stored levels (4^3 leaves: L - 1, levels 0 .. L-2;
                         2^3 leaves: L, levels 0 .. L-1)
     word 1              bits 0-2: reflection tag of the root pointer
                         bit 3: leaf size, 0 = 4^3 bricks, 1 = 2^3 grids (SSVDAG_FLAG_LEAF2)
     word 2 + l          start of level l, in half-words from the buffer start
                         (a 4^3 leaf level starts on an 8-byte boundary)
   A level is an array of level-words: half-words for inner levels, 64-bit words for a
   4^3 leaf level, half-words for a 2^3 leaf level. Nodes are sorted by the encoder (most
   referenced first) so that the first 2^13 level-words of each level can be reached by
   short pointers.

   Inner node: a 16-bit header, then the pointers of the present children in slot order.
     15 14 13 12 ...            3  2  1  0
     +-----+-----+----- ... -----+-----+-----+
     | s=7 | s=6 |      ...      | s=1 | s=0 |   2-bit code per child slot s
     +-----+-----+----- ... -----+-----+-----+
     code 00: empty, nothing stored
     code 01: one half-word:   [15:13] tag, [12:0] offset
     code 1b: two half-words, high half first: [31:29] tag, [28:0] offset bits 0-28;
              the code's low bit b is offset bit 29 (offsets below 2^30)
   An offset counts level-words of the child level from that level's start.
   4^3 leaf (level L-2): a brick, 64 bits (half-words 0-1: voxels 0-31, 2-3: 32-63).
   2^3 leaf (level L-1): one half-word, bits 0-7 the voxel mask (bit i = x | y << 1 | z << 2),
   bits 8-15 zero. The traversal reads a level L-2 node as one 4^3 brick either way
   (ssvdag_leaf gathers the eight grids of an inner node when the leaves are 2^3, or the
   C++ walk fetches only the grids its ray enters: ssvdag_leaf_blocks, ssvdag_leaf_block). */
#ifndef SSV_SSVDAG_LAYOUT_H
#define SSV_SSVDAG_LAYOUT_H
#include "structures/common/layout_shim.h"

#define SSVDAG_SHORT_OFFSET_LIMIT 8192u       /* 2^13 level-words */
#define SSVDAG_LONG_OFFSET_LIMIT 1073741824u  /* 2^30 level-words */
#define SSVDAG_FLAG_LEAF2 8u

/* Field packers, used by the encoder so the bits are written where this header reads them. */
SSV_FUNC ssv_uint ssvdag_pack_flags(ssv_uint root_tag, ssv_uint leaf2) { return root_tag | (leaf2 != 0u ? SSVDAG_FLAG_LEAF2 : 0u); }
/* Header code of slot s for a short pointer, and for a long one to `offset`. */
SSV_FUNC ssv_uint ssvdag_pack_code_short(ssv_uint slot) { return 1u << (2u * slot); }
SSV_FUNC ssv_uint ssvdag_pack_code_long(ssv_uint slot, ssv_uint offset) { return (2u | (offset >> 29u)) << (2u * slot); }
/* The pointer's half-word (short) or its two half-words as one value, high half first (long). */
SSV_FUNC ssv_uint ssvdag_pack_short(ssv_uint tag, ssv_uint offset) { return (tag << 13u) | offset; }
SSV_FUNC ssv_uint ssvdag_pack_long(ssv_uint tag, ssv_uint offset) { return (tag << 29u) | (offset & 0x1FFFFFFFu); }

SSV_FUNC ssv_uint ssvdag_level_count(SSV_BUF buf) { return ssv_read_head32(buf, 0u); }
SSV_FUNC ssv_uint ssvdag_level_start(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 2u + level); }
SSV_FUNC ssv_uint ssvdag_root(SSV_BUF buf) { return ssvdag_level_start(buf, 0u); }
SSV_FUNC ssv_uint ssvdag_root_tag(SSV_BUF buf) { return ssv_read_head32(buf, 1u) & 7u; }
SSV_FUNC ssv_uint ssvdag_leaf2(SSV_BUF buf) { return (ssv_read_head32(buf, 1u) & SSVDAG_FLAG_LEAF2) != 0u ? 1u : 0u; }

/* Half-words taken by the pointers of slots below `slot`, from the header codes. */
SSV_FUNC ssv_uint ssvdag_pointer_halves_before(ssv_uint header, ssv_uint slot) { return ssv_code_halves_before(header, slot); }

/* Half-words of a whole inner node: header plus all pointers. */
SSV_FUNC ssv_uint ssvdag_node_halves(ssv_uint header) { return 1u + ssvdag_pointer_halves_before(header, 8u); }

/* Bit s set where code s of header h is not 00: OR each code's two bits, then gather the
   eight even bits into one byte. */
SSV_FUNC ssv_uint ssvdag_header_mask(ssv_uint h) {
  ssv_uint m = (h | (h >> 1u)) & 0x5555u;
  m = (m | (m >> 1u)) & 0x3333u;
  m = (m | (m >> 2u)) & 0x0F0Fu;
  return (m | (m >> 4u)) & 0x00FFu;
}

SSV_FUNC ssv_uint ssvdag_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) { return ssvdag_header_mask(ssv_read16(buf, node)); }

/* 1 if child `slot` is present (its code is not 00): the traversal's test at every
   descent, without gathering the whole mask. */
SSV_FUNC ssv_uint ssvdag_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return ((ssv_read16(buf, node) >> (2u * slot)) & 3u) != 0u ? 1u : 0u;
}

/* The pointer with header code `code` (01 or 1b) at half-word p: its offset, and its tag.
   Short or long, without a branch (the kind varies from child to child, so a branch
   mispredicts): one read of two half-words, ending at a short pointer (after the header
   or an earlier pointer) or starting at a long one, so it never leaves the node, even in
   a malformed buffer. */
SSV_FUNC ssv_uint ssvdag_pointer_at(SSV_BUF buf, ssv_uint p, ssv_uint code, SSV_OUT(ssv_uint) tag) {
  bool is_short = code == 1u;
  ssv_uint v = ssv_read16_pair(buf, is_short ? p - 1u : p);
  v = is_short ? v << 16u : v;
  tag = v >> 29u;
  return is_short ? ((v >> 16u) & 0x1FFFu) : ((v & 0x1FFFFFFFu) | ((code & 1u) << 29u));
}

/* Half-word index of child `slot` (present) of the inner node at half-word `node` of
   `level`, and the pointer's tag. */
SSV_FUNC ssv_uint ssvdag_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint h = ssv_read16(buf, node);
  ssv_uint code = (h >> (2u * slot)) & 3u;
  ssv_uint offset = ssvdag_pointer_at(buf, node + 1u + ssvdag_pointer_halves_before(h, slot), code, tag);
  ssv_uint child_level = level + 1u;
  ssv_uint scale = (child_level + 1u == ssvdag_level_count(buf) && ssvdag_leaf2(buf) == 0u) ? 4u : 1u;
  return ssvdag_level_start(buf, child_level) + offset * scale;
}

/* The 4^3 brick of the level L-2 node at half-word `node`: stored, or gathered from its
   2^3 grids, each mirrored by its pointer's tag. Byte s = child slot s. */
SSV_FUNC void ssvdag_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  if (ssvdag_leaf2(buf) == 0u) {
    lo = ssv_read32(buf, node >> 1u);
    hi = ssv_read32(buf, (node >> 1u) + 1u);
    return;
  }
  /* The present slots only, lowest first, their pointers read in turn (they are stored
     in that order): one header read and one level start for the node. */
  ssv_uint h = ssv_read16(buf, node);
  ssv_uint start = ssvdag_level_start(buf, ssvdag_level_count(buf) - 1u);
  ssv_uint p = node + 1u;
  ssv_uint w0 = 0u;
  ssv_uint w1 = 0u;
  for (ssv_uint m = ssvdag_header_mask(h); m != 0u; m = m & (m - 1u)) {
    ssv_uint s = ssv_findlsb(m);
    ssv_uint code = (h >> (2u * s)) & 3u;
    ssv_uint tag;
    ssv_uint offset = ssvdag_pointer_at(buf, p, code, tag);
    p = p + (code == 1u ? 1u : 2u);
    ssv_uint g = ssv_reflect8(ssv_read16(buf, start + offset) & 0xFFu, tag);
    if (s < 4u)
      w0 = w0 | (g << (8u * s));
    else
      w1 = w1 | (g << (8u * (s - 4u)));
  }
  lo = w0;
  hi = w1;
}

/* The brick of ssvdag_leaf one 2^3 grid at a time (traverse.h, FMT_LEAF_BLOCKS): the
   stored slots of the present grids with 2^3 leaves (0 with 4^3 bricks: read whole), and
   present grid k, as ssvdag_leaf places it in byte k. */
SSV_FUNC ssv_uint ssvdag_leaf_blocks(SSV_BUF buf, ssv_uint node) {
  return ssvdag_leaf2(buf) != 0u ? ssvdag_header_mask(ssv_read16(buf, node)) : 0u;
}
SSV_FUNC ssv_uint ssvdag_leaf_block(SSV_BUF buf, ssv_uint node, ssv_uint k) {
  ssv_uint h = ssv_read16(buf, node);
  ssv_uint tag;
  ssv_uint offset = ssvdag_pointer_at(buf, node + 1u + ssvdag_pointer_halves_before(h, k), (h >> (2u * k)) & 3u, tag);
  ssv_uint start = ssvdag_level_start(buf, ssvdag_level_count(buf) - 1u);
  return ssv_reflect8(ssv_read16(buf, start + offset) & 0xFFu, tag);
}

#endif
