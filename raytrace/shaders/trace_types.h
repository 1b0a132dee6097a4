/* Ray and hit records shared by the C++ and GLSL tracers (see traverse.h). In GLSL the
   program defines SSV_PRECISE as `precise` and SSV_INF as +infinity before including. */
#ifndef SSV_TRACE_TYPES_H
#define SSV_TRACE_TYPES_H
#define SSV_TRACE_MAX_LEVELS 24

struct SsvRay {
  /* Origin and direction in grid space (voxel cell i spans [i, i+1) per axis), and the
     reciprocal direction computed by the caller (1/d, +/-inf for d = +/-0). */
  float ox, oy, oz, dx, dy, dz, ix, iy, iz;
  float tmax;
};

struct SsvHit {
  uint hit;                   /* 1 when a voxel was hit */
  uint x, y, z;               /* the voxel, in grid coordinates */
  float t;                    /* ray parameter at entry into the voxel */
  uint axis;                  /* axis of the face it entered through, 3 if the origin was inside */
  uint iterations;            /* loop iterations taken */
  uint bound_reached;         /* 1 if the iteration bound stopped the walk (never expected) */
};

/* What a walk leaves for the next one: its path stack down to `depth`, the cell (walk
   frame) that stack holds, the mirror it was walked in (8: none, a cold start) and the
   last brick read (leaf_want: the stored slots of its present 2^3 grids not yet read into
   leaf_lo, leaf_hi, where the walk reads them one at a time; traverse.h, FMT_LEAF_BLOCKS).
   A walk handed the stack of a walk in the same mirror pops it to the deepest node that
   holds its own first cell, by the pop every step takes, so its iterations, hit, time and
   face are those of a cold walk; only the descents from the root that the two rays share
   are saved. The C++ tracer hands it from ray to ray along a chunk of neighbouring rays;
   GLSL starts each invocation cold (ssv_trace_from in traverse.h). */
struct SsvWalk {
  uint node[SSV_TRACE_MAX_LEVELS];
  uint state[SSV_TRACE_MAX_LEVELS];
  uint x, y, z;
  int depth;
  uint mirror;
  uint leaf_node, leaf_lo, leaf_hi, leaf_want;
};

#endif
