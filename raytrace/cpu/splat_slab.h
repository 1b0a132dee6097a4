#pragma once
// A node's slab for the splat pass (splat.h): two parallel planes n.x = lo and n.x = hi
// (n three small integers, x voxel coordinates relative to the node's low corner) with
// every voxel of the node between them. Beside the node's box it bounds a flat patch of
// surface at any angle: a box of a patch tilted against the axes is as deep as the patch
// is wide, the slab about as deep as the patch is rough, so a pixel's start (its entry
// into box and slab) lies nearer its hit.
//
// Built bottom-up with the boxes (splat_boxes): a node one level above the bricks takes the
// normal of its voxels' best-fitting plane (the least eigenvector of their covariance), a
// higher node the mean of its children's normals; either way its lo and hi are the exact
// extremes of n.x over its children's regions (a brick's voxels; a higher child's box cut by
// its slab, by linear-programming duality below), rounded outwards to integers, so any
// direction gives a safe slab and the normal's choice decides only how thin it is.
//
// Packed in 64 bits:
//   bits  0-23  n[0], n[1], n[2]: 8-bit two's complement each (0, 0, 0: no slab)
//   bits 24-43  lo: (lo - base) / u rounded down
//   bits 44-63  hi: (hi - base) / u rounded up
// with base = side * (sum of the negative n[a]) (the least n.x inside the node) and
// u = 1 + (|n|_1 side >> 19), so both fit 20 bits and the unpacked slab holds the packed one.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "structures/common/layout_shim.h"  // ssv_uint

namespace ssv::rt {

struct NodeSlab {
  int n[3] = {0, 0, 0};
  int64_t lo = 0, hi = 0;
  bool none() const { return n[0] == 0 && n[1] == 0 && n[2] == 0; }
  int64_t l1() const { return int64_t(std::abs(n[0])) + std::abs(n[1]) + std::abs(n[2]); }
};

inline uint64_t pack_slab(const NodeSlab& s, int64_t side) {
  if (s.none()) return 0;
  int64_t base = 0;
  for (int a = 0; a < 3; ++a) base += std::min(0, s.n[a]) * side;
  const int64_t range = s.l1() * side, u = 1 + (range >> 19);
  const int64_t lo = std::clamp<int64_t>(s.lo - base, 0, range), hi = std::clamp<int64_t>(s.hi - base, 0, range);
  uint64_t v = 0;
  for (int a = 0; a < 3; ++a) v |= uint64_t(uint8_t(int8_t(s.n[a]))) << (8 * a);
  return v | uint64_t(lo / u) << 24 | uint64_t((hi + u - 1) / u) << 44;
}
inline NodeSlab unpack_slab(uint64_t v, int64_t side) {
  NodeSlab s;
  for (int a = 0; a < 3; ++a) s.n[a] = int8_t(uint8_t(v >> (8 * a)));
  if (s.none()) return s;
  int64_t base = 0;
  for (int a = 0; a < 3; ++a) base += std::min(0, s.n[a]) * side;
  const int64_t u = 1 + ((s.l1() * side) >> 19);
  s.lo = base + int64_t((v >> 24) & 0xFFFFFu) * u;
  s.hi = base + int64_t((v >> 44) & 0xFFFFFu) * u;
  return s;
}

// How transform `state` maps a node's stored frame to the walk's (for boxes and slabs):
// actual axis a is stored axis axis[a], mirrored (x -> side - x) where mirror[a].
struct AxisMap {
  int axis[3];
  bool mirror[3];
};
template <class T>
AxisMap axis_map(ssv_uint state) {
  AxisMap m{};
  const ssv_uint s0 = T::slot_of(state, 0);
  for (int a = 0; a < 3; ++a) {
    const ssv_uint bit = T::slot_of(state, 1u << a) ^ s0;
    m.axis[a] = bit == 1u ? 0 : bit == 2u ? 1 : 2;
    m.mirror[a] = (s0 & bit) != 0u;
  }
  return m;
}
// The stored slab seen in the walk's frame: stored n.xs = sum over actual axes a of
// n[axis[a]] (mirror[a] ? side - x[a] : x[a]).
inline NodeSlab transform_slab(const AxisMap& m, int64_t side, const NodeSlab& s) {
  if (s.none()) return s;
  NodeSlab o;
  int64_t c = 0;
  for (int a = 0; a < 3; ++a) {
    const int ns = s.n[m.axis[a]];
    o.n[a] = m.mirror[a] ? -ns : ns;
    if (m.mirror[a]) c += int64_t(ns) * side;
  }
  o.lo = s.lo - c, o.hi = s.hi - c;
  return o;
}
// The packed slab of the node at cell (x, y, z) of side `side`, seen through the axis map
// of its transform, in grid coordinates (the splat's frame).
inline NodeSlab slab_in_walk_frame(uint64_t packed, const AxisMap& m, int64_t side, uint32_t x, uint32_t y, uint32_t z) {
  NodeSlab s = transform_slab(m, side, unpack_slab(packed, side));
  if (s.none()) return s;
  const int64_t shift = (int64_t(s.n[0]) * x + int64_t(s.n[1]) * y + int64_t(s.n[2]) * z) * side;
  s.lo += shift, s.hi += shift;
  return s;
}
// A direction of the walk's frame in the stored one, and the constant c with
// v.x = c + vs.xs for every point (x in the walk's frame, xs in the stored one).
inline double direction_to_stored(const AxisMap& m, int64_t side, const double v[3], double vs[3]) {
  double c = 0;
  for (int a = 0; a < 3; ++a) {
    vs[m.axis[a]] = m.mirror[a] ? -v[a] : v[a];
    if (m.mirror[a]) c += v[a] * double(side);
  }
  return c;
}

// max of v.x over the box [lo, hi].
inline double box_support(const double v[3], const int64_t lo[3], const int64_t hi[3]) {
  double h = 0;
  for (int a = 0; a < 3; ++a) h += std::max(v[a] * double(lo[a]), v[a] * double(hi[a]));
  return h;
}
// max of v.x over the box cut by the slab. By duality, for any real l, v.x = (v - l n).x +
// l n.x <= box_support(v - l n) + (l >= 0 ? l hi : l lo); the bound is convex and piecewise
// linear in l with its kinks at l = 0 and l = v[a] / n[a], and its least value is the maximum.
inline double region_support(const double v[3], const int64_t lo[3], const int64_t hi[3], const NodeSlab& s) {
  double best = box_support(v, lo, hi);
  if (s.none()) return best;
  for (int k = 0; k < 3; ++k) {
    if (s.n[k] == 0) continue;
    const double l = v[k] / double(s.n[k]);
    const double w[3] = {v[0] - l * s.n[0], v[1] - l * s.n[1], v[2] - l * s.n[2]};
    best = std::min(best, box_support(w, lo, hi) + (l >= 0 ? l * double(s.hi) : l * double(s.lo)));
  }
  return best;
}

// The least eigenvector of a symmetric 3x3 matrix (cyclic Jacobi rotations).
inline void least_eigenvector(double m[3][3], double out[3]) {
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 12; ++sweep) {
    const double off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    if (off < 1e-24 * (m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2]) + 1e-300) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (m[p][q] == 0) continue;
        const double theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // m = J^T m J
          const double mkp = m[k][p], mkq = m[k][q];
          m[k][p] = c * mkp - s * mkq, m[k][q] = s * mkp + c * mkq;
        }
        for (int k = 0; k < 3; ++k) {
          const double mpk = m[p][k], mqk = m[q][k];
          m[p][k] = c * mpk - s * mqk, m[q][k] = s * mpk + c * mqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq, v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int least = 0;
  for (int k = 1; k < 3; ++k)
    if (m[k][k] < m[least][least]) least = k;
  for (int a = 0; a < 3; ++a) out[a] = v[a][least];
}

// Three small integers along v (the largest component +-127), or none for v = 0.
inline void quantize_normal(const double v[3], int n[3]) {
  const double big = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  for (int a = 0; a < 3; ++a) n[a] = big > 0 ? int(std::lround(127.0 * v[a] / big)) : 0;
}

}  // namespace ssv::rt
