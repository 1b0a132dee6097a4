// What the walk of a hit costs with its nodes and branches fresh from the same walk
// (raytrace/profile_stops.md, "Stop 31"): the view's 1280x720 primary rays that hit, from the
// splat's starts, walked once each in image order, then each twice in a row; the second
// walk's time is the difference (best of 7 passes each, one thread). Compiled by hand as
// results/embree/s30_probes/walk_probe.cpp says; arguments STRUCTURE.ssv SCENE VIEW.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "raytrace/cpu/cpu_tracer.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"

using namespace ssv;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: walk_twice STRUCTURE.ssv SCENE VIEW\n");
    return 2;
  }
  const ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const Structure& s = f.s;
  const auto& rays = f.rays;
  const auto& start = f.start;
  const auto hits = trace_rays(s, rays, 1, start);
  std::vector<SsvRay> once, twice;
  std::vector<float> s1, s2;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!hits[i].hit) continue;
    once.push_back(rays[i]), s1.push_back(start[i]);
    for (int c = 0; c < 2; ++c) twice.push_back(rays[i]), s2.push_back(start[i]);
  }
  const double t1 = best_of(7, [&] { trace_rays(s, once, 1, s1); });
  const double t2 = best_of(7, [&] { trace_rays(s, twice, 1, s2); });
  const double n = double(once.size());
  std::printf("%s %s: %zu hits; once %.1f ms (%.0f ns a hit), twice %.1f ms: the second walk %.0f ns a hit\n", argv[1],
              argv[3], once.size(), t1 * 1e3, t1 * 1e9 / n, t2 * 1e3, (t2 - t1) * 1e9 / n);
  return 0;
}
