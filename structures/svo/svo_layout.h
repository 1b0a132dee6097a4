/* Pointerless SVO layout (Schnabel & Klein 2006): storage only, not randomly traversable.

   Buffer of 32-bit words:
     word 0          L, the number of levels
     word 1 + l      number of nodes (= bytes) of level l, for l = 0 .. L-1
     word 1 + L ...  the bytes of level 0, then level 1, ... packed 4 per word, little-endian
   Level l holds one byte per non-empty node, its child mask (at level L-1: the 2^3 voxel
   mask), in breadth-first order, which within a level is Morton order. Decoding walks
   depth-first with one cursor per level. */
#ifndef SSV_SVO_LAYOUT_H
#define SSV_SVO_LAYOUT_H
#include "structures/common/layout_shim.h"

SSV_FUNC ssv_uint svo_level_count(SSV_BUF buf) { return ssv_read32(buf, 0u); }
SSV_FUNC ssv_uint svo_level_bytes(SSV_BUF buf, ssv_uint level) { return ssv_read32(buf, 1u + level); }
/* Byte j of the concatenated level streams. */
SSV_FUNC ssv_uint svo_byte(SSV_BUF buf, ssv_uint j) {
  ssv_uint base = 1u + svo_level_count(buf);
  return (ssv_read32(buf, base + (j >> 2u)) >> (8u * (j & 3u))) & 0xFFu;
}

#endif
