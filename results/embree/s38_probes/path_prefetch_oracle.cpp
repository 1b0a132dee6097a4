// Upper bound for software prefetch in the walk: the path of each hit known (oracle), its
// words prefetched K rays ahead, SVDAG only.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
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
  const bool from_start = argc > 4 && argv[4][0] == 's';
  std::vector<SsvRay> r; std::vector<float> st;
  std::vector<std::array<uint32_t, 24>> addr;  // words to prefetch per ray
  for (size_t i = 0; i < f.rays.size(); ++i) {
    if (!hits[i].hit) continue;
    r.push_back(f.rays[i]); st.push_back(f.start[i]);
    std::array<uint32_t, 24> a{}; int na = 0;
    uint32_t node = F::root(b);
    uint32_t x = hits[i].x, y = hits[i].y, z = hits[i].z;
    if (from_start) {  // the cell of the splat's start instead of the voxel hit (what a tracer knows)
      const auto c = cell_at(f.rays[i], f.start[i], levels);
      x = c[0], y = c[1], z = c[2];
    }
    bool present = true;
    for (int d = 0; d < leaf; ++d) {
      const int bit = int(levels) - 1 - d;
      const uint32_t s = (x >> bit & 1) | (y >> bit & 1) << 1 | (z >> bit & 1) << 2;
      if (d >= leaf - 4) a[na++] = node;
      if (present && !F::has_child(b, d, node, s)) present = false;  // an empty cell: the path stops here
      if (present) { ssv_uint tag; node = F::child(b, d, node, s, tag); }
    }
    a[na++] = node;
    const uint32_t k = (x >> 1 & 1) | (y >> 1 & 1) << 1 | (z >> 1 & 1) << 2;
    const uint32_t hdr = b.words[node];
    const uint32_t pw = present && (hdr >> k & 1) ? svdag_pointer_word(hdr, node, k) : node;
    a[na++] = pw; a[na++] = present && (hdr >> k & 1) ? b.words[pw] : node;
    addr.push_back(a);
  }
  const size_t n = r.size();
  std::vector<SsvHit> out(n);
  // Interleaved: each round runs the plain walk and modes 1 and 2 at K = 8 in turn.
  auto run = [&](int mode, int K) {
    return best_of(3, [&] {
      SsvWalk w = T::ssv_walk_cold();
      for (size_t i = 0; i < n; ++i) {
        if (K && i + K < n) {
          const auto& a = addr[i + K];
          // mode 1: the brick's parent, the brick's header, pointer and grid words; 2: and the 3 nodes above
          const int from = mode == 1 ? 3 : 0;
          for (int j = from; j < 7; ++j) __builtin_prefetch(&b.words[a[j]]);
        }
        out[i] = T::ssv_walk(b, levels, r[i], st[i], w);
      }
    });
  };
  for (int round = 0; round < 7; ++round) {
    const double t0 = run(0, 0), t1 = run(1, 8), t2 = run(2, 8);
    std::printf("round %d: plain %.1f ms, mode 1 %.1f (%.3f), mode 2 %.1f (%.3f)\n", round, t0 * 1e3, t1 * 1e3, t1 / t0, t2 * 1e3, t2 / t0);
  }
}
