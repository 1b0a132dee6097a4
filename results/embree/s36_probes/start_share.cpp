// Stop 36 probe (raytrace/README.md, "Stop 36"): how deep the stack a walk is handed shares
// its start cell's path, when handed the previous walk's end (its hit, as the C++ tracer
// does) or the previous walk's start cell; over the hits of the view's 1280x720 primary rays
// with their splat starts, in image order. Not part of the build: compiled by hand against
// a build's library, e.g.
//
//   c++ -O2 -DNDEBUG -mpopcnt -std=c++20 -I. results/embree/s36_probes/start_share.cpp \
//     -o /tmp/start_share build/libssvdag_core.a $(LIBS)
//   cd ../shared/data/meshes && /tmp/start_share /tmp/b13/svdag.ssv stanford-bunny/stanford-bunny.obj overview
//
// with LIBS the libraries of the ssvdag target's link line (build/CMakeFiles/ssvdag.dir/
// link.txt). Nothing is timed.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "structures/structure_file.h"

using namespace ssv;

int main(int argc, char** argv) {
  if (argc != 4) return 2;
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const int w = 1280, h = 720;
  const int levels = s.info().levels;
  const auto rays = primary_rays(v, s.info().grid, w, h);
  SplatPass splat(splat_camera(v, s.info().grid, w, h), 1);
  splat.prepare(s, splat_boxes_of(s));
  std::vector<float> start(rays.size());
  splat.starts_into(s, rays, start);
  const auto hits = trace_rays(s, rays, 1, start);
  auto shared = [&](const uint32_t a[3], const uint32_t b[3]) {
    const uint32_t d = (a[0] ^ b[0]) | (a[1] ^ b[1]) | (a[2] ^ b[2]);
    return d == 0 ? levels - 2 : std::min(levels - 2, levels - 1 - (31 - std::countl_zero(d)));
  };
  uint32_t prev_end[3] = {0, 0, 0}, prev_start[3] = {0, 0, 0};
  bool have = false;
  double s_end = 0, s_start = 0, s_best = 0;
  long n = 0, better = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    if (std::isinf(start[i])) continue;
    const SsvRay& r = rays[i];
    const float t = start[i];
    uint32_t c[3];
    const float p[3] = {r.ox + t * r.dx, r.oy + t * r.dy, r.oz + t * r.dz};
    const float n_ = float(1u << levels);
    for (int a = 0; a < 3; ++a) c[a] = uint32_t(std::clamp(p[a], 0.0f, n_ - 1));
    if (have && hits[i].hit) {
      const int e = shared(prev_end, c), st = shared(prev_start, c);
      s_end += e, s_start += st, s_best += std::max(e, st), better += st > e, ++n;
    }
    for (int a = 0; a < 3; ++a) prev_start[a] = c[a];
    if (hits[i].hit) prev_end[0] = hits[i].x, prev_end[1] = hits[i].y, prev_end[2] = hits[i].z;
    else for (int a = 0; a < 3; ++a) prev_end[a] = c[a];  // approximate: a miss's end unknown here
    have = true;
  }
  std::printf("%s: %ld hits after a walked ray; shared depth with the previous end %.2f, with the previous start %.2f, best of both %.2f (leaf depth %d); start deeper for %.1f %%\n",
              argv[1], n, s_end / n, s_start / n, s_best / n, levels - 2, 100.0 * better / n);
}
