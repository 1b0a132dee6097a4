// What hiding the walk's memory latency could save at most (raytrace/profile_stops.md, "Stop
// 32"). The view's 1280x720 primary rays (SVDAG), walked from their splat starts in image
// order on one thread with the warm hand-over of trace_rays, plainly and with an oracle:
// before each ray, a software prefetch of every node that the ray `ahead` places later
// reads (or of its first `cap` node reads only), those nodes logged by a first walk
// through a wrapper of the format that records each node read. The variants are timed in
// turn, round after round (this machine's speed drifts by tens of percent within
// minutes), each its least time over the rounds; every variant's hits are compared with
// trace_rays'. WALK_ORACLE_BLOCKS=1 times each variant's rounds one after another
// instead. Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp says, e.g.
//
//   /tmp/walk_oracle /tmp/b13/svdag.ssv stanford-bunny/stanford-bunny.obj overview 7
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"

using namespace ssv;

namespace {

// SVDAG's interface, each node read logged (its first word's index).
struct LogSvdag {
  static inline std::vector<uint32_t>* log = nullptr;
  static void note(ssv_uint n) {
    if (log->empty() || log->back() != n) log->push_back(n);
  }
  static ssv_uint root(ssv_buf_t b) { return SvdagFormat::root(b); }
  static ssv_uint root_tag(ssv_buf_t b) { return SvdagFormat::root_tag(b); }
  static ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return SvdagFormat::child_mask(b, l, n); }
  static ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) {
    note(n);
    return SvdagFormat::has_child(b, l, n, s);
  }
  static ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) {
    note(n);
    return SvdagFormat::child(b, l, n, s, t);
  }
  static void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) {
    note(n);
    SvdagFormat::leaf(b, n, lo, hi);
  }
};

template <class F, bool kPrefetch>
void walk(const Structure& s, const std::vector<SsvRay>& rays, const std::vector<float>& start, std::vector<SsvHit>& out,
          const std::vector<uint32_t>& nodes, const std::vector<size_t>& first, size_t ahead, size_t cap = SIZE_MAX) {
  const ssv_buf_t b{s.words().data()};
  const uint32_t levels = uint32_t(s.info().levels);
  SsvWalk w = rt::Traversal<F>::ssv_walk_cold();
  const SsvHit miss = rt::Traversal<F>::ssv_no_hit();
  for (size_t i = 0; i < rays.size(); ++i) {
    if constexpr (kPrefetch) {
      if (i + ahead < rays.size())
        for (size_t k = first[i + ahead]; k < std::min(first[i + ahead + 1], first[i + ahead] + cap); ++k) {
          __builtin_prefetch(b.words + nodes[k]);
          __builtin_prefetch(b.words + nodes[k] + 8);  // a node of 9 words may straddle two lines
        }
    }
    out[i] = std::isinf(start[i]) ? miss : rt::Traversal<F>::ssv_walk(b, levels, rays[i], start[i], w);
  }
}

bool same(const std::vector<SsvHit>& a, const std::vector<SsvHit>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].hit != b[i].hit || a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z || a[i].t != b[i].t ||
        a[i].axis != b[i].axis || a[i].iterations != b[i].iterations)
      return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: walk_oracle STRUCTURE.ssv SCENE VIEW PASSES\n");
    return 2;
  }
  const ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const Structure& s = f.s;
  if (s.info().format != Format::kSvdag) {
    std::fprintf(stderr, "walk_oracle: an SVDAG structure, please\n");
    return 2;
  }
  const int passes = std::atoi(argv[4]);
  const auto& rays = f.rays;
  const auto& start = f.start;
  const auto ref = trace_rays(s, rays, 1, start);
  // The nodes each ray reads, in the order of the plain walk (the same hand-over).
  std::vector<uint32_t> nodes;
  std::vector<size_t> first(rays.size() + 1, 0);
  {
    const ssv_buf_t b{s.words().data()};
    SsvWalk w = rt::Traversal<LogSvdag>::ssv_walk_cold();
    LogSvdag::log = &nodes;
    for (size_t i = 0; i < rays.size(); ++i) {
      first[i] = nodes.size();
      if (!std::isinf(start[i])) rt::Traversal<LogSvdag>::ssv_walk(b, uint32_t(s.info().levels), rays[i], start[i], w);
    }
    first[rays.size()] = nodes.size();
  }
  // Plain; all of a ray's nodes `ahead` rays ahead; its first `cap` node reads (its
  // descent from the hand-over towards its start) 4 rays ahead.
  struct Variant {
    size_t ahead, cap;
    double best = 1e30;
    bool same = true;
  };
  std::vector<Variant> vs = {{0, 0}, {1, SIZE_MAX}, {2, SIZE_MAX}, {4, SIZE_MAX}, {8, SIZE_MAX}, {16, SIZE_MAX},
                             {4, 1}, {4, 2}, {4, 4}, {4, 8}};
  std::vector<SsvHit> out(rays.size());
  // WALK_ORACLE_BLOCKS: how the first form of this probe timed them.
  const bool blocks = std::getenv("WALK_ORACLE_BLOCKS") != nullptr;
  for (int r = 0; r < passes * (blocks ? int(vs.size()) : 1); ++r)
    for (size_t k = 0; k < vs.size(); ++k) {
      if (blocks && k != size_t(r / passes)) continue;
      Variant& x = vs[k];
      const double t = best_of(1, [&] {
        if (x.ahead == 0)
          walk<SvdagFormat, false>(s, rays, start, out, nodes, first, 0);
        else
          walk<SvdagFormat, true>(s, rays, start, out, nodes, first, x.ahead, x.cap);
      });
      x.best = std::min(x.best, t);
      x.same = x.same && same(out, ref);
    }
  std::printf("%s %s: %.2f node reads logged a ray (of all rays); best of %d rounds: plain walk %.1f ms%s\n", argv[1],
              argv[3], double(nodes.size()) / double(rays.size()), passes, vs[0].best * 1e3, vs[0].same ? "" : " (HITS DIFFER)");
  for (size_t k = 1; k < vs.size(); ++k) {
    const Variant& x = vs[k];
    if (x.cap == SIZE_MAX)
      std::printf("  oracle prefetch of all its nodes, %2zu rays ahead: ", x.ahead);
    else
      std::printf("  oracle prefetch of its first %zu node reads, %zu rays ahead: ", x.cap, x.ahead);
    std::printf("%.1f ms (%.3f of plain)%s\n", x.best * 1e3, x.best / vs[0].best, x.same ? "" : " (HITS DIFFER)");
  }
  bool ok = true;
  for (const Variant& x : vs) ok = ok && x.same;
  return ok ? 0 : 1;
}
