#pragma once
// The shared traversal (raytrace/shaders/traverse.h) compiled as C++ for one format
// interface F (duck-typed: the traits of structures/format_traits.h). A traversable
// structure registers `trace_with<ItsFormat>` as its tracer; no per-format code here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "common/errors.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "structures/common/layout_shim.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace rt {

// The shared traversal, instantiated for format F. The GLSL builtins it uses are
// provided as static members so that the text compiles unchanged. The transforms are
// FormatTransforms<F>'s (the GLSL side binds the layout's <prefix>_compose and
// <prefix>_slot when its registry entry says so).
template <class F>
struct Traversal {
  static ssv_uint compose(ssv_uint state, ssv_uint tag) { return FormatTransforms<F>::compose(state, tag); }
  static ssv_uint slot_of(ssv_uint state, ssv_uint a) { return FormatTransforms<F>::slot(state, a); }
  static float floor(float x) { return std::floor(x); }
  // NaN gives lo (max(lo, NaN) is lo), so a clamped value always converts to int.
  static float clamp(float x, float lo, float hi) { return std::min(hi, std::max(lo, x)); }
  static float min(float a, float b) { return std::min(a, b); }
  static int min(int a, int b) { return std::min(a, b); }
  static int findMSB(uint32_t x) { return x == 0 ? -1 : 31 - __builtin_clz(x); }
  static bool isinf(float x) { return std::isinf(x); }
  // A format whose gathered bricks come one 2^3 grid at a time (SSV_FORMAT_TRAITS_BLOCKS):
  // the walk reads only the grids its ray enters.
  static constexpr bool kLeafBlocks = requires(ssv_buf_t b, ssv_uint n) { F::leaf_blocks(b, n); F::leaf_block(b, n, n); };
  static ssv_uint leaf_blocks(ssv_buf_t b, ssv_uint n) {
    if constexpr (kLeafBlocks)
      return F::leaf_blocks(b, n);
    else
      return 0u;
  }
  static ssv_uint leaf_block(ssv_buf_t b, ssv_uint n, ssv_uint k) {
    if constexpr (kLeafBlocks)
      return F::leaf_block(b, n, k);
    else
      return 0u;
  }
#define SSV_TFUNC static
#define SSV_PRECISE
#define SSV_INF std::numeric_limits<float>::infinity()
#define SSV_INOUT(T) T&
#define FMT_ROOT(b) F::root(b)
#define FMT_ROOT_TAG(b) F::root_tag(b)
#define FMT_HAS_CHILD(b, l, n, s) F::has_child(b, l, n, s)
#define FMT_CHILD(b, l, n, s, t) F::child(b, l, n, s, t)
#define FMT_LEAF(b, n, lo, hi) F::leaf(b, n, lo, hi)
#define FMT_COMPOSE(state, tag) compose(state, tag)
#define FMT_SLOT(state, a) slot_of(state, a)
#define SSV_BRICK_WALK 1
#define FMT_LEAF_BLOCKS(b, n) leaf_blocks(b, n)
#define FMT_LEAF_BLOCK(b, n, k) leaf_block(b, n, k)
#define FMT_HAS_LEAF_BLOCKS kLeafBlocks
#include "raytrace/shaders/traverse.h"
#undef SSV_BRICK_WALK
#undef FMT_LEAF_BLOCKS
#undef FMT_LEAF_BLOCK
#undef FMT_HAS_LEAF_BLOCKS
#undef SSV_TFUNC
#undef SSV_PRECISE
#undef SSV_INF
#undef SSV_INOUT
#undef FMT_ROOT
#undef FMT_ROOT_TAG
#undef FMT_HAS_CHILD
#undef FMT_CHILD
#undef FMT_LEAF
#undef FMT_COMPOSE
#undef FMT_SLOT
};

// fn(a, child, state) for each present child of `node` (depth d, seen through `state`)
// in the order order ^ j, j = 0..7, a being its actual slot and state the child's.
template <class F, class Fn>
void for_each_child(const ssv_buf_t& b, int d, ssv_uint node, ssv_uint state, ssv_uint order, Fn&& fn) {
  using T = Traversal<F>;
  for (ssv_uint j = 0; j < 8; ++j) {
    const ssv_uint a = order ^ j;
    const ssv_uint slot = T::slot_of(state, a);
    if (!F::has_child(b, ssv_uint(d), node, slot)) continue;
    ssv_uint tag;
    const ssv_uint child = F::child(b, ssv_uint(d), node, slot, tag);
    fn(a, child, T::compose(state, tag));
  }
}

// The non-empty nodes at `depth` of the structure, through the same format interface
// and transforms as the walk, marked with their 26 neighbours in beam.h's bitmap.
template <class F>
std::vector<uint32_t> coarse_occupancy(const Structure& s, int depth) {
  using T = Traversal<F>;
  const ssv_buf_t b{s.words().data()};
  const int levels = s.info().levels;
  if (depth < 0 || depth > levels - 2) throw UsageError("beam grid depth " + std::to_string(depth) + " outside 0.." + std::to_string(levels - 2));
  const uint32_t m = 1u << depth, e = m + 2;
  std::vector<uint32_t> bits((size_t(e) * e * e + 31) / 32, 0);
  auto mark = [&](uint32_t x, uint32_t y, uint32_t z) {
    for (uint32_t dz = 0; dz < 3; ++dz)
      for (uint32_t dy = 0; dy < 3; ++dy)
        for (uint32_t dx = 0; dx < 3; ++dx) {
          const size_t i = (size_t(z + dz) * e + (y + dy)) * e + (x + dx);
          bits[i >> 5] |= 1u << (i & 31);
        }
  };
  auto visit = [&](auto&& self, int d, ssv_uint node, ssv_uint state, uint32_t x, uint32_t y, uint32_t z) -> void {
    if (d == depth) return mark(x, y, z);
    for_each_child<F>(b, d, node, state, 0, [&](ssv_uint a, ssv_uint child, ssv_uint cs) {
      self(self, d + 1, child, cs, 2 * x + (a & 1), 2 * y + (a >> 1 & 1), 2 * z + (a >> 2));
    });
  };
  visit(visit, 0, F::root(b), T::compose(0, F::root_tag(b)), 0, 0, 0);
  return bits;
}

// beam.h compiled as C++, reading the marked-cell bitmap given in `occ`.
struct Beam {
  static inline const uint32_t* occ = nullptr;  // set before a parallel pass, read-only in it
  static float abs(float x) { return std::fabs(x); }
  static float min(float a, float b) { return std::min(a, b); }
  static float max(float a, float b) { return std::max(a, b); }
  static float clamp(float x, float lo, float hi) { return std::min(hi, std::max(lo, x)); }
  static int min(int a, int b) { return std::min(a, b); }
  static int max(int a, int b) { return std::max(a, b); }
#define SSV_TFUNC static
#define SSV_PRECISE
#define SSV_INF std::numeric_limits<float>::infinity()
#define SSV_BEAM_OCC(i) occ[i]
#include "raytrace/shaders/beam.h"
#undef SSV_TFUNC
#undef SSV_PRECISE
#undef SSV_INF
#undef SSV_BEAM_OCC
};

}  // namespace rt

template <class F>
void trace_rays_with(const Structure& s, std::span<const SsvRay> rays, SsvHit* out, const float* tstart) {
  const ssv_buf_t b{s.words().data()};
  const uint32_t levels = uint32_t(s.info().levels);
  // Neighbouring rays share most of their path from the root: each walk starts from the
  // stack the previous one left (traverse.h, SsvWalk), with the same result as a cold one.
  SsvWalk w = rt::Traversal<F>::ssv_walk_cold();
  // A ray the start pass found to hit nothing (start +inf) gets what the walk returns for
  // it (a miss after no iteration, the stack untouched) without its set-up: most rays of
  // a distant view of a mesh.
  const SsvHit miss = rt::Traversal<F>::ssv_no_hit();
  for (size_t i = 0; i < rays.size(); ++i) {
    const float t0 = tstart ? tstart[i] : 0.0f;
    out[i] = t0 == std::numeric_limits<float>::infinity() ? miss : rt::Traversal<F>::ssv_walk(b, levels, rays[i], t0, w);
  }
}

namespace rt {
template <class F>
void splat_rows(const Structure& s, const SplatCamera& c, std::span<const SsvRay> rays, int y_begin, int y_end,
                SplatScratch& scratch, std::span<float> start);
template <class F>
SplatBoxes splat_boxes(const Structure& s);
}  // namespace rt

// What a traversable structure registers as its tracer: `.trace = trace_with<Traits>`.
template <class F>
inline constexpr Tracer trace_with{&trace_rays_with<F>, &rt::coarse_occupancy<F>, &rt::splat_rows<F>, &rt::splat_boxes<F>};

}  // namespace ssv

#include "raytrace/cpu/splat.h"
