/* ESVDAG layout: the compact SSVDAG layout (structures/ssvdag/ssvdag_layout.h) over a
   graph without symmetry, so every tag is 0 and the tracer never reflects. */
#ifndef SSV_ESVDAG_LAYOUT_H
#define SSV_ESVDAG_LAYOUT_H
#include "structures/ssvdag/ssvdag_layout.h"

SSV_FUNC ssv_uint esvdag_root(SSV_BUF buf) { return ssvdag_root(buf); }
SSV_FUNC ssv_uint esvdag_root_tag(SSV_BUF buf) { return 0u; }
SSV_FUNC ssv_uint esvdag_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  return ssvdag_child_mask(buf, level, node);
}
SSV_FUNC ssv_uint esvdag_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return ssvdag_has_child(buf, level, node, slot);
}
SSV_FUNC ssv_uint esvdag_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint ignored;
  ssv_uint c = ssvdag_child(buf, level, node, slot, ignored);
  tag = 0u;
  return c;
}
SSV_FUNC void esvdag_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  ssvdag_leaf(buf, node, lo, hi);
}
SSV_FUNC ssv_uint esvdag_leaf_blocks(SSV_BUF buf, ssv_uint node) { return ssvdag_leaf_blocks(buf, node); }
SSV_FUNC ssv_uint esvdag_leaf_block(SSV_BUF buf, ssv_uint node, ssv_uint k) { return ssvdag_leaf_block(buf, node, k); }

#endif
