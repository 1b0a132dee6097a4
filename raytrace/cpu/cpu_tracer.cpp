#include "raytrace/cpu/cpu_tracer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "common/errors.h"
#include "structures/format_traits.h"

namespace ssv {
namespace rt {

// The shared traversal, instantiated for format F. The GLSL builtins it uses are
// provided as static members so that the text compiles unchanged.
template <class F>
struct Traversal {
  static float floor(float x) { return std::floor(x); }
  static float clamp(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }
  static float min(float a, float b) { return std::min(a, b); }
  static bool isinf(float x) { return std::isinf(x); }
#define SSV_TFUNC static
#define SSV_PRECISE
#define SSV_INF std::numeric_limits<float>::infinity()
#define FMT_ROOT(b) F::root(b)
#define FMT_ROOT_TAG(b) F::root_tag(b)
#define FMT_CHILD_MASK(b, l, n) F::child_mask(b, l, n)
#define FMT_CHILD(b, l, n, s, t) F::child(b, l, n, s, t)
#define FMT_LEAF(b, n, lo, hi) F::leaf(b, n, lo, hi)
#include "raytrace/shaders/traverse.h"
#undef SSV_TFUNC
#undef SSV_PRECISE
#undef SSV_INF
#undef FMT_ROOT
#undef FMT_ROOT_TAG
#undef FMT_CHILD_MASK
#undef FMT_CHILD
#undef FMT_LEAF
};

}  // namespace rt

bool format_is_traversable(Format f) { return f != Format::kSvo; }

namespace {

template <class F>
void trace_range(const Structure& s, std::span<const SsvRay> rays, SsvHit* out) {
  const ssv_buf_t b{s.words().data()};
  const uint32_t levels = uint32_t(s.info().levels);
  for (size_t i = 0; i < rays.size(); ++i) out[i] = rt::Traversal<F>::ssv_trace(b, levels, rays[i]);
}

void dispatch(const Structure& s, std::span<const SsvRay> rays, SsvHit* out) {
  switch (s.info().format) {
    case Format::kSvdag:
    case Format::kPointerSvo: return trace_range<SvdagFormat>(s, rays, out);
    case Format::kUssvdag: return trace_range<UssvdagFormat>(s, rays, out);
    case Format::kEsvdag: return trace_range<EsvdagFormat>(s, rays, out);
    case Format::kSsvdag: return trace_range<SsvdagFormat>(s, rays, out);
    case Format::kSvo: break;
  }
  throw UsageError("the pointerless SVO is storage-only and cannot be traced");
}

}  // namespace

SsvHit trace_ray(const Structure& s, const SsvRay& ray) {
  SsvHit h;
  dispatch(s, std::span<const SsvRay>(&ray, 1), &h);
  return h;
}

std::vector<SsvHit> trace_rays(const Structure& s, std::span<const SsvRay> rays, int threads) {
  std::vector<SsvHit> out(rays.size());
  if (!format_is_traversable(s.info().format)) dispatch(s, {}, nullptr);
  const size_t chunk = 1024;
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(chunk)) < rays.size();)
      dispatch(s, rays.subspan(i, std::min(chunk, rays.size() - i)), out.data() + i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

SsvRay make_grid_ray(const GridSpec& g, const double origin[3], const double dir[3], double tmax) {
  const double k = double(g.resolution()) / g.size;
  SsvRay r;
  float o[3], d[3], inv[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = float((origin[a] - g.origin[a]) * k);
    d[a] = float(dir[a] * k);
    inv[a] = 1.0f / d[a];
  }
  r.ox = o[0], r.oy = o[1], r.oz = o[2];
  r.dx = d[0], r.dy = d[1], r.dz = d[2];
  r.ix = inv[0], r.iy = inv[1], r.iz = inv[2];
  r.tmax = float(tmax);
  return r;
}

}  // namespace ssv
