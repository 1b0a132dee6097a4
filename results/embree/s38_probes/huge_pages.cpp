// The walk of a frame's hits and misses from the splat starts, with the structure's words in
// 4 KiB pages (a plain copy) against a copy in transparent huge pages (madvise), SVDAG/SSVDAG.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <sys/mman.h>
#include <chrono>
#include <cstdio>
#include <cstring>
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
template <class F>
void run(ProbeFrame& f) {
  using T = rt::Traversal<F>;
  const uint32_t levels = uint32_t(f.s.info().levels);
  const size_t nw = f.s.words().size(), bytes = (nw * 4 + (2u << 20) - 1) & ~size_t((2u << 20) - 1);
  uint32_t* bufs[2];
  for (int k = 0; k < 2; ++k) {
    void* p = mmap(nullptr, bytes + (2u << 20), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    uintptr_t a = (uintptr_t(p) + (2u << 20) - 1) & ~uintptr_t((2u << 20) - 1);
    if (k == 1) madvise((void*)a, bytes, MADV_HUGEPAGE); else madvise((void*)a, bytes, MADV_NOHUGEPAGE);
    std::memcpy((void*)a, f.s.words().data(), nw * 4);
    bufs[k] = (uint32_t*)a;
  }
  std::vector<SsvHit> out(f.rays.size());
  const float inf = std::numeric_limits<float>::infinity();
  for (int round = 0; round < 3; ++round)
    for (int k = 0; k < 2; ++k) {
      const ssv_buf_t b{bufs[k]};
      const double t = best_of(5, [&] {
        SsvWalk w = T::ssv_walk_cold();
        for (size_t i = 0; i < f.rays.size(); ++i)
          out[i] = f.start[i] == inf ? T::ssv_no_hit() : T::ssv_walk(b, levels, f.rays[i], f.start[i], w);
      });
      uint64_t h = 0;
      for (auto& x : out) h = h * 31 + (x.hit ? x.x * 7 + x.y * 131 + x.z : 0);
      std::printf("  %s pages: walk %.1f ms (hash %llx)\n", k ? "huge" : "4 KiB", t * 1e3, (unsigned long long)h);
    }
  system("grep AnonHugePages /proc/meminfo");
}
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  std::printf("%s\n", argv[1]);
  if (f.s.info().format == Format::kSvdag) run<SvdagFormat>(f); else run<SsvdagFormat>(f);
}
