// The splat of a frame (fixed rays, as PrimaryTrace), compiled here with -g for perf.
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is (c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. PROBE
// build/libssvdag_core.a LIBS -lpthread; -g for perf), run as PROBE FILE.ssv SCENE VIEW [PASSES]
// from the meshes' folder.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
int main(int argc, char** argv) {
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const auto rays = primary_rays(v, s.info().grid, 1280, 720);
  const SplatCamera cam = splat_camera(v, s.info().grid, 1280, 720);
  auto boxes = splat_boxes_of(s);
  SplatScratch sc;
  sc.boxes = boxes.get();
  sc.fixed_rays = true;
  std::vector<float> start(rays.size());
  const double t = best_of(atoi(argv[4]), [&] { rt::splat_rows<SvdagFormat>(s, cam, rays, 0, 720, sc, start); });
  uint64_t h = 0;
  for (float x : start) { uint32_t u; std::memcpy(&u, &x, 4); h = h * 1000003u + u; }
  std::printf("splat best %.2f ms, visits %llu, starts hash %016llx\n", t * 1e3, (unsigned long long)sc.visits, (unsigned long long)h);
}
