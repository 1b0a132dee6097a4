// What a hit's walk does from the splat's start and from 0.3 voxel before its voxel
// (raytrace/README.md, "Stop 34"): iterations, descents, the empty cubes it leaves by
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
#include <cmath>
#include <cstdio>
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "raytrace/render/camera.h"
#include "structures/structure_file.h"
using namespace ssv;
static float length(const SsvRay& r) { return std::sqrt(r.dx * r.dx + r.dy * r.dy + r.dz * r.dz); }
static void reset() { for (auto& x : rt::ssv_probe_hist) x = 0; for (auto& x : rt::ssv_probe_pops) x = 0; rt::ssv_probe_desc = 0; for (auto& x : rt::ssv_probe_sib) x = 0; }
static void show(const char* what, const std::vector<SsvHit>& h, size_t n) {
  uint64_t it = 0; for (auto& x : h) it += x.iterations;
  std::printf("%s: %.2f iterations, %.2f descents a hit; empty cubes left by side:", what, double(it) / n, double(rt::ssv_probe_desc) / n);
  for (int k = 0; k < 20; ++k) if (rt::ssv_probe_hist[k]) std::printf(" %d:%.2f", 1 << k, double(rt::ssv_probe_hist[k]) / n);
  std::printf("; of them to a sibling:");
  for (int k = 0; k < 20; ++k) if (rt::ssv_probe_sib[k]) std::printf(" %d:%.2f", 1 << k, double(rt::ssv_probe_sib[k]) / n);
  std::printf("; pops by levels:");
  for (int k = 0; k < 20; ++k) if (rt::ssv_probe_pops[k]) std::printf(" %d:%.2f", k, double(rt::ssv_probe_pops[k]) / n);
  std::printf("\n");
}
int main(int argc, char** argv) {
  const Structure s = load_structure(argv[1]);
  const View v = named_view(argv[2], argv[3]);
  const int w = 1280, h = 720;
  const auto rays = primary_rays(v, s.info().grid, w, h);
  SplatPass splat(splat_camera(v, s.info().grid, w, h), 1);
  splat.prepare(s, splat_boxes_of(s));
  std::vector<float> start(rays.size());
  splat.starts_into(s, rays, start);
  const auto hits = trace_rays(s, rays, 1, start);
  std::vector<SsvRay> hr; std::vector<float> hs, ideal;
  for (size_t i = 0; i < rays.size(); ++i) if (hits[i].hit) { hr.push_back(rays[i]); hs.push_back(start[i]); ideal.push_back(hits[i].t - 0.3f / length(rays[i])); }
  std::printf("%s %s: %zu hits\n", argv[1], argv[3], hr.size());
  reset(); auto a = trace_rays(s, hr, 1, hs); show("  from the splat's start", a, hr.size());
  reset(); auto b = trace_rays(s, hr, 1, ideal); show("  from 0.3 voxel before", b, hr.size());
}
