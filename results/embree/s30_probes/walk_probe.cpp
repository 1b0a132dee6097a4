// Where a primary frame's walk time goes, by kind of ray (raytrace/profile_stops.md, "Stop 30").
// Not part of the build: compiled by hand against a build's library, e.g.
//
//   c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. results/embree/s30_probes/walk_probe.cpp \
//     -o /tmp/walk_probe build/libssvdag_core.a $(LIBS)
//   /tmp/walk_probe /tmp/b11/svdag.ssv stanford-bunny/stanford-bunny.obj overview
//
// with LIBS the libraries of the ssvdag target's link line (build/CMakeFiles/ssvdag.dir/
// link.txt). For the view's 1280x720 primary rays and splat starts (one thread), it prints
// the best of five passes of: the splat, the walk of every ray, the walk of each kind of ray
// alone (start +inf: the miss shortcut; a hit; a walked miss), the hits from the grid entry,
// the hits from 0.3 voxel before their hit (the walk's cost with an ideal start), and the
// distance in voxels from the splat's start to the hit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "structures/structure_file.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"

using namespace ssv;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: walk_probe STRUCTURE.ssv SCENE VIEW\n");
    return 2;
  }
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const int w = 1280, h = 720;
  const auto rays = primary_rays(v, s.info().grid, w, h);
  SplatPass splat(splat_camera(v, s.info().grid, w, h), 1);
  splat.prepare(s, splat_boxes_of(s));
  std::vector<float> start(rays.size());
  const double t_splat = best_of(5, [&] { splat.starts_into(s, rays, start); });
  const auto hits = trace_rays(s, rays, 1, start);
  const double t_all = best_of(5, [&] { trace_rays(s, rays, 1, start); });
  std::printf("%s %s: splat %.1f ms, walk of every ray %.1f ms\n", argv[1], argv[3], t_splat * 1e3, t_all * 1e3);
  const char* kinds[3] = {"miss shortcut (start +inf)", "hit", "walked miss"};
  std::vector<SsvRay> kr[3];
  std::vector<float> ks[3];
  uint64_t iterations[3] = {0, 0, 0};
  std::vector<float> ideal;
  std::vector<double> gap;
  for (size_t i = 0; i < rays.size(); ++i) {
    const int k = std::isinf(start[i]) ? 0 : hits[i].hit ? 1 : 2;
    kr[k].push_back(rays[i]);
    ks[k].push_back(start[i]);
    iterations[k] += hits[i].iterations;
    if (k == 1) {
      ideal.push_back(hits[i].t - 0.3f / ray_length(rays[i]));
      gap.push_back(double(hits[i].t - start[i]) * ray_length(rays[i]));
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (kr[k].empty()) continue;
    const double t = best_of(5, [&] { trace_rays(s, kr[k], 1, ks[k]); });
    std::printf("  %s: %zu rays, %.2f iterations a ray, %.1f ms, %.0f ns a ray\n", kinds[k], kr[k].size(),
                double(iterations[k]) / double(kr[k].size()), t * 1e3, t * 1e9 / double(kr[k].size()));
  }
  if (kr[1].empty()) return 0;
  const double t_cold = best_of(3, [&] { trace_rays(s, kr[1], 1); });
  uint64_t it_ideal = 0;
  for (const SsvHit& x : trace_rays(s, kr[1], 1, ideal)) it_ideal += x.iterations;
  const double t_ideal = best_of(5, [&] { trace_rays(s, kr[1], 1, ideal); });
  std::printf("  hits from the grid entry: %.1f ms; from 0.3 voxel before the hit: %.1f ms, %.2f iterations, %.0f ns a ray\n",
              t_cold * 1e3, t_ideal * 1e3, double(it_ideal) / double(kr[1].size()), t_ideal * 1e9 / double(kr[1].size()));
  std::sort(gap.begin(), gap.end());
  double mean = 0;
  for (double g : gap) mean += g;
  mean /= double(gap.size());
  std::printf("  splat start to hit, voxels: mean %.2f, p10 %.2f, median %.2f, p90 %.2f, p99 %.2f\n", mean,
              gap[gap.size() / 10], gap[gap.size() / 2], gap[gap.size() * 9 / 10], gap[gap.size() * 99 / 100]);
  return 0;
}
