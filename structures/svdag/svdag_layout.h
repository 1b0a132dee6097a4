/* SVDAG layout (Kampe et al. 2013), shared by the encoder, the C++ decoder and the GLSL
   tracer. Also the layout of USSVDAG (structures/ussvdag/ussvdag_layout.h), which puts
   reflection tags in the header padding.

   Buffer of 32-bit words:
     word 0            node count of the buffer (informational)
     word 1            bits 0-2: reflection tag of the root pointer (0 for SVDAG)
                       bit 3: leaf size, 0 = 4^3 bricks, 1 = 2^3 grids (SVDAG_FLAG_LEAF2)
     word 2 ...        inner nodes level by level, then the leaves

   Inner node (levels 0 .. L-3, or 0 .. L-2 with 2^3 leaves), 1 + k words for k children:
     31                    8 7          0
     +----------------------+------------+
     | padding: 0 (SVDAG)   | child mask |   header: bit s set = child slot s present
     +----------------------+------------+
     | word index of the first present child      |   absolute, into this buffer
     | ... one word per present child, slot order |
   Leaf with 4^3 bricks (level L-2), 64 voxels in 2 words:
     word 0: voxels 0-31, word 1: voxels 32-63 (bit = 6-bit local Morton index)
   Leaf with 2^3 grids (level L-1), one word, as the SSVDAG authors store SVDAG/USSVDAG:
     31                    8 7          0
     +----------------------+------------+
     | 0                    | voxel mask |   bit i = voxel x | y << 1 | z << 2
     +----------------------+------------+
   Either way the traversal reads a level L-2 node as one 4^3 brick (svdag_leaf gathers
   the eight grids of an inner node when the leaves are 2^3, or the C++ walk fetches only
   the grids its ray enters: svdag_leaf_blocks, svdag_leaf_block). The root node is at
   word 2. */
#ifndef SSV_SVDAG_LAYOUT_H
#define SSV_SVDAG_LAYOUT_H
#include "structures/common/layout_shim.h"

#define SVDAG_ROOT_WORD 2u
#define SVDAG_FLAG_LEAF2 8u

/* Field packers, used by the encoder so the bits are written where this header reads them. */
SSV_FUNC ssv_uint svdag_pack_flags(ssv_uint root_tag, ssv_uint leaf2) { return root_tag | (leaf2 != 0u ? SVDAG_FLAG_LEAF2 : 0u); }
/* The header word of an inner node: mask, and for USSVDAG each present slot's tag. */
SSV_FUNC ssv_uint svdag_pack_tag(ssv_uint slot, ssv_uint tag) { return tag << (8u + 3u * slot); }

SSV_FUNC ssv_uint svdag_root(SSV_BUF buf) { return SVDAG_ROOT_WORD; }
SSV_FUNC ssv_uint svdag_root_tag(SSV_BUF buf) { return ssv_read_head32(buf, 1u) & 7u; }

SSV_FUNC ssv_uint svdag_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  return ssv_read32(buf, node) & 0xFFu;
}

/* 1 if child `slot` is present: the traversal's test at every descent (a whole mask is
   only needed to list the children). */
SSV_FUNC ssv_uint svdag_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return (ssv_read32(buf, node) >> slot) & 1u;
}
/* Word index of the pointer to child `slot` (which must be present). */
SSV_FUNC ssv_uint svdag_pointer_word(ssv_uint header, ssv_uint node, ssv_uint slot) {
  return node + 1u + ssv_popcount(header & 0xFFu & ((1u << slot) - 1u));
}

SSV_FUNC ssv_uint svdag_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint header = ssv_read32(buf, node);
  tag = 0u;
  return ssv_read32(buf, svdag_pointer_word(header, node, slot));
}

SSV_FUNC ssv_uint svdag_leaf2(SSV_BUF buf) { return (ssv_read_head32(buf, 1u) & SVDAG_FLAG_LEAF2) != 0u ? 1u : 0u; }

/* The 4^3 brick of the level L-2 node at `node`: stored, or gathered from its 2^3 grids,
   each mirrored by its pointer's tag (header padding, 0 in SVDAG). Byte s = child slot s. */
SSV_FUNC void svdag_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  if (svdag_leaf2(buf) == 0u) {
    lo = ssv_read32(buf, node);
    hi = ssv_read32(buf, node + 1u);
    return;
  }
  ssv_uint header = ssv_read32(buf, node);
  ssv_uint w0 = 0u;
  ssv_uint w1 = 0u;
  ssv_uint p = node + 1u;
  /* The present slots only, lowest first: their pointers are stored in that order. */
  for (ssv_uint m = header & 0xFFu; m != 0u; m = m & (m - 1u)) {
    ssv_uint s = ssv_findlsb(m);
    ssv_uint g = ssv_reflect8(ssv_read32(buf, ssv_read32(buf, p)) & 0xFFu, (header >> (8u + 3u * s)) & 7u);
    p = p + 1u;
    if (s < 4u)
      w0 = w0 | (g << (8u * s));
    else
      w1 = w1 | (g << (8u * (s - 4u)));
  }
  lo = w0;
  hi = w1;
}

/* The brick of svdag_leaf one 2^3 grid at a time, for a walk that reads only the grids
   its ray enters (traverse.h, FMT_LEAF_BLOCKS): the stored slots of the present grids
   with 2^3 leaves (0 with 4^3 bricks: read whole), and present grid k, as svdag_leaf
   places it in byte k. */
SSV_FUNC ssv_uint svdag_leaf_blocks(SSV_BUF buf, ssv_uint node) {
  return svdag_leaf2(buf) != 0u ? ssv_read32(buf, node) & 0xFFu : 0u;
}
SSV_FUNC ssv_uint svdag_leaf_block(SSV_BUF buf, ssv_uint node, ssv_uint k) {
  ssv_uint header = ssv_read32(buf, node);
  ssv_uint grid = ssv_read32(buf, ssv_read32(buf, svdag_pointer_word(header, node, k))) & 0xFFu;
  return ssv_reflect8(grid, (header >> (8u + 3u * k)) & 7u);
}

#endif
