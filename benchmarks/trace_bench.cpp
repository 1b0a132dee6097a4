// Ray tracing speed per format on the same rays: the C++ reference tracer and the GL
// compute tracer (llvmpipe here). Each family traces one procedural scene's view (the
// CPU one also its interior view, primary rays); the rays are identical across formats,
// so time ratios to SVDAG are like for like.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "raytrace/gl/gl_context.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "structures/encode_all.h"
#include "structures/registry.h"

namespace {

using namespace ssv;

// Every traversable registered format (registry order).
const std::vector<Format>& traced() {
  static const std::vector<Format> f = [] {
    std::vector<Format> out;
    for (const FormatEntry* e : registered_formats())
      if (e->traversable()) out.push_back(e->id);
    return out;
  }();
  return f;
}

const std::vector<Structure>& structures(const std::string& scene, int levels) {
  static std::map<std::pair<std::string, int>, std::vector<Structure>> cache;
  auto it = cache.find({scene, levels});
  if (it != cache.end()) return it->second;
  const TriangleSoup soup = make_procedural_scene(scene);
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  const GridSpec g = grid_for_bounds(lo, hi, levels);
  StructureRequest req;
  req.formats = traced();
  Reducer red(reduce_options_for(req, levels));
  voxelize(soup, g, 2, [&](std::span<const Brick> b) { red.consume(b); });
  const auto r = red.finish();
  return cache[{scene, levels}] = encode_all(r, EncodeInput{g, r.svo.voxels}, req);
}

void BM_TraceCpu(benchmark::State& state, std::string scene, std::string view, int levels, int format_index, bool shadows) {
  const Structure& s = structures(scene, levels)[size_t(format_index)];
  RenderRequest req;
  req.width = 256;
  req.height = 144;
  req.threads = 1;
  req.shadows = shadows;
  req.view = named_view("proc:" + scene, view);
  uint64_t rays = 0;
  std::string pass;
  for (auto _ : state) {
    const RenderOutput o = render_cpu(s, req);
    rays += o.primary_rays + o.shadow_rays;
    pass = start_pass_name(o);
    benchmark::DoNotOptimize(o.rgba.data());
  }
  state.counters["rays"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["structure_bytes"] = double(s.info().data_bytes);
  // Which start pass the primary rays had (raytrace/cpu/splat.h by default).
  state.SetLabel(std::string(format_name(s.info().format)) + ", " + pass + " pass");
}

void BM_TraceGl(benchmark::State& state, std::string scene, int levels, int format_index) {
  std::string why;
  if (!gl::GlContext::available(&why)) {
    state.SkipWithError(("no GL context: " + why).c_str());
    return;
  }
  const Structure& s = structures(scene, levels)[size_t(format_index)];
  RenderRequest req;
  req.width = 256;
  req.height = 144;
  req.view = named_view("proc:" + scene, "overview");
  req.frames = 2;
  uint64_t rays = 0;
  for (auto _ : state) {
    const RenderOutput o = render_gl(s, req);
    const double med = median(o.frame_seconds);
    state.SetIterationTime(med);
    rays += o.primary_rays + o.shadow_rays;
  }
  state.counters["rays"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.SetLabel(format_name(s.info().format));
}

const bool registered = [] {
  for (const char* scene : {"plant", "atrium"})
    for (int f = 0; f < int(traced().size()); ++f) {
      const std::string name = std::string(format_name(traced()[size_t(f)]));
      benchmark::RegisterBenchmark(("BM_TraceCpu/" + std::string(scene) + "/" + name + "/levels:9").c_str(), BM_TraceCpu,
                                   std::string(scene), std::string("overview"), 9, f, true)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.3);
      // The interior view, primary rays only: the walk through rooms that the paper's
      // format ratios are quoted for (the overview mostly enters from outside).
      benchmark::RegisterBenchmark(("BM_TraceCpu/" + std::string(scene) + "/inside/" + name + "/levels:9").c_str(),
                                   BM_TraceCpu, std::string(scene), std::string("inside"), 9, f, false)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(0.3);
      benchmark::RegisterBenchmark(("BM_TraceGl/" + std::string(scene) + "/" + name + "/levels:9").c_str(), BM_TraceGl,
                                   std::string(scene), 9, f)
          ->Unit(benchmark::kMillisecond)
          ->UseManualTime()
          ->Iterations(2);
    }
  return true;
}();

}  // namespace
