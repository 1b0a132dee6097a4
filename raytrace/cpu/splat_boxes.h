#pragma once
// The splat pass's table of node boxes and slabs (SplatBoxes, cpu_tracer.h), built once per
// structure before the frames (splat_boxes below); the pass itself is splat.h. Included
// through traversal.h, which defines Traversal<F> before it includes splat.h.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/splat_slab.h"
#include "raytrace/cpu/traversal.h"

namespace ssv::rt {

// Nodes at least this many levels above the bricks are filled with their voxels' box
// (splat_boxes); the bricks with their non-empty 2^3 blocks' box.
constexpr int kBoxLevelsAbove = 1;

// A box [lo, hi) per axis inside a node of side `side` (voxels, relative to its low corner),
// packed for SplatBoxes: units of max(1, side / 1024), the low corner rounded down, the high
// one up, so the unpacked box holds the packed one.
inline uint64_t pack_box(const int64_t lo[3], const int64_t hi[3], int64_t side) {
  const int64_t u = std::max<int64_t>(1, side >> 10);
  uint64_t v = 0;
  for (int a = 0; a < 3; ++a) v |= (uint64_t(lo[a] / u) | (uint64_t((hi[a] + u - 1) / u) << 10)) << (21 * a);
  return v;
}
inline void unpack_box(uint64_t v, int64_t side, int64_t lo[3], int64_t hi[3]) {
  const int64_t u = std::max<int64_t>(1, side >> 10);
  for (int a = 0; a < 3; ++a) {
    lo[a] = int64_t((v >> (21 * a)) & 1023u) * u;
    hi[a] = std::min(side, int64_t((v >> (21 * a + 10)) & 2047u) * u);
  }
}
// The box through a transform's axis map (the node seen in the walk's frame; axis_map).
inline void transform_box(const AxisMap& m, int64_t side, const int64_t lo[3], const int64_t hi[3], int64_t olo[3], int64_t ohi[3]) {
  for (int a = 0; a < 3; ++a) {
    const int sa = m.axis[a];
    if (m.mirror[a])
      olo[a] = side - hi[sa], ohi[a] = side - lo[sa];
    else
      olo[a] = lo[sa], ohi[a] = hi[sa];
  }
}

// The boxes and slabs (splat_slab.h) of the nodes of `s` at least kBoxLevelsAbove levels
// above the bricks, each box the union of its children's boxes (a brick's: of its voxels)
// through their pointers' transforms and moved to their slots, so each holds all the node's
// voxels and lies inside it: bottom-up over the DAG, each stored node once (a node between
// them and the bricks, none with kBoxLevelsAbove 1, is computed at each reference).
template <class F>
SplatBoxes splat_boxes(const Structure& s) {
  using T = Traversal<F>;
  const ssv_buf_t b{s.words().data()};
  const int levels = s.info().levels, finest = levels - 2;
  SplatBoxes out;
  // The construction graph's node counts bound the stored nodes of each level: no rehash.
  size_t kept_nodes = 0;
  for (int d = 0; d <= finest - kBoxLevelsAbove && size_t(d) < s.info().nodes_per_level.size(); ++d)
    kept_nodes += size_t(s.info().nodes_per_level[size_t(d)]);
  out.reserve(kept_nodes);
  // A brick's voxel coordinates (stored frame) from its bit index.
  auto voxel = [](ssv_uint v, int c[3]) {
    c[0] = int((v & 1) | ((v >> 3) & 1) << 1), c[1] = int(((v >> 1) & 1) | ((v >> 4) & 1) << 1);
    c[2] = int(((v >> 2) & 1) | ((v >> 5) & 1) << 1);
  };
  // What the build reads of a brick, once per stored brick (the DAG shares them): its box,
  // the moments of its voxels' centres (exact in float: 64 voxels of coordinates below 4),
  // and the voxels that may maximise a linear function over it: a voxel between two others
  // on an axis never does better than both.
  struct Brick {
    int lo[3], hi[3];
    float count, sum[3], sq[3][3];
    uint32_t first, points;  // its candidates, brick_points[first, first + points)
  };
  std::vector<Brick> bricks;
  std::vector<uint8_t> brick_points;
  SplatBoxes brick_index;  // (finest, node) -> index in bricks
  if (finest > 0 && size_t(finest) < s.info().nodes_per_level.size())
    brick_index.reserve(size_t(s.info().nodes_per_level[size_t(finest)]));
  // The index of its record (a reference would not survive the records' growth).
  auto brick = [&](ssv_uint node) -> int64_t {
    if (const uint64_t* v = brick_index.find(finest, node)) return int64_t(*v);
    ssv_uint wlo, whi;
    F::leaf(b, node, wlo, whi);
    const uint64_t bits = uint64_t(wlo) | uint64_t(whi) << 32;
    Brick k{{4, 4, 4}, {0, 0, 0}, 0, {0, 0, 0}, {}, uint32_t(brick_points.size()), 0};
    auto has = [&](int x, int y, int z) {
      if (x < 0 || y < 0 || z < 0 || x > 3 || y > 3 || z > 3) return false;
      const int v = (x & 1) | (y & 1) << 1 | (z & 1) << 2 | (x >> 1) << 3 | (y >> 1) << 4 | (z >> 1) << 5;
      return (bits >> v & 1u) != 0;
    };
    for (uint64_t w = bits; w != 0; w &= w - 1) {
      const ssv_uint v = ssv_uint(std::countr_zero(w));
      int c[3];
      voxel(v, c);
      k.count += 1;
      for (int a = 0; a < 3; ++a) {
        k.lo[a] = std::min(k.lo[a], c[a]), k.hi[a] = std::max(k.hi[a], c[a] + 1);
        k.sum[a] += float(c[a]) + 0.5f;
        for (int q = 0; q < 3; ++q) k.sq[a][q] += (float(c[a]) + 0.5f) * (float(c[q]) + 0.5f);
      }
      const bool inner = (has(c[0] - 1, c[1], c[2]) && has(c[0] + 1, c[1], c[2])) ||
                         (has(c[0], c[1] - 1, c[2]) && has(c[0], c[1] + 1, c[2])) ||
                         (has(c[0], c[1], c[2] - 1) && has(c[0], c[1], c[2] + 1));
      if (!inner) brick_points.push_back(uint8_t(c[0] | c[1] << 2 | c[2] << 4)), ++k.points;
    }
    brick_index.insert(finest, node, bricks.size());
    bricks.push_back(k);
    return int64_t(bricks.size() - 1);
  };
  struct Child {
    AxisMap m;
    int64_t off[3], lo[3], hi[3];  // its slot's corner in the parent; its box in its stored frame
    NodeSlab slab;                 // its slab in its stored frame (a brick: none)
    int64_t brick;                 // a brick's record, or -1
  };
  // max of v.x over a child's voxels (v and x in the parent's frame): a brick's exactly, a
  // higher child's over its box cut by its slab.
  auto child_support = [&](const Child& k, int64_t half, const double v[3]) {
    double vs[3];
    double h = direction_to_stored(k.m, half, v, vs);
    for (int a = 0; a < 3; ++a) h += v[a] * double(k.off[a]);
    if (k.brick < 0) return h + region_support(vs, k.lo, k.hi, k.slab);
    const Brick& r = bricks[size_t(k.brick)];
    double best = -1e300;
    const double lift = std::max(vs[0], 0.0) + std::max(vs[1], 0.0) + std::max(vs[2], 0.0);  // the voxel's best corner
    for (uint32_t i = 0; i < r.points; ++i) {
      const uint8_t c = brick_points[r.first + i];
      best = std::max(best, vs[0] * double(c & 3) + vs[1] * double(c >> 2 & 3) + vs[2] * double(c >> 4 & 3));
    }
    return h + best + lift;
  };
  // Box and slab of the node at depth d in its stored frame (a brick: no slab).
  auto box = [&](auto&& self, int d, ssv_uint node, int64_t lo[3], int64_t hi[3], NodeSlab& slab) -> void {
    const int64_t side = int64_t(1) << (levels - d);
    slab = NodeSlab{};
    if (d == finest) {
      const Brick& k = bricks[size_t(brick(node))];
      for (int a = 0; a < 3; ++a) lo[a] = k.lo[a], hi[a] = k.hi[a];
      return;
    }
    const bool kept = d <= finest - kBoxLevelsAbove;  // only these are stored (and looked up)
    if (const SplatBoxes::Slot* v = kept ? out.find_slot(d, node) : nullptr) {
      unpack_box(v->box, side, lo, hi);
      slab = unpack_slab(v->slab, side);
      return;
    }
    for (int a = 0; a < 3; ++a) lo[a] = side, hi[a] = 0;
    const int64_t half = side / 2;
    const bool bricks_below = d + 1 == finest;
    Child kids[8];
    int nk = 0;
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      if (!F::has_child(b, ssv_uint(d), node, slot)) continue;
      ssv_uint tag;
      const ssv_uint child = F::child(b, ssv_uint(d), node, slot, tag);
      Child& k = kids[nk++];
      self(self, d + 1, child, k.lo, k.hi, k.slab);
      const ssv_uint cs = T::compose(0, tag);
      k.m = axis_map<T>(cs);
      k.brick = bricks_below ? brick(child) : -1;
      int64_t tlo[3], thi[3];
      transform_box(k.m, half, k.lo, k.hi, tlo, thi);
      for (int a = 0; a < 3; ++a) {
        k.off[a] = ((slot >> a) & 1u) * half;
        lo[a] = std::min(lo[a], k.off[a] + tlo[a]), hi[a] = std::max(hi[a], k.off[a] + thi[a]);
      }
    }
    // The slab's normal: above the bricks, the least-variance direction of the voxels'
    // centres; higher, the children's normals summed with one orientation, each weighted
    // by its node's area.
    double nv[3] = {0, 0, 0};
    if (bricks_below) {
      // The moments moved to the parent's frame: x[a] = off[a] + (mirror ? 4 - xs : xs), xs
      // the brick's coordinate on its stored axis.
      double cnt = 0, sum[3] = {0, 0, 0}, sq[3][3] = {};
      for (int i = 0; i < nk; ++i) {
        const Brick& k = bricks[size_t(kids[i].brick)];
        double sg[3], sh[3], ks[3];  // x[a] = sh[a] + sg[a] xs[axis[a]]
        for (int a = 0; a < 3; ++a) {
          sg[a] = kids[i].m.mirror[a] ? -1.0 : 1.0;
          sh[a] = double(kids[i].off[a]) + (kids[i].m.mirror[a] ? 4.0 : 0.0);
          ks[a] = double(k.sum[kids[i].m.axis[a]]);
        }
        cnt += k.count;
        for (int a = 0; a < 3; ++a) {
          sum[a] += sh[a] * k.count + sg[a] * ks[a];
          for (int q = a; q < 3; ++q)
            sq[a][q] += sg[a] * sg[q] * double(k.sq[kids[i].m.axis[a]][kids[i].m.axis[q]]) + sh[a] * sg[q] * ks[q] +
                        sh[q] * sg[a] * ks[a] + sh[a] * sh[q] * k.count;
        }
      }
      if (cnt >= 3) {
        double cov[3][3];
        for (int a = 0; a < 3; ++a)
          for (int q = a; q < 3; ++q) cov[a][q] = cov[q][a] = sq[a][q] / cnt - (sum[a] / cnt) * (sum[q] / cnt);
        least_eigenvector(cov, nv);
      }
    } else {
      for (int i = 0; i < nk; ++i) {
        const NodeSlab ks = transform_slab(kids[i].m, half, kids[i].slab);
        if (ks.none()) continue;
        const double len = std::sqrt(double(ks.n[0]) * ks.n[0] + double(ks.n[1]) * ks.n[1] + double(ks.n[2]) * ks.n[2]);
        double ext = 1;
        for (int a = 0; a < 3; ++a) ext *= double(std::max<int64_t>(1, kids[i].hi[a] - kids[i].lo[a]));
        const double w = std::cbrt(ext * ext) / len;
        const double sgn = nv[0] * ks.n[0] + nv[1] * ks.n[1] + nv[2] * ks.n[2] < 0 ? -w : w;
        for (int a = 0; a < 3; ++a) nv[a] += sgn * ks.n[a];
      }
    }
    quantize_normal(nv, slab.n);
    if (!slab.none()) {
      double up[3], down[3];
      for (int a = 0; a < 3; ++a) up[a] = slab.n[a], down[a] = -slab.n[a];
      double top = -1e300, bottom = -1e300;
      for (int i = 0; i < nk; ++i) {
        top = std::max(top, child_support(kids[i], half, up));
        bottom = std::max(bottom, child_support(kids[i], half, down));
      }
      // The exact supports are fractions with denominators of at most 127 (the n[a] the
      // duality divides by), so one within 1e-6 of an integer is that integer while the
      // products' rounding stays far below that (below 2^20); else rounded outwards past it.
      auto up_to_integer = [](double h) {
        const double k = std::round(h);
        return std::abs(h) < double(1 << 20) && std::abs(h - k) <= 1e-6 ? int64_t(k) : int64_t(std::ceil(h + 1e-9 * (1 + std::abs(h))));
      };
      slab.hi = up_to_integer(top);
      slab.lo = -up_to_integer(bottom);
      // No thinner than the box across it: no slab.
      const double across = box_support(up, lo, hi) + box_support(down, lo, hi);
      if (double(slab.hi - slab.lo) >= across) slab = NodeSlab{};
    }
    const uint64_t packed = pack_box(lo, hi, side), packed_slab = pack_slab(slab, side);
    if (kept) out.insert(d, node, packed, packed_slab);
    unpack_box(packed, side, lo, hi);  // the stored box, rounded outwards
    slab = unpack_slab(packed_slab, side);
  };
  int64_t lo[3], hi[3];
  NodeSlab root_slab;
  if (finest > 0) box(box, 0, F::root(b), lo, hi, root_slab);
  out.finish();
  return out;
}

}  // namespace ssv::rt
