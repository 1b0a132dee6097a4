// Hot vs cold walk cost: the hits from the splat start, and from 0.3 voxel before, traced
// once each and each twice in a row (the second walk of a pair: hot caches, its own stack).
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <chrono>
#include <cstdio>
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const auto hits = trace_rays(f.s, f.rays, 1, f.start);
  std::vector<SsvRay> r1, r2; std::vector<float> s1, s2, i1, i2;
  for (size_t i = 0; i < f.rays.size(); ++i) {
    if (!hits[i].hit) continue;
    const float ideal = hits[i].t - 0.3f / ray_length(f.rays[i]);
    r1.push_back(f.rays[i]); s1.push_back(f.start[i]); i1.push_back(ideal);
    for (int k = 0; k < 2; ++k) { r2.push_back(f.rays[i]); s2.push_back(f.start[i]); i2.push_back(ideal); }
  }
  const double n = double(r1.size());
  auto t = [&](auto& r, auto& s) { return best_of(5, [&] { trace_rays(f.s, r, 1, s); }) * 1e9 / n; };
  double a1 = t(r1, s1), a2 = t(r2, s2), b1 = t(r1, i1), b2 = t(r2, i2);
  std::printf("%s: splat start: once %.0f ns, twice %.0f ns (second %.0f); ideal start: once %.0f, twice %.0f (second %.0f)\n",
              argv[1], a1, a2, a2 - a1, b1, b2, b2 - b1);
}
