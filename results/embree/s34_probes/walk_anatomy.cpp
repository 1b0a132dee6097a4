// What a hit's walk does from the splat's start and from 0.3 voxel before its voxel
// (raytrace/profile_stops2.md, "Stop 34"): iterations, descents, the empty cubes it leaves by
// side (its exit steps; the brick walk's voxel steps are counted only in the iterations),
// how many of those steps stay in the parent node (to a sibling), and its pops by the
// levels they climb. Not part of the build: it needs the counters of
// walk_anatomy.diff (applied to traverse.h and traversal.h of a472ae4 or 5f7ad9c), then
//
//   c++ -O2 -DNDEBUG -mpopcnt -std=c++20 -I. results/embree/s34_probes/walk_anatomy.cpp \
//     -o /tmp/walk_anatomy build/libssvdag_core.a $(LIBS)
//   /tmp/walk_anatomy STRUCTURE.ssv stanford-bunny overview
//
// with LIBS the ssvdag target's link libraries (build/CMakeFiles/ssvdag.dir/link.txt).
// 1280x720 primary rays, one thread, counts only (nothing timed).
#include <cstdio>
#include <vector>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_frame.h"

using namespace ssv;

namespace {

void reset() {
  for (auto* counts : {rt::ssv_probe_hist, rt::ssv_probe_pops, rt::ssv_probe_sib})
    for (int k = 0; k < 32; ++k) counts[k] = 0;
  rt::ssv_probe_desc = 0;
}

// A histogram per hit, its slot k named 1 << k (a side) or k (levels).
void print_counts(const char* what, const uint64_t* counts, double n, bool sides) {
  std::printf("%s", what);
  for (int k = 0; k < 20; ++k)
    if (counts[k]) std::printf(" %d:%.2f", sides ? 1 << k : k, double(counts[k]) / n);
}

void show(const char* what, const std::vector<SsvHit>& h) {
  const double n = double(h.size());
  uint64_t it = 0;
  for (const SsvHit& x : h) it += x.iterations;
  std::printf("%s: %.2f iterations, %.2f descents a hit;", what, double(it) / n, double(rt::ssv_probe_desc) / n);
  print_counts(" empty cubes left by side:", rt::ssv_probe_hist, n, true);
  print_counts("; of them to a sibling:", rt::ssv_probe_sib, n, true);
  print_counts("; pops by levels:", rt::ssv_probe_pops, n, false);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: walk_anatomy STRUCTURE.ssv SCENE VIEW\n");
    return 2;
  }
  const ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const auto hits = trace_rays(f.s, f.rays, 1, f.start);
  std::vector<SsvRay> hr;
  std::vector<float> hs, ideal;
  for (size_t i = 0; i < f.rays.size(); ++i)
    if (hits[i].hit) {
      hr.push_back(f.rays[i]);
      hs.push_back(f.start[i]);
      ideal.push_back(hits[i].t - 0.3f / ray_length(f.rays[i]));
    }
  std::printf("%s %s: %zu hits\n", argv[1], argv[3], hr.size());
  reset();
  show("  from the splat's start", trace_rays(f.s, hr, 1, hs));
  reset();
  show("  from 0.3 voxel before", trace_rays(f.s, hr, 1, ideal));
  return 0;
}
