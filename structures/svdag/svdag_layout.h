/* SVDAG layout (Kampe et al. 2013), shared by the encoder, the C++ decoder and the GLSL
   tracer. Also the layout of USSVDAG (structures/ussvdag/ussvdag_layout.h), which puts
   reflection tags in the header padding.

   Buffer of 32-bit words:
     word 0            node count of the buffer's inner levels (informational)
     word 1            reflection tag of the root pointer (bits 0-2; 0 for SVDAG)
     word 2 ...        inner nodes of levels 0 .. L-3, level by level, then the leaves

   Inner node (levels 0 .. L-3), 1 + k words for k children:
     31                    8 7          0
     +----------------------+------------+
     | padding: 0 (SVDAG)   | child mask |   header: bit s set = child slot s present
     +----------------------+------------+
     | word index of the first present child      |   absolute, into this buffer
     | ... one word per present child, slot order |
   Leaf (level L-2), a 4^3 brick of 64 voxels in 2 words:
     word 0: voxels 0-31, word 1: voxels 32-63 (bit = 6-bit local Morton index)
   The root node is at word 2. */
#ifndef SSV_SVDAG_LAYOUT_H
#define SSV_SVDAG_LAYOUT_H
#include "structures/common/layout_shim.h"

#define SVDAG_ROOT_WORD 2u

SSV_FUNC ssv_uint svdag_root(SSV_BUF buf) { return SVDAG_ROOT_WORD; }
SSV_FUNC ssv_uint svdag_root_tag(SSV_BUF buf) { return ssv_read32(buf, 1u) & 7u; }

SSV_FUNC ssv_uint svdag_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  return ssv_read32(buf, node) & 0xFFu;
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

SSV_FUNC void svdag_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  lo = ssv_read32(buf, node);
  hi = ssv_read32(buf, node + 1u);
}

#endif
