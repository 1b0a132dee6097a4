// Upper bound for software prefetch in the walk: the path of each hit known (oracle), its
// words prefetched K rays ahead, SVDAG only.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <chrono>
#include <cstdio>
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
using F = SvdagFormat;
using T = rt::Traversal<F>;
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const ssv_buf_t b{f.s.words().data()};
  const uint32_t levels = uint32_t(f.s.info().levels);
  const int leaf = int(levels) - 2;
  const auto hits = trace_rays(f.s, f.rays, 1, f.start);
  std::vector<SsvRay> r; std::vector<float> st;
  std::vector<std::array<uint32_t, 24>> addr;  // words to prefetch per ray
  for (size_t i = 0; i < f.rays.size(); ++i) {
    if (!hits[i].hit) continue;
    r.push_back(f.rays[i]); st.push_back(f.start[i]);
    std::array<uint32_t, 24> a{}; int na = 0;
    uint32_t node = F::root(b);
    const uint32_t x = hits[i].x, y = hits[i].y, z = hits[i].z;
    for (int d = 0; d < leaf; ++d) {
      const int bit = int(levels) - 1 - d;
      const uint32_t s = (x >> bit & 1) | (y >> bit & 1) << 1 | (z >> bit & 1) << 2;
      if (d >= leaf - 4) a[na++] = node;
      ssv_uint tag; node = F::child(b, d, node, s, tag);
    }
    a[na++] = node;
    const uint32_t k = (x >> 1 & 1) | (y >> 1 & 1) << 1 | (z >> 1 & 1) << 2;
    const uint32_t hdr = b.words[node];
    const uint32_t pw = svdag_pointer_word(hdr, node, k);
    a[na++] = pw; a[na++] = b.words[pw];
    addr.push_back(a);
  }
  const size_t n = r.size();
  std::vector<SsvHit> out(n);
  for (int mode = 0; mode < 4; ++mode)
  for (int K : {0, 4, 8, 16, 32}) {
    const double t = best_of(5, [&] {
      SsvWalk w = T::ssv_walk_cold();
      for (size_t i = 0; i < n; ++i) {
        if (K && i + K < n) {
          const auto& a = addr[i + K];
          // mode 0: brick words only (node, pointer, grid); 1: + parent; 2: + 4 above; 3: grid word only
          const int from = mode == 0 ? 4 : mode == 1 ? 3 : mode == 2 ? 0 : 6;
          for (int j = from; j < 7; ++j) __builtin_prefetch(&b.words[a[j]]);
        }
        out[i] = T::ssv_walk(b, levels, r[i], st[i], w);
      }
    });
    std::printf("mode %d K %2d: %.1f ms, %.0f ns a hit\n", mode, K, t * 1e3, t * 1e9 / n);
    if (K == 0 && mode > 0) continue;
  }
}
