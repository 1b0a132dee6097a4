#include "raytrace/cpu/cpu_tracer.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "common/errors.h"
#include "structures/registry.h"

namespace ssv {
namespace {

void dispatch(const Structure& s, std::span<const SsvRay> rays, SsvHit* out) {
  const FormatEntry& e = format_entry(s.info().format);
  if (!e.traversable()) throw UsageError(std::string("the ") + e.name + " structure is storage-only and cannot be traced");
  e.trace(s, rays, out);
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
