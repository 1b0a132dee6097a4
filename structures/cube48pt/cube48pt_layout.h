/* CUBE48PT layout: the 48-symmetry DAG of cube48 (cube48_reduce.h) with its pointers coded
   by frequency: bit-packed nodes, per-level pointer tables of the most referenced
   (child, transform) pairs under 2 or 3 index widths, direct pointers exactly as wide as their
   level needs, and runs: the children referenced by their parent only are stored next to
   each other, in the parent's frame (their pointer's transform applied to them by the
   encoder), so that they need no transform and all but the first are a short delta. No
   decompression pass: the traversal reads it as is.

   Why (crytek-sponza at 2K^3, measured on the files): SSVDAG's 1,709,230 bytes are 10%
   headers, 38% short and 32% long pointers, 21% bricks; cube48's 1,682,576 bytes 10%
   headers, 74% pointers (short 16-bit 31%, long 32-bit 42%), 16% bricks. Pointers into
   the bricks: 298,749 over 71,939 (child, transform) pairs; the top 255 pairs take 37%
   of them, the top 4,095 65%. Higher up pairs are mostly referenced once (L7: 91% of
   67,679 pairs; 48% of its 101,678 pointers go to nodes that only they reference, 32%
   are such a node's second to eighth sibling), which tables cannot help and runs can.
   Bricks have 6.2 of 8 children non-empty, so masked bricks would save less than their
   longer pointers cost: bricks stay 64-bit and are addressed by index. After the
   reframing of singly referenced nodes, only 27% of the remaining direct pointers and
   table entries into the bricks would have the identity transform even with each shared
   brick stored in its most referenced frame, so transforms stay 6 bits.

   Buffer of 32-bit words; positions are bit indices from the buffer start (bit b is bit
   b % 32 of word b / 32), or, in a relative buffer (word 1 bit 6: one of more than 2^32
   bits, 64K^3 scanned meshes), from the first word of the position's level, each level
   then starting on a 64-bit boundary and holding under 2^32 bits:
     word 0          n = L - 1 stored levels (0 .. L-2; level L-2 holds the 4^3 bricks)
     word 1          bits 0-5: transform of the root pointer; bit 6: relative; bits 7-31: 0
     words 2 + 4l .. 5 + 4l, the descriptor of level l:
       d0            bit position of the level's first node (relative: its word index)
       d1            bit position of the level's pointer table (its end of nodes;
                     relative: counted from the level's first word)
       d2            bits 0-4 w0, 5-9 w1: index widths of classes 0 and 1 of the level's
                     pointers; bits 10-15 r: delta width of a run, or (bit 22 set) bits
                     10-14 w2: index width of class 3; bits 16-21 o: offset width of a
                     direct pointer (r <= o); bit 22: class 3 is a third table class
       d3            number of table entries (at most 2^w0 + 2^w1, + 2^w2 with bit 22)
     (the brick level: d0 on a 64-bit boundary, d1 its end, d2 = d3 = 0)
     then per inner level its nodes, then its table; then the bricks; one zero word.

   Inner node at bit p, k = popcount(mask) present children:
     [p, p+8)          mask, bit s: child slot s present
     [p+8, p+8+2k)     2-bit class c_j of the j-th present child (slot order)
     then one field per present child, slot order:
       class 0         a w0-bit index i: the pointer is table entry i
       class 1         a w1-bit index i: the pointer is table entry 2^w0 + i
       class 2         a direct pointer: 6-bit transform, then o-bit offset
       class 3         transform 0, no field for it. The node's first class-3 child: an
                       o-bit offset, the run's base; any later one: an r-bit delta, its
                       offset being the base plus the delta. With bit 22 of d2 instead:
                       a w2-bit index i, the pointer is table entry 2^w0 + 2^w1 + i
   (The encoder takes, per level, runs or the third table class, whichever is smaller:
   near the bricks pointers concentrate on few pairs and runs are short.)
   Table entry j at d1 + j (6 + o): a direct pointer, the same 6 + o bits.
   An offset counts bits of the child level from its d0, or bricks (64 bits) for the brick
   level. A child's geometry is its pointer's transform (cube48_group.h) applied to the
   stored node; along a path the transforms compose (the path's after the pointer's).
   4^3 brick: 64 bits; voxel x | y << 1 | z << 2 of child slot s is bit 8 s + that index.

   Aliases (word 1 bit 7; written for cube48tr, structures/cube48tr/cube48tr_layout.h): nodes
   of level A = L-3 (the 8^3 nodes above the bricks) that are another node of that level
   shifted, voxel v of the alias being voxel v - (ux, uy, uz) of the other (empty outside
   its cube). They follow level A's table, a = bits 23-28 of A's d2, and the brick level's
   d2 counts them; alias j at (A's table end) + j (20 + a):
     [0, 8)          its child mask, in its own frame (so a node read finds it as for any)
     [8, 8+a)        offset of the node it shifts (a real node of level A)
     [8+a, 20+a)     ux + 7, uy + 7, uz + 7, four bits each (each in -7 .. 7)
   The encoder never puts an alias in a run: its frame is fixed by the node it shifts. */
#ifndef SSV_CUBE48PT_LAYOUT_H
#define SSV_CUBE48PT_LAYOUT_H
#include "structures/common/layout_shim.h"
#include "structures/cube48/cube48_layout.h"

#define CUBE48PT_DIRECT 2u
#define CUBE48PT_RUN 3u
#define CUBE48PT_TABLE3 0x400000u
#define CUBE48PT_FLAG_RELATIVE 64u
#define CUBE48PT_FLAG_ALIASES 128u

/* Field packers, used by the encoder so the bits are written where this header reads them. */
SSV_FUNC ssv_uint cube48pt_pack_widths(ssv_uint w0, ssv_uint w1, ssv_uint r, ssv_uint o) {
  return w0 | (w1 << 5u) | (r << 10u) | (o << 16u);
}

/* w bits (0..32) at bit position pos of a level whose positions count from word `base`;
   the buffer ends with a zero word so pos + w may reach its last bit. */
SSV_FUNC ssv_uint cube48pt_bits(SSV_BUF buf, ssv_uint base, ssv_uint pos, ssv_uint w) {
  ssv_uint i = base + (pos >> 5u);
  ssv_uint sh = pos & 31u;
  ssv_uint v = ssv_read32(buf, i) >> sh;
  if (sh != 0u && sh + w > 32u) v |= ssv_read32(buf, i + 1u) << (32u - sh);
  return w >= 32u ? v : v & ((1u << w) - 1u);
}

SSV_FUNC ssv_uint cube48pt_level_count(SSV_BUF buf) { return ssv_read_head32(buf, 0u); }
SSV_FUNC ssv_uint cube48pt_relative(SSV_BUF buf) { return (ssv_read_head32(buf, 1u) & CUBE48PT_FLAG_RELATIVE) != 0u ? 1u : 0u; }
/* The word the level's positions count from: 0, or its first word in a relative buffer. */
SSV_FUNC ssv_uint cube48pt_base(SSV_BUF buf, ssv_uint level) {
  return cube48pt_relative(buf) != 0u ? ssv_read_head32(buf, 2u + 4u * level) : 0u;
}
/* Position of the level's first node: its d0, or 0 in a relative buffer. */
SSV_FUNC ssv_uint cube48pt_level_start(SSV_BUF buf, ssv_uint level) {
  return cube48pt_relative(buf) != 0u ? 0u : ssv_read_head32(buf, 2u + 4u * level);
}
SSV_FUNC ssv_uint cube48pt_table_start(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 3u + 4u * level); }
SSV_FUNC ssv_uint cube48pt_widths(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 4u + 4u * level); }
SSV_FUNC ssv_uint cube48pt_table_size(SSV_BUF buf, ssv_uint level) { return ssv_read_head32(buf, 5u + 4u * level); }
SSV_FUNC ssv_uint cube48pt_root(SSV_BUF buf) { return cube48pt_level_start(buf, 0u); }
SSV_FUNC ssv_uint cube48pt_root_tag(SSV_BUF buf) { return ssv_read_head32(buf, 1u) & 63u; }

SSV_FUNC ssv_uint cube48pt_offset_bits(ssv_uint widths) { return (widths >> 16u) & 63u; }
/* 1 if class 3 of the level is a run, 0 if it is the third table class. */
SSV_FUNC ssv_uint cube48pt_has_runs(ssv_uint widths) { return (widths & CUBE48PT_TABLE3) == 0u ? 1u : 0u; }
SSV_FUNC ssv_uint cube48pt_delta_bits(ssv_uint widths) { return (widths >> 10u) & 63u; }

SSV_FUNC ssv_uint cube48pt_has_aliases(SSV_BUF buf) { return (ssv_read_head32(buf, 1u) & CUBE48PT_FLAG_ALIASES) != 0u ? 1u : 0u; }
/* a: the width of an alias's node offset (bits 23-28 of level A's packed widths). */
SSV_FUNC ssv_uint cube48pt_alias_bits(ssv_uint widths) { return (widths >> 23u) & 63u; }
/* Position of the level's first alias: the end of its table. */
SSV_FUNC ssv_uint cube48pt_alias_start(SSV_BUF buf, ssv_uint level) {
  return cube48pt_table_start(buf, level) + cube48pt_table_size(buf, level) * (6u + ((cube48pt_widths(buf, level) >> 16u) & 63u));
}

/* Width of a class-c field under the level's packed widths (a run's first field excepted). */
SSV_FUNC ssv_uint cube48pt_field_bits(ssv_uint widths, ssv_uint c) {
  if (c == CUBE48PT_DIRECT) return 6u + cube48pt_offset_bits(widths);
  if (c == CUBE48PT_RUN && cube48pt_has_runs(widths) != 0u) return cube48pt_delta_bits(widths);
  return (widths >> (5u * (c == CUBE48PT_RUN ? 2u : c))) & 31u;
}

/* Bits taken by the fields of the first j children whose classes are the 2j bits of
   `codes`, counted per class with masks instead of a loop; a run's first field is an
   offset. */
SSV_FUNC ssv_uint cube48pt_fields_bits(ssv_uint widths, ssv_uint codes, ssv_uint j) {
  ssv_uint m = codes & ((1u << (2u * j)) - 1u);
  ssv_uint n3 = ssv_popcount(m & (m >> 1u) & 0x5555u);
  ssv_uint n1 = ssv_popcount(m & ~(m >> 1u) & 0x5555u);
  ssv_uint n2 = ssv_popcount((m >> 1u) & ~m & 0x5555u);
  ssv_uint n0 = j - n1 - n2 - n3;
  ssv_uint first = n3 > 0u && cube48pt_has_runs(widths) != 0u ? cube48pt_offset_bits(widths) - cube48pt_delta_bits(widths) : 0u;
  return n0 * cube48pt_field_bits(widths, 0u) + n1 * cube48pt_field_bits(widths, 1u) +
         n2 * cube48pt_field_bits(widths, 2u) + n3 * cube48pt_field_bits(widths, 3u) + first;
}

/* The index among the first j children of the first class-3 one, or 8 if none. */
SSV_FUNC ssv_uint cube48pt_run_first(ssv_uint codes, ssv_uint j) {
  ssv_uint m = codes & (codes >> 1u) & 0x5555u & ((1u << (2u * j)) - 1u);
  return m == 0u ? 8u : ssv_popcount((m & (0u - m)) - 1u) >> 1u;
}

/* Size in bits of the inner node at bit `node` of `level`. */
SSV_FUNC ssv_uint cube48pt_node_bits(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  ssv_uint base = cube48pt_base(buf, level);
  ssv_uint k = ssv_popcount(cube48pt_bits(buf, base, node, 8u));
  ssv_uint codes = cube48pt_bits(buf, base, node + 8u, 2u * k);
  return 8u + 2u * k + cube48pt_fields_bits(cube48pt_widths(buf, level), codes, k);
}

SSV_FUNC ssv_uint cube48pt_child_mask(SSV_BUF buf, ssv_uint level, ssv_uint node) {
  return cube48pt_bits(buf, cube48pt_base(buf, level), node, 8u);
}

SSV_FUNC ssv_uint cube48pt_has_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot) {
  return (cube48pt_bits(buf, cube48pt_base(buf, level), node, 8u) >> slot) & 1u;
}

/* Bit position of stored child `slot` (present) of the inner node at bit `node` of
   `level`, and the pointer's transform in `tag`. */
SSV_FUNC ssv_uint cube48pt_child(SSV_BUF buf, ssv_uint level, ssv_uint node, ssv_uint slot, SSV_OUT(ssv_uint) tag) {
  ssv_uint base = cube48pt_base(buf, level);
  ssv_uint mask = cube48pt_bits(buf, base, node, 8u);
  ssv_uint k = ssv_popcount(mask);
  ssv_uint j = ssv_popcount(mask & ((1u << slot) - 1u));
  ssv_uint codes = cube48pt_bits(buf, base, node + 8u, 2u * k);
  ssv_uint widths = cube48pt_widths(buf, level);
  ssv_uint c = (codes >> (2u * j)) & 3u;
  ssv_uint head = node + 8u + 2u * k;
  ssv_uint p = head + cube48pt_fields_bits(widths, codes, j);
  ssv_uint o = cube48pt_offset_bits(widths);
  ssv_uint offset;
  ssv_uint runs = cube48pt_has_runs(widths);
  if (c != CUBE48PT_DIRECT && (c != CUBE48PT_RUN || runs == 0u)) {
    ssv_uint i = cube48pt_bits(buf, base, p, cube48pt_field_bits(widths, c));
    if (c > 0u) i += 1u << (widths & 31u);
    if (c > 1u) i += 1u << ((widths >> 5u) & 31u);
    p = cube48pt_table_start(buf, level) + i * (6u + o);
  }
  if (c == CUBE48PT_RUN && runs != 0u) {
    tag = 0u;
    ssv_uint first = cube48pt_run_first(codes, j);
    if (first == 8u) {
      offset = cube48pt_bits(buf, base, p, o);
    } else {
      ssv_uint run_base = cube48pt_bits(buf, base, head + cube48pt_fields_bits(widths, codes, first), o);
      offset = run_base + cube48pt_bits(buf, base, p, cube48pt_delta_bits(widths));
    }
  } else {
    tag = cube48pt_bits(buf, base, p, 6u);
    offset = cube48pt_bits(buf, base, p + 6u, o);
  }
  ssv_uint child_level = level + 1u;
  ssv_uint scale = child_level + 1u == cube48pt_level_count(buf) ? 64u : 1u;
  return cube48pt_level_start(buf, child_level) + offset * scale;
}

/* The 4^3 brick at bit `node` (64-bit aligned) of level L-2, in its stored frame. */
SSV_FUNC void cube48pt_leaf(SSV_BUF buf, ssv_uint node, SSV_OUT(ssv_uint) lo, SSV_OUT(ssv_uint) hi) {
  ssv_uint w = cube48pt_base(buf, cube48pt_level_count(buf) - 1u) + (node >> 5u);
  lo = ssv_read32(buf, w);
  hi = ssv_read32(buf, w + 1u);
}

/* The traversal's transform interface: cube48's group. */
SSV_FUNC ssv_uint cube48pt_compose(ssv_uint a, ssv_uint b) { return cube48_compose(a, b); }
SSV_FUNC ssv_uint cube48pt_slot(ssv_uint state, ssv_uint a) { return cube48_slot(state, a); }

#endif
