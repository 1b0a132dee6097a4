// Per hit, the walk's node reads by kind, from the splat's start and from 0.3 voxel before
// the hit (the floor's ideal start; raytrace/profile_stops.md, "Stop 33"), on an SVDAG: the child
// tests, the descents and the bricks read, a format wrapper counting them, with the warm
// hand-over of trace_rays; and the distinct nodes those walks read in the frame, with
// their bytes (header and pointers). Counts only, nothing timed. Not part of the build:
// compiled by hand as results/embree/s30_probes/walk_probe.cpp says, e.g.
//
//   /tmp/descent_count /tmp/b13/svdag.ssv stanford-bunny/stanford-bunny.obj overview
#include <cmath>
#include <cstdio>
#include <unordered_set>
#include <vector>
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
namespace {
struct Count {
  static inline uint64_t n_has = 0, n_child = 0, n_leaf = 0;
  static inline std::unordered_set<uint64_t>* seen = nullptr;
  static void note(ssv_uint l, ssv_uint n) { if (seen) seen->insert((uint64_t(l) << 32) | n); }
  static ssv_uint root(ssv_buf_t b) { return SvdagFormat::root(b); }
  static ssv_uint root_tag(ssv_buf_t b) { return SvdagFormat::root_tag(b); }
  static ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return SvdagFormat::child_mask(b, l, n); }
  static ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) { ++n_has; note(l, n); return SvdagFormat::has_child(b, l, n, s); }
  static ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) { ++n_child; return SvdagFormat::child(b, l, n, s, t); }
  static void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) { ++n_leaf; note(99, n); SvdagFormat::leaf(b, n, lo, hi); }
};
}  // namespace
int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: descent_count STRUCTURE.ssv SCENE VIEW\n");
    return 2;
  }
  const ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const ssv_buf_t b{f.s.words().data()};
  if (f.s.info().format != Format::kSvdag || svdag_leaf2(b) == 0u) {
    std::fprintf(stderr, "descent_count: an SVDAG with 2^3 leaves, please (its byte count reads their nodes)\n");
    return 2;
  }
  const uint32_t levels = uint32_t(f.s.info().levels);
  const auto ref = trace_rays(f.s, f.rays, 1, f.start);
  std::vector<SsvRay> hr; std::vector<float> hs, hi;
  for (size_t i = 0; i < f.rays.size(); ++i)
    if (!std::isinf(f.start[i]) && ref[i].hit) { hr.push_back(f.rays[i]); hs.push_back(f.start[i]); hi.push_back(ref[i].t - 0.3f / ray_length(f.rays[i])); }
  for (int k = 0; k < 2; ++k) {
    std::unordered_set<uint64_t> seen; Count::seen = &seen;
    Count::n_has = Count::n_child = Count::n_leaf = 0;
    SsvWalk w = rt::Traversal<Count>::ssv_walk_cold();
    uint64_t it = 0;
    for (size_t i = 0; i < hr.size(); ++i) it += rt::Traversal<Count>::ssv_walk(b, levels, hr[i], k == 0 ? hs[i] : hi[i], w).iterations;
    uint64_t bytes = 0;
    // Every node read, the bricks' too (level L-2 nodes of 2^3 leaves), is a header and one
    // pointer word per present child.
    for (uint64_t key : seen) bytes += 4 * (1 + __builtin_popcount(f.s.words()[ssv_uint(key)] & 0xFF));
    const double nh = double(hr.size());
    std::printf("%s %s hits from %s: %zu hits, %.2f iterations, %.2f child tests, %.2f descents, %.2f bricks a hit; %zu distinct nodes read (%.1f MB)\n",
                argv[1], argv[3], k == 0 ? "the splat's start" : "0.3 voxel before", hr.size(), it / nh, Count::n_has / nh, Count::n_child / nh, Count::n_leaf / nh, seen.size(), bytes / 1e6);
  }
}
