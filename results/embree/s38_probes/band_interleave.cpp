// The splat and the walk per band of B rows, interleaved (each band's rows walked right
// after its splat, while its nodes are in cache) against the whole splat then the whole walk.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <chrono>
#include <cstdio>
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
#include "structures/registry.h"
using namespace ssv;
int main(int argc, char** argv) {
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const int W = 1280, H = 720;
  const auto rays = primary_rays(v, s.info().grid, W, H);
  const SplatCamera cam = splat_camera(v, s.info().grid, W, H);
  auto boxes = splat_boxes_of(s);
  const auto splat = format_entry(s.info().format).trace.splat;
  std::vector<float> start(rays.size());
  std::vector<SsvHit> out(rays.size());
  std::vector<SsvHit> ref;
  for (int B : {720, 180, 90, 45, 24, 16, 8}) {
    std::vector<SplatScratch> sc((H + B - 1) / B);
    for (auto& x : sc) x.boxes = boxes.get();
    auto sp = [&](int k) { splat(s, cam, rays, k * B, std::min(H, (k + 1) * B), sc[k], start); };
    auto wk = [&](int k) {
      const size_t a = size_t(k * B) * W, e = size_t(std::min(H, (k + 1) * B)) * W;
      trace_rays_into(s, std::span(rays).subspan(a, e - a), 1, std::span<const float>(start).subspan(a, e - a),
                      std::span(out).subspan(a, e - a));
    };
    const int n = int(sc.size());
    const double ts = best_of(5, [&] { for (int k = 0; k < n; ++k) sp(k); });
    const double tw = best_of(5, [&] { for (int k = 0; k < n; ++k) wk(k); });
    const double ti = best_of(5, [&] { for (int k = 0; k < n; ++k) { sp(k); wk(k); } });
    uint64_t it = 0, hh = 0;
    for (auto& x : out) it += x.iterations, hh = hh * 31 + x.hit * (x.x * 7 + x.y * 13 + x.z);
    if (ref.empty()) ref = out;
    bool same = true;  // the hits, as the tests compare them (a miss's cells are its walk's hand-over)
    for (size_t i = 0; i < out.size(); ++i)
      same &= out[i].hit == ref[i].hit && (!out[i].hit || (out[i].x == ref[i].x && out[i].y == ref[i].y && out[i].z == ref[i].z && out[i].t == ref[i].t));
    std::printf("B %3d: splat %.1f ms, walk %.1f ms, sum %.1f; interleaved %.1f ms; iterations %.3f; same hits %d\n", B, ts * 1e3,
                tw * 1e3, (ts + tw) * 1e3, ti * 1e3, double(it) / out.size(), int(same));
  }
}
