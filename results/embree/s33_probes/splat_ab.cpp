// Two versions of the splat pass in one process (raytrace/profile_stops.md, "Stop 33"): an older
// splat.h, renamed into namespace ssv::rt::v0, against the tree's, on one view's 1280x720
// primary rays and one thread; each its least time over the rounds, the two timed in turn
// round after round (this machine's speed drifts within minutes, and separate processes
// also differ by where the linker put the code), every start compared bit for bit. The
// old copy, e.g. of 073d7ec:
//
//   git show 073d7ec:raytrace/cpu/splat.h | grep -v '^#pragma once\|^#include' | \
//     sed 's/^namespace ssv::rt {/namespace ssv::rt::v0 {/' > /tmp/splat_v0.h
//   c++ -O3 -DNDEBUG -mpopcnt -std=c++20 -I. -DSPLAT_V0='"/tmp/splat_v0.h"' \
//     results/embree/s33_probes/splat_ab.cpp -o /tmp/splat_ab build/libssvdag_core.a $(LIBS)
//   /tmp/splat_ab /tmp/b11/ssvdag.ssv stanford-bunny/stanford-bunny.obj overview 7
//
// with LIBS as results/embree/s30_probes/walk_probe.cpp says. The format is SSVDAG when
// the file's name holds "ssvdag", else SVDAG. AB_ONLY_NEW=1 times the tree's alone (perf).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
#include SPLAT_V0
using namespace ssv;
template <class F>
int run(ProbeFrame& f, int rounds, int passes) {
  auto boxes = splat_boxes_of(f.s);
  const SplatCamera cam = splat_camera(f.v, f.s.info().grid, 1280, 720);
  SplatScratch a, b;
  a.boxes = b.boxes = boxes.get();
  a.fixed_rays = b.fixed_rays = true;
  std::vector<float> sa(f.rays.size()), sb(f.rays.size());
  double ba = 1e30, bb = 1e30;
  for (int r = 0; r < rounds; ++r) {
    if (!getenv("AB_ONLY_NEW")) ba = std::min(ba, best_of(passes, [&] { rt::v0::splat_rows<F>(f.s, cam, f.rays, 0, 720, a, sa); }));
    bb = std::min(bb, best_of(passes, [&] { rt::splat_rows<F>(f.s, cam, f.rays, 0, 720, b, sb); }));
  }
  const bool same = std::memcmp(sa.data(), sb.data(), sa.size() * sizeof(float)) == 0;
  std::printf("old %.2f ms  new %.2f ms  new/old %.3f  starts %s\n", ba * 1e3, bb * 1e3, bb / ba, same ? "identical" : "DIFFER");
  return same ? 0 : 1;
}
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const int rounds = argc > 4 ? std::atoi(argv[4]) : 7;
  std::printf("%s %s: ", argv[1], argv[3]);
  if (std::string(argv[1]).find("ssvdag") != std::string::npos) return run<SsvdagFormat>(f, rounds, 5);
  return run<SvdagFormat>(f, rounds, 5);
}
