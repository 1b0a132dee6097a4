/* Pointerless SVO layout (Schnabel & Klein 2006): storage only, not randomly traversable.

   Buffer of 32-bit words:
     word 0          L, the number of levels
     word 1 + l      number of nodes (= bytes) of level l, for l = 0 .. L-1; a count of
                     2^32 - 1 or more is stored as SVO_COUNT_SATURATED, the exact 64-bit
                     count being the structure file header's nodes per level
     word 1 + L ...  the bytes of level 0, then level 1, ... packed 4 per word, little-endian
   Level l holds one byte per non-empty node, its child mask (at level L-1: the 2^3 voxel
   mask), in breadth-first order, which within a level is Morton order. Decoding walks
   depth-first with one sequential reader per level (structures/svo/svo_stream.h): the
   byte streams pass 2^32 bytes from 64K^3 on, beyond any 32-bit index, and are read
   from disk rather than held. */
#ifndef SSV_SVO_LAYOUT_H
#define SSV_SVO_LAYOUT_H
#include "structures/common/layout_shim.h"

#define SVO_COUNT_SATURATED 0xFFFFFFFFu

SSV_FUNC ssv_uint svo_level_count(SSV_BUF buf) { return ssv_read_head32(buf, 0u); }
SSV_FUNC ssv_uint svo_level_bytes(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 1u + level); }

#endif
