#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

#include "common/errors.h"
#include "structures/registry.h"
#include "raytrace/render/render.h"

namespace ssv {
namespace rt {

// The shared shading text compiled as C++; the per-pixel inputs are bound to the frame
// being shaded through static pointers (set before the parallel loop, read-only in it).
struct Shading {
  static inline const float* t = nullptr;
  static inline const SsvRay* rays = nullptr;
  static inline const SsvHit* hits = nullptr;
  static inline const uint8_t* lit = nullptr;
  static float ray_d(uint32_t i, int a) { return a == 0 ? rays[i].dx : a == 1 ? rays[i].dy : rays[i].dz; }
  static float abs(float x) { return std::fabs(x); }
  static float sqrt(float x) { return std::sqrt(x); }
  static float min(float a, float b) { return std::min(a, b); }
  static float max(float a, float b) { return std::max(a, b); }
  static float clamp(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }
#define SSV_TFUNC static
#define SSV_PRECISE
#define SSV_T(i) t[i]
#define SSV_D(i, a) ray_d(i, a)
#define SSV_AXIS(i) hits[i].axis
#define SSV_LIT(i) lit[i]
#include "raytrace/shaders/shade.h"
#undef SSV_TFUNC
#undef SSV_PRECISE
#undef SSV_T
#undef SSV_D
#undef SSV_AXIS
#undef SSV_LIT
};

}  // namespace rt

uint64_t hit_voxel_hash(const std::vector<SsvHit>& hits) {
  uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&](uint32_t v) {
    for (int k = 0; k < 4; ++k) h = (h ^ ((v >> (8 * k)) & 0xFF)) * 0x100000001B3ull;
  };
  for (const SsvHit& x : hits) {
    if (!x.hit) {
      mix(0xFFFFFFFFu);
      continue;
    }
    mix(x.x), mix(x.y), mix(x.z);
  }
  return h;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

namespace {
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

nlohmann::json beam_json(const RenderOutput& o) {
  if (!o.beam) return nullptr;
  return {{"tile", kBeamTile}, {"subtile", kBeamSubTile}, {"cells", o.beam_cells}, {"coarsest_cells", o.beam_coarsest_cells}};
}

const char* start_pass_name(const RenderOutput& o) { return o.splat ? "splat" : o.beam ? "beam" : "none"; }

double hit_fraction(const RenderOutput& o) { return o.primary_rays ? double(o.hit_pixels) / double(o.primary_rays) : 0.0; }
double lit_fraction(const RenderOutput& o) { return o.hit_pixels ? double(o.lit_pixels) / double(o.hit_pixels) : 0.0; }

RenderOutput render_cpu(const Structure& s, const RenderRequest& req) {
  if (!format_is_traversable(s.info().format))
    throw UsageError(std::string("the ") + format_name(s.info().format) + " structure is storage-only and is not traced; render one of " +
                     traversable_format_names());
  RenderOutput out;
  out.backend = "cpu";
  out.device = std::to_string(req.threads) + " threads";
  out.driver = "C++ reference tracer";
  const GridSpec& g = s.info().grid;
  const auto rays = primary_rays(req.view, g, req.width, req.height);
  const auto light = view_light_grid(req.view, g);
  const auto origin = view_origin_grid(req.view, g);
  const size_t n = rays.size();
  std::vector<float> t(n);
  std::vector<uint8_t> lit(n, 1);
  std::vector<SsvRay> shadow;
  std::vector<uint32_t> shadow_pixel;
  out.rgba.assign(n, 0);
  PrimaryTrace primary(s, req.view, req.width, req.height, req.threads, req.beam, req.splat, req.setup.get());
  out.splat = primary.splat();
  out.splat_setup_seconds = primary.splat_setup_seconds();
  out.beam = primary.beam();
  if (out.beam) {
    out.beam_setup_seconds = primary.beam_setup_seconds();
    out.beam_cells = primary.beam_grid().m;
    out.beam_coarsest_cells = 1u << primary.beam_grid().first;
  }
  // The result buffers outlive the frames, as a renderer's would: only the first frame
  // pays for their pages.
  out.hits.resize(n);
  std::vector<SsvHit> sh;
  for (int f = 0; f < std::max(1, req.frames); ++f) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    primary.trace_into(s, rays, out.hits);
    shadow.clear();
    shadow_pixel.clear();
    for (size_t i = 0; i < n; ++i) {
      t[i] = out.hits[i].hit ? out.hits[i].t : -1.0f;
      lit[i] = 1;
      if (req.shadows && out.hits[i].hit && out.hits[i].axis < 3) {
        shadow.push_back(rt::Shading::ssv_shadow_ray(rays[i], t[i], out.hits[i].axis, light[0], light[1], light[2]));
        shadow_pixel.push_back(uint32_t(i));
      }
    }
    sh.resize(shadow.size());
    trace_rays_into(s, shadow, req.threads, {}, sh);
    out.lit.assign(n, 0);
    for (size_t k = 0; k < sh.size(); ++k) lit[shadow_pixel[k]] = out.lit[shadow_pixel[k]] = sh[k].hit ? 0 : 1;
    rt::Shading::t = t.data();
    rt::Shading::rays = rays.data();
    rt::Shading::hits = out.hits.data();
    rt::Shading::lit = lit.data();
    std::atomic<int> row{0};
    auto work = [&] {
      for (int y; (y = row.fetch_add(1)) < req.height;)
        for (int x = 0; x < req.width; ++x)
          out.rgba[size_t(y) * req.width + x] = rt::Shading::ssv_shade(uint32_t(x), uint32_t(y), uint32_t(req.width),
                                                                       uint32_t(req.height), origin[0], origin[1],
                                                                       origin[2], light[0], light[1], light[2]);
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < req.threads; ++k) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
    out.frame_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    out.wall_seconds.push_back(out.frame_seconds.back());
    out.cpu_seconds.push_back(process_cpu_seconds() - cpu_start);
    out.shadow_rays = sh.size();
    for (const auto& x : sh) out.max_iterations = std::max<uint64_t>(out.max_iterations, x.iterations), out.bound_reached |= x.bound_reached;
  }
  out.primary_rays = n;
  out.splat_visits = primary.splat_visits();
  out.hit_pixels = 0;
  out.lit_pixels = uint64_t(std::count(out.lit.begin(), out.lit.end(), uint8_t(1)));
  for (const auto& x : out.hits) {
    out.hit_pixels += x.hit;
    out.max_iterations = std::max<uint64_t>(out.max_iterations, x.iterations);
    out.primary_iterations += x.iterations;
    out.bound_reached |= x.bound_reached != 0;
  }
  return out;
}

}  // namespace ssv
