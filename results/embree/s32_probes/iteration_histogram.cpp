// How a view's walked primary rays share the walk's iterations (raytrace/profile_stops.md, "Stop
// 32"): its 1280x720 rays walked from their splat starts (one thread), the rays with start
// +inf left out, by iterations a ray. Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp says, e.g.
//
//   /tmp/iteration_histogram /tmp/b11/svdag.ssv stanford-bunny/stanford-bunny.obj overview
#include <cmath>
#include <cstdio>
#include <vector>

#include "results/embree/probe_frame.h"

using namespace ssv;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: iteration_histogram STRUCTURE.ssv SCENE VIEW\n");
    return 2;
  }
  const ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const auto& rays = f.rays;
  const auto& start = f.start;
  const auto hits = trace_rays(f.s, rays, 1, start);
  // Bucket k holds the rays of (top[k - 1], top[k]] iterations.
  const std::vector<uint32_t> top = {2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 128, 256, UINT32_MAX};
  std::vector<double> walked(top.size()), iterations(top.size());
  double all_walked = 0, all_iterations = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (std::isinf(start[i])) continue;
    size_t k = 0;
    while (hits[i].iterations > top[k]) ++k;
    walked[k] += 1, iterations[k] += hits[i].iterations;
    all_walked += 1, all_iterations += hits[i].iterations;
  }
  std::printf("%s %s: %.0f walked rays, %.2f iterations a ray\n", argv[1], argv[3], all_walked,
              all_iterations / all_walked);
  for (size_t k = 0; k < top.size(); ++k) {
    if (walked[k] == 0) continue;
    const uint32_t lo = k == 0 ? 0 : top[k - 1] + 1;
    if (top[k] == UINT32_MAX)
      std::printf("  %u or more iterations:", lo);
    else
      std::printf("  %u-%u iterations:", lo, top[k]);
    std::printf(" %5.1f %% of the rays, %5.1f %% of the iterations\n", 100 * walked[k] / all_walked,
                100 * iterations[k] / all_iterations);
  }
  return 0;
}
