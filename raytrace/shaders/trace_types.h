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

#endif
