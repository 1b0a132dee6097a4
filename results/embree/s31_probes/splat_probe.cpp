// The splat pass alone on one view (raytrace/profile_stops.md, "Stop 31"): its best time of N
// passes over the view's 1280x720 primary rays, one thread; with a last argument `one`,
// the fill one pixel at a time (SplatPass::set_one_pixel_fill). Not part of the build:
// compiled by hand against a build's library, as results/embree/s30_probes/walk_probe.cpp
// says, e.g.
//
//   /tmp/splat_probe /tmp/b13/svdag.ssv stanford-bunny/stanford-bunny.obj overview 15 [one]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "structures/structure_file.h"
#include "results/embree/probe_best_of.h"

using namespace ssv;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: splat_probe STRUCTURE.ssv SCENE VIEW PASSES [one]\n");
    return 2;
  }
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const int passes = std::atoi(argv[4]);
  const auto rays = primary_rays(v, s.info().grid, 1280, 720);
  SplatPass splat(splat_camera(v, s.info().grid, 1280, 720), 1);
  splat.prepare(s, splat_boxes_of(s));
  if (argc > 5 && std::string(argv[5]) == "one") splat.set_one_pixel_fill(true);
  std::vector<float> start(rays.size());
  const double best = best_of(passes, [&] { splat.starts_into(s, rays, start); });
  std::printf("%s %s: splat best of %d %.2f ms\n", argv[1], argv[3], passes, best * 1e3);
  return 0;
}
