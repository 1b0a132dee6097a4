/* One ray traversal for every traversable format, valid C++ and GLSL 4.50.

   A hierarchical DDA over the octree with a full path stack: the ray walks the voxel
   cells it crosses in order, but whenever the cell lies in an empty node it jumps to the
   node's exit in one step. Every plane crossing time is computed by one expression,
   t = (p - o) * inv_d, with correctly rounded float operations only (SSV_PRECISE stops
   GLSL contracting them), so the C++ and GLSL tracers and the flat reference DDA in the
   tests take identical decisions, bit for bit. Crossings with equal t on several axes
   happen together (no axis bias).

   The traversal only calls the format interface, bound by the includer:
     FMT_ROOT(buf), FMT_ROOT_TAG(buf), FMT_HAS_CHILD(buf, level, node, slot),
     FMT_CHILD(buf, level, node, slot, tag), FMT_LEAF(buf, node, lo, hi)
   and, for a format whose pointer transforms are not only the 8 reflections,
     FMT_COMPOSE(state, tag)  the state of a child: the path's transform after the pointer's
     FMT_SLOT(state, a)       the stored slot that actual slot a of a node seen through
                              `state` holds (a leaf voxel maps bit plane by bit plane)
   which default to the reflections' XOR. A state is a transform of the stored node into
   the walk's frame; the ray's mirror is composed onto the root's tag as a reflection.
   the shims SSV_PRECISE and SSV_INF, SSV_TFUNC, the qualifier of its functions (static inside the C++ template that
   includes it, empty in GLSL), and SSV_INOUT(T), a parameter passed both ways (T& in C++, inout T in GLSL). Rays with negative direction components are mirrored into
   the positive octant, and the mirror is applied as a reflection of the root (the same
   mechanism as the SSVDAG tags), so the walk itself only ever moves forward. */

#include "raytrace/shaders/trace_types.h"

/* SSV_BRICK_WALK (the C++ tracer sets it): inside a brick the walk steps voxel by voxel
   in a plain DDA of its own, the next plane time of each axis kept and one recomputed a
   step, instead of a pass of the whole loop (pop, descent, exit step) per empty voxel or
   2^3 block. Both take the same cells (a cell on an axis is the largest with tplane(c) <=
   t; every axis whose plane the ray crosses at the least time steps with it), so the hit,
   its time and its face are the same bit for bit, and the steps are counted as the passes
   would be, so the loop counts agree too. GLSL keeps the one pass: on llvmpipe's SIMD lanes the inner loop made
   frames 6-7 % slower (raytrace/profile_stops.md, "Stop 29"). */
#ifndef SSV_BRICK_WALK
#define SSV_BRICK_WALK 0
#endif
/* FMT_LEAF_BLOCKS(buf, node), FMT_LEAF_BLOCK(buf, node, k), FMT_HAS_LEAF_BLOCKS (the C++
   tracer binds them for the layouts that give them): a brick that FMT_LEAF would gather
   from its 2^3 grids (a pointer and a word each) is read one grid at a time instead, when
   the ray first enters it: FMT_LEAF_BLOCKS gives the stored slots of its present grids (0:
   a brick stored whole, read by FMT_LEAF), FMT_LEAF_BLOCK grid k as FMT_LEAF places it in
   byte k. A ray crosses a few of a brick's grids, so most are never read; the brick's bits
   are the same wherever the walk looks, so every hit, time, face and loop count is the
   gathering walk's. GLSL keeps the gather: on llvmpipe the reads one grid at a time made
   frames 7-13 % slower (raytrace/profile_stops2.md, "Stop 36"). */
#ifndef FMT_HAS_LEAF_BLOCKS
#define FMT_HAS_LEAF_BLOCKS false
#define FMT_LEAF_BLOCKS(buf, node) 0u
#define FMT_LEAF_BLOCK(buf, node, k) 0u
#endif
#ifndef FMT_COMPOSE
#define FMT_COMPOSE(state, tag) ((state) ^ (tag))
#endif
#ifndef FMT_SLOT
#define FMT_SLOT(state, a) ((a) ^ (state))
#endif

SSV_TFUNC float ssv_tplane(float p, float o, float inv) {
  SSV_PRECISE float t = (p - o) * inv;
  return t;
}

/* Largest cell c in [lo, hi] with c == lo or tplane(c) <= t: the cell the ray is in on
   this axis at time t. Starts from an estimate and corrects it with the exact predicate
   (monotone in c, as rounding is), so the estimate's rounding never matters. The clamp
   comes first (a NaN or infinite estimate becomes lo), then the conversion truncates a
   value >= 0, which is its floor: no floor call, and always a defined conversion. */
SSV_TFUNC int ssv_cell_at(float o, float d, float inv, float t, int lo, int hi) {
  float e = o + t * d;
  int c = int(clamp(e, float(lo), float(hi)));
  while (c < hi && ssv_tplane(float(c + 1), o, inv) <= t) c = c + 1;
  while (c > lo && ssv_tplane(float(c), o, inv) > t) c = c - 1;
  return c;
}

/* Cell c on an axis whose bits above b are known (the cell's, the rest ignored): bit b
   of the largest cell with tplane(c) <= t, by that predicate at the plane halfway, with
   the bits below b cleared. For an axis that moves (finite inv) the predicate is
   monotone in c and holds at the walk's starting cell, so bit by bit from the top this
   finds what ssv_cell_at finds over the cube. */
SSV_TFUNC int ssv_cell_bit(int c, int b, float o, float inv, float t) {
  int m = ((c >> (b + 1)) << (b + 1)) | (1 << b);
  return ssv_tplane(float(m), o, inv) <= t ? m : m - (1 << b);
}

/* What a walk that finds nothing returns before its first iteration (a ray that misses
   the cube, or one whose start is past its end), and what the C++ driver gives a ray the
   splat found to hit nothing without walking it. */
SSV_TFUNC SsvHit ssv_no_hit() {
  SsvHit h;
  h.hit = 0u;
  h.x = 0u;
  h.y = 0u;
  h.z = 0u;
  h.t = 0.0;
  h.axis = 3u;
  h.iterations = 0u;
  h.bound_reached = 0u;
  return h;
}

/* The walk in the mirrored frame: all directions >= 0, inv finite or +inf. Returns the
   voxel in mirrored coordinates; the caller maps it back.

   tstart: a time (ray parameter) before which the ray is known to hit nothing, from the
   beam pass (beam.h), or 0. The walk then starts at the cells the ray is in at that
   time, found by the same plane-time predicate the walk keeps at every step (cell c on
   an axis is the largest with tplane(c) <= t), so from its first exit on it takes the
   same steps, with the same times, as the walk from the grid entry: the hit, its time
   and its axis are the same, bit for bit; only the iterations are fewer. tstart must not
   be past the voxel hit (the beam pass keeps a margin of two voxels); where its rounding
   puts the start inside that voxel, whose entry face the walk did not see, the walk
   starts again from the grid entry. */
SSV_TFUNC SsvHit ssv_walk(SSV_BUF buf, uint levels, SsvRay ray, float tstart, SSV_INOUT(SsvWalk) w) {
  SsvHit h = ssv_no_hit();
  int n = int(1u << levels);
  float fn = float(n);
  uint mirror = 0u;
  float o[3];
  float d[3];
  float inv[3];
  o[0] = ray.ox; o[1] = ray.oy; o[2] = ray.oz;
  d[0] = ray.dx; d[1] = ray.dy; d[2] = ray.dz;
  inv[0] = ray.ix; inv[1] = ray.iy; inv[2] = ray.iz;
  for (int a = 0; a < 3; ++a) {
    if (d[a] < 0.0) {
      mirror |= 1u << uint(a);
      o[a] = fn - o[a];
      d[a] = -d[a];
      inv[a] = -inv[a];
    } else if (d[a] == 0.0) {
      d[a] = 0.0;
      inv[a] = SSV_INF;
    }
  }
  /* Entry into the grid cube, then re-origin the ray there so that far origins keep
     full precision inside the grid. */
  float tin = 0.0;
  int entry = 3;
  for (int a = 0; a < 3; ++a) {
    if (o[a] >= fn) return h;
    if (o[a] < 0.0) {
      float t = ssv_tplane(0.0, o[a], inv[a]);
      if (t > tin) {
        tin = t;
        entry = a;
      }
    }
  }
  if (!(tin <= ray.tmax)) return h;
  int cell[3];
  for (int a = 0; a < 3; ++a) {
    if (a == entry) {
      o[a] = 0.0;
      cell[a] = 0;
    } else {
      SSV_PRECISE float p = o[a] + tin * d[a];
      o[a] = p;
      if (!(o[a] < fn)) return h;
      if (o[a] < 0.0) o[a] = 0.0;
      /* In [0, n) here, so the truncation is the floor. */
      cell[a] = int(o[a]);
    }
  }
  float tlimit = ray.tmax - tin;
  float t = 0.0;
  int cell0[3];
  cell0[0] = cell[0];
  cell0[1] = cell[1];
  cell0[2] = cell[2];
  bool late = false;
  if (tstart > tin) {
    late = true;
    SSV_PRECISE float t0 = tstart - tin;
    if (!(t0 <= tlimit)) return h;
    for (int a = 0; a < 3; ++a) {
      /* The ray left the grid before t0, so it hits nothing. */
      if (ssv_tplane(fn, o[a], inv[a]) <= t0) return h;
      cell[a] = ssv_cell_at(o[a], d[a], inv[a], t0, 0, n - 1);
    }
    t = t0;
  }
  int leaf = int(levels) - 2;
  /* The path stack is the hand-over's own (w.node, w.state): the next walk starts from it
     with no copy in or out (GLSL's inout copies it; its invocations start cold anyway). */
  w.node[0] = FMT_ROOT(buf);
  w.state[0] = FMT_COMPOSE(mirror, FMT_ROOT_TAG(buf));
  int depth = 0;
  /* The last brick read: a ray takes several steps inside one brick, and a format may
     assemble a brick from several words (2^3 leaves), so it is fetched once per node. */
  uint leaf_node = 0xFFFFFFFFu;
  uint leaf_lo = 0u;
  uint leaf_hi = 0u;
  uint leaf_want = 0u;
  if (w.mirror == mirror) {
    depth = w.depth;
    h.x = w.x;
    h.y = w.y;
    h.z = w.z;
    leaf_node = w.leaf_node;
    leaf_lo = w.leaf_lo;
    leaf_hi = w.leaf_hi;
    leaf_want = w.leaf_want;
  }
  uint bound = 64u + 4u * (levels + 1u) * 3u * uint(n);
  /* The axes that cross planes at all (finite inv): only their cells move. */
  uint moving = (inv[0] < SSV_INF ? 1u : 0u) | (inv[1] < SSV_INF ? 2u : 0u) | (inv[2] < SSV_INF ? 4u : 0u);
  /* Cells known only above bit `unknown` on the axes of `pending` (see the exit step). */
  uint pending = 0u;
  int unknown = 0;
  /* Every exit below leaves h.x, h.y, h.z the cell (walk frame) that the stack to `depth`
     holds, which the next walk starts from. */
  while (true) {
    h.iterations += 1u;
    if (h.iterations > bound) {
      h.bound_reached = 1u;
      break;
    }
    /* Pop to the deepest stacked node that still contains the cell, in one step: the
       node at depth k holds the cells that agree with the previous one above bit
       levels - k - 1, so the highest differing bit gives the deepest such depth. Bits
       not yet found (below `unknown`) are equal in both, so they never decide it. */
    uint diff = (uint(cell[0]) ^ h.x) | (uint(cell[1]) ^ h.y) | (uint(cell[2]) ^ h.z);
    if (diff != 0u) depth = min(depth, int(levels) - 1 - findMSB(diff));
    /* Descend until the cell's voxel is found set, or an empty cube of side `size`. */
    int size = 0;
    bool restart = false;
    /* Set by the brick's walk: the ray ends inside the brick, or it left the brick (the
       cell is the next one, fully known; the pop finds where it is). */
    bool ended = false;
    bool stepped = false;
    while (size == 0) {
      /* The bit of the cell that picks the child at this depth (a leaf brick: bits 1, 0). */
      int b = int(levels) - 1 - depth;
      int bl = depth == leaf ? 0 : b;
      while (unknown > bl) {
        unknown = unknown - 1;
        for (int a = 0; a < 3; ++a)
          if ((pending & (1u << uint(a))) != 0u) cell[a] = ssv_cell_bit(cell[a], unknown, o[a], inv[a], t);
      }
      if (depth == leaf) {
        if (w.node[depth] != leaf_node) {
          leaf_want = FMT_LEAF_BLOCKS(buf, w.node[depth]);
          if (leaf_want != 0u) {
            leaf_lo = 0u;
            leaf_hi = 0u;
          } else {
            FMT_LEAF(buf, w.node[depth], leaf_lo, leaf_hi);
          }
          leaf_node = w.node[depth];
        }
        uint lo = leaf_lo;
        uint hi = leaf_hi;
        uint st = w.state[depth];
#if SSV_BRICK_WALK
        float tn[3];
        for (int a = 0; a < 3; ++a) tn[a] = ssv_tplane(float(cell[a] + 1), o[a], inv[a]);
#endif
        /* One pass, or with SSV_BRICK_WALK one per voxel of the brick the ray crosses
           (without it the condition is a constant false: no loop is left to compile). */
        do {
          uint v = uint(cell[0] & 1) | (uint(cell[1] & 1) << 1u) | (uint(cell[2] & 1) << 2u) |
                   (uint((cell[0] >> 1) & 1) << 3u) | (uint((cell[1] >> 1) & 1) << 4u) | (uint((cell[2] >> 1) & 1) << 5u);
          uint k = FMT_SLOT(st, v >> 3u);
          if (FMT_HAS_LEAF_BLOCKS && ((leaf_want >> k) & 1u) != 0u) {
            /* The ray's first entry into present grid k of this brick. */
            uint g = FMT_LEAF_BLOCK(buf, leaf_node, k);
            if (k < 4u)
              lo = lo | (g << (8u * k));
            else
              hi = hi | (g << (8u * (k - 4u)));
            leaf_want = leaf_want & ~(1u << k);
            leaf_lo = lo;
            leaf_hi = hi;
          }
          uint sv = (k << 3u) | FMT_SLOT(st, v & 7u);
          bool set = (((sv < 32u ? lo : hi) >> (sv & 31u)) & 1u) != 0u;
          if (set && late && h.iterations == 1u) {
            /* The start is already inside the voxel hit (a start time rounded onto or
               past its entry): the time and face of that entry are the walk's from the
               grid entry, so it starts again from there. */
            late = false;
            cell[0] = cell0[0];
            cell[1] = cell0[1];
            cell[2] = cell0[2];
            t = 0.0;
            depth = 0;
            h.x = 0u;
            h.y = 0u;
            h.z = 0u;
            leaf_node = 0xFFFFFFFFu;
            restart = true;
            size = 1;  /* leaves the descent; the exit step is skipped below */
          } else if (set) {
            h.hit = 1u;
            h.t = tin + t;
            /* The entry face: at the grid entry, the entry axis; after a step, the
               highest axis whose plane the ray crosses at t, as the steps crossed them
               (an axis that did not move has its plane before t, or never crosses one). */
            uint axis = uint(entry);
            if (t > 0.0) {
              for (int a = 0; a < 3; ++a)
                if (ssv_tplane(float(cell[a]), o[a], inv[a]) == t) axis = uint(a);
            }
            h.axis = axis;
            h.x = uint(cell[0]);
            h.y = uint(cell[1]);
            h.z = uint(cell[2]);
            size = 1;
          } else {
            /* The voxel's 2^3 block: empty, or not. */
            uint byte = ((k < 4u ? lo : hi) >> (8u * (k & 3u))) & 0xFFu;
#if SSV_BRICK_WALK
            /* An empty voxel: the next one, or out of the brick (to the exit step's pop,
               with every bit of the new cell known), or the ray ends in it. */
            float texit = min(tn[0], min(tn[1], tn[2]));
            h.x = uint(cell[0]);
            h.y = uint(cell[1]);
            h.z = uint(cell[2]);
            if (!(texit <= tlimit) || isinf(texit)) {
              ended = true;
              size = 1;
            } else {
              /* Counted as the one pass would count it: once per voxel, or once per empty
                 2^3 block (a step that stays in one is not counted), so the loop counts
                 stay those of GLSL. */
              bool block_empty = byte == 0u;
              bool outside = false;
              bool same_block = true;
              for (int a = 0; a < 3; ++a) {
                if (tn[a] == texit) {
                  cell[a] = cell[a] + 1;
                  if ((cell[a] & 3) == 0) outside = true;
                  if ((cell[a] & 1) == 0) same_block = false;
                  tn[a] = ssv_tplane(float(cell[a] + 1), o[a], inv[a]);
                }
              }
              t = texit;
              if (outside) {
                stepped = true;
                size = 1;
              } else if (!(same_block && block_empty)) {
                h.iterations += 1u;
              }
            }
#else
            /* An empty voxel or 2^3 block: left by the exit step below. */
            size = byte == 0u ? 2 : 1;
#endif
          }
        } while (SSV_BRICK_WALK != 0 && size == 0);
      } else {
        uint a = uint((cell[0] >> b) & 1) | (uint((cell[1] >> b) & 1) << 1u) | (uint((cell[2] >> b) & 1) << 2u);
        uint slot = FMT_SLOT(w.state[depth], a);
        if (FMT_HAS_CHILD(buf, uint(depth), w.node[depth], slot) == 0u) {
          size = 1 << b;
        } else {
          uint tag;
          uint child = FMT_CHILD(buf, uint(depth), w.node[depth], slot, tag);
          depth = depth + 1;
          w.node[depth] = child;
          w.state[depth] = FMT_COMPOSE(w.state[depth - 1], tag);
        }
      }
    }
    if (h.hit != 0u || ended) break;
    if (restart || stepped) {
      pending = 0u;
      unknown = 0;
      if (stepped) {
        bool left = false;
        for (int a = 0; a < 3; ++a)
          if (cell[a] >= n) left = true;
        if (left) break;
      }
      continue;
    }
    h.x = uint(cell[0]);
    h.y = uint(cell[1]);
    h.z = uint(cell[2]);
    /* Leave the empty cube: the earliest of its three exit planes. The axes crossing
       there step to the next cell. On the others the ray is still inside the cube, and
       where it is (below bit log2(size)) is found only if a descent needs it, one bit
       per level, by the predicate that defines the cell (ssv_cell_bit): most descents
       stop above those bits. */
    float texit = SSV_INF;
    int q[3];
    for (int a = 0; a < 3; ++a) {
      q[a] = (cell[a] & ~(size - 1)) + size;
      texit = min(texit, ssv_tplane(float(q[a]), o[a], inv[a]));
    }
    if (!(texit <= tlimit) || isinf(texit)) break;
    pending = 0u;
    bool left = false;
    for (int a = 0; a < 3; ++a) {
      if (ssv_tplane(float(q[a]), o[a], inv[a]) == texit) {
        cell[a] = q[a];
        if (cell[a] >= n) left = true;
      } else {
        pending |= 1u << uint(a);
      }
    }
    if (left) break;
    pending &= moving;
    unknown = findMSB(uint(size));
    t = texit;
  }
  w.mirror = mirror;
  w.depth = depth;
  w.x = h.x;
  w.y = h.y;
  w.z = h.z;
  w.leaf_node = leaf_node;
  w.leaf_lo = leaf_lo;
  w.leaf_hi = leaf_hi;
  w.leaf_want = leaf_want;
  if (h.hit != 0u) {
    if ((mirror & 1u) != 0u) h.x = uint(n - 1) - h.x;
    if ((mirror & 2u) != 0u) h.y = uint(n - 1) - h.y;
    if ((mirror & 4u) != 0u) h.z = uint(n - 1) - h.z;
  }
  return h;
}

/* Nothing handed over: the next walk starts from the root. */
SSV_TFUNC SsvWalk ssv_walk_cold() {
  SsvWalk w;
  w.node[0] = 0u;
  w.state[0] = 0u;
  w.x = 0u;
  w.y = 0u;
  w.z = 0u;
  w.depth = 0;
  w.mirror = 8u;
  w.leaf_node = 0xFFFFFFFFu;
  w.leaf_lo = 0u;
  w.leaf_hi = 0u;
  w.leaf_want = 0u;
  return w;
}

SSV_TFUNC SsvHit ssv_trace_from(SSV_BUF buf, uint levels, SsvRay ray, float tstart) {
  SsvWalk w = ssv_walk_cold();
  return ssv_walk(buf, levels, ray, tstart, w);
}

SSV_TFUNC SsvHit ssv_trace(SSV_BUF buf, uint levels, SsvRay ray) { return ssv_trace_from(buf, levels, ray, 0.0); }
