/* USSVDAG layout: the SVDAG layout (structures/svdag/svdag_layout.h) with the 24 header
   padding bits holding one 3-bit reflection tag per child slot:
     31      29 28 ...            11 10   8 7          0
     +---------+-------- ... -------+-------+------------+
     | tag s=7 |        ...         | tag 0 | child mask |
     +---------+-------- ... -------+-------+------------+
   tag of slot s: bits 8+3s .. 10+3s. Entering child s XORs its tag into the state. */
#ifndef SSV_USSVDAG_LAYOUT_H
#define SSV_USSVDAG_LAYOUT_H
#include "structures/svdag/svdag_layout.h"

SSV_FUNC ssv_uint ussvdag_root(SSV_BUF buf) { return SVDAG_ROOT_WORD; }
SSV_FUNC ssv_uint ussvdag_root_tag(SSV_BUF buf) { return ssv_read_head32(buf, 1u) & 7u; }

SSV_FUNC ssv_uint ussvdag_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  return ssv_read32(buf, node) & 0xFFu;
}

SSV_FUNC ssv_uint ussvdag_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return svdag_has_child(buf, level, node, slot);
}

SSV_FUNC ssv_uint ussvdag_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint header = ssv_read32(buf, node);
  tag = (header >> (8u + 3u * slot)) & 7u;
  return ssv_read32(buf, svdag_pointer_word(header, node, slot));
}

SSV_FUNC void ussvdag_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  svdag_leaf(buf, node, lo, hi);
}
SSV_FUNC ssv_uint ussvdag_leaf_blocks(SSV_BUF buf, ssv_uint node) { return svdag_leaf_blocks(buf, node); }
SSV_FUNC ssv_uint ussvdag_leaf_block(SSV_BUF buf, ssv_uint node, ssv_uint k) { return svdag_leaf_block(buf, node, k); }

#endif
