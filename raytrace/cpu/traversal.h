#pragma once
// The shared traversal (raytrace/shaders/traverse.h) compiled as C++ for one format
// interface F (duck-typed: the traits of structures/format_traits.h). A traversable
// structure registers `trace_with<ItsFormat>` as its tracer; no per-format code here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "raytrace/cpu/cpu_tracer.h"
#include "structures/common/layout_shim.h"

namespace ssv {
namespace rt {

// The shared traversal, instantiated for format F. The GLSL builtins it uses are
// provided as static members so that the text compiles unchanged. A format whose
// transforms are not the 8 reflections gives F::compose and F::slot (the GLSL side binds
// the layout's <prefix>_compose and <prefix>_slot when its registry entry says so).
template <class F>
struct Traversal {
  static ssv_uint compose(ssv_uint state, ssv_uint tag) {
    if constexpr (requires { F::compose(state, tag); })
      return F::compose(state, tag);
    else
      return state ^ tag;
  }
  static ssv_uint slot_of(ssv_uint state, ssv_uint a) {
    if constexpr (requires { F::slot(state, a); })
      return F::slot(state, a);
    else
      return a ^ state;
  }
  static float floor(float x) { return std::floor(x); }
  // NaN gives lo (max(lo, NaN) is lo), so a clamped value always converts to int.
  static float clamp(float x, float lo, float hi) { return std::min(hi, std::max(lo, x)); }
  static float min(float a, float b) { return std::min(a, b); }
  static int min(int a, int b) { return std::min(a, b); }
  static int findMSB(uint32_t x) { return x == 0 ? -1 : 31 - __builtin_clz(x); }
  static bool isinf(float x) { return std::isinf(x); }
#define SSV_TFUNC static
#define SSV_PRECISE
#define SSV_INF std::numeric_limits<float>::infinity()
#define FMT_ROOT(b) F::root(b)
#define FMT_ROOT_TAG(b) F::root_tag(b)
#define FMT_HAS_CHILD(b, l, n, s) F::has_child(b, l, n, s)
#define FMT_CHILD(b, l, n, s, t) F::child(b, l, n, s, t)
#define FMT_LEAF(b, n, lo, hi) F::leaf(b, n, lo, hi)
#define FMT_COMPOSE(state, tag) compose(state, tag)
#define FMT_SLOT(state, a) slot_of(state, a)
#include "raytrace/shaders/traverse.h"
#undef SSV_TFUNC
#undef SSV_PRECISE
#undef SSV_INF
#undef FMT_ROOT
#undef FMT_ROOT_TAG
#undef FMT_HAS_CHILD
#undef FMT_CHILD
#undef FMT_LEAF
#undef FMT_COMPOSE
#undef FMT_SLOT
};

}  // namespace rt

template <class F>
void trace_with(const Structure& s, std::span<const SsvRay> rays, SsvHit* out) {
  const ssv_buf_t b{s.words().data()};
  const uint32_t levels = uint32_t(s.info().levels);
  for (size_t i = 0; i < rays.size(); ++i) out[i] = rt::Traversal<F>::ssv_trace(b, levels, rays[i]);
}

}  // namespace ssv
