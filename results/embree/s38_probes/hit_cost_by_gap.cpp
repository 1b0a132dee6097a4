// Where a frame's hit walks spend their time, by the distance from the splat start to the hit.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <x86intrin.h>
#include <chrono>
#include <cstdio>
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
template <class F>
void run(ProbeFrame& f) {
  using T = rt::Traversal<F>;
  const ssv_buf_t b{f.s.words().data()};
  const uint32_t levels = uint32_t(f.s.info().levels);
  const float inf = std::numeric_limits<float>::infinity();
  const double edges[] = {1, 2, 3, 4, 6, 8, 16, 32, 64, 1e30};
  const int nb = 10;
  double cyc[nb] = {}, cnt[nb] = {}, its[nb] = {};
  double miss_cyc = 0, miss_n = 0, total = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (int pass = 0; pass < 3; ++pass) {
    SsvWalk w = T::ssv_walk_cold();
    for (size_t i = 0; i < f.rays.size(); ++i) {
      if (f.start[i] == inf) continue;
      uint64_t a = __rdtsc();
      SsvHit h = T::ssv_walk(b, levels, f.rays[i], f.start[i], w);
      uint64_t e = __rdtsc();
      if (pass < 2) continue;
      total += double(e - a);
      if (!h.hit) { miss_cyc += double(e - a); miss_n++; continue; }
      const double g = double(h.t - f.start[i]) * ray_length(f.rays[i]);
      int k = 0;
      while (g >= edges[k]) ++k;
      cyc[k] += double(e - a), cnt[k]++, its[k] += h.iterations;
    }
  }
  std::printf("%s: total %.3g cycles; walked misses %.0f, %.1f%% of the cycles\n", "", total, miss_n, 100 * miss_cyc / total);
  double lo = 0;
  for (int k = 0; k < nb; ++k) {
    std::printf("  start-to-hit [%4.0f, %4.0f) voxels: %6.0f hits (%4.1f%%), %5.1f%% of the cycles, %5.0f cycles a hit, %5.2f iterations\n", lo, edges[k] > 1e29 ? 9999 : edges[k],
                cnt[k], 100 * cnt[k] / f.rays.size() * 3 / 3, 100 * cyc[k] / total, cyc[k] / std::max(1.0, cnt[k]), its[k] / std::max(1.0, cnt[k]));
    lo = edges[k];
  }
}
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  std::printf("%s", argv[1]);
  if (f.s.info().format == Format::kSvdag) run<SvdagFormat>(f); else run<SsvdagFormat>(f);
}
