// A look-ahead descent (realistic, SVDAG only): before walking ray i, the driver descends the
// path of ray i + K's start cell from the previous look-ahead's path (as the hand-over does),
// reading the nodes itself, and prefetches the bottom of it (the brick's grid word included).
// Stop 38 (raytrace/README.md, "Stop 38"). Not part of the build: compiled by hand as
// results/embree/s30_probes/walk_probe.cpp is, run as PROBE FILE.ssv SCENE VIEW from the
// meshes' folder. The walk of every ray of the frame from its splat start, plain against
// two realistic look-aheads (run: descended whole before ray i; run_pipe: C cursors, one
// level a step); `run`'s K sweep is left from its first run (walk_cost.txt).
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include "raytrace/cpu/traversal.h"
#include "results/embree/probe_best_of.h"
#include "results/embree/probe_frame.h"
using namespace ssv;
using F = SvdagFormat;
using T = rt::Traversal<F>;
int main(int argc, char** argv) {
  ProbeFrame f = probe_frame(argv[1], argv[2], argv[3]);
  const ssv_buf_t b{f.s.words().data()};
  const uint32_t levels = uint32_t(f.s.info().levels);
  const int leaf = int(levels) - 2;
  const float inf = std::numeric_limits<float>::infinity();
  const size_t n = f.rays.size();
  std::vector<std::array<uint32_t, 3>> cell(n);
  for (size_t i = 0; i < n; ++i) cell[i] = cell_at(f.rays[i], f.start[i] == inf ? 0.0f : f.start[i], levels);
  std::vector<SsvHit> out(n);
  auto run = [&](int K, bool pf) {
    return best_of(3, [&] {
      SsvWalk w = T::ssv_walk_cold();
      uint32_t stack[32];
      stack[0] = F::root(b);
      int valid = 0;  // stack[0..valid] hold the path of (px, py, pz)
      uint32_t px = 0, py = 0, pz = 0;
      for (size_t i = 0; i < n; ++i) {
        const size_t j = i + size_t(K);
        if (pf && j < n && f.start[j] != inf) {
          const uint32_t x = cell[j][0], y = cell[j][1], z = cell[j][2];
          const uint32_t diff = (x ^ px) | (y ^ py) | (z ^ pz);
          int d = diff ? std::min(valid, int(levels) - 1 - (31 - std::countl_zero(diff))) : valid;
          uint32_t node = stack[d];
          for (; d < leaf; ++d) {
            const int bit = int(levels) - 1 - d;
            const uint32_t s = (x >> bit & 1) | (y >> bit & 1) << 1 | (z >> bit & 1) << 2;
            if (!F::has_child(b, d, node, s)) break;
            ssv_uint tag;
            node = F::child(b, d, node, s, tag);
            stack[d + 1] = node;
            __builtin_prefetch(&b.words[node]);
          }
          valid = d;
          px = x, py = y, pz = z;
          if (d == leaf) {  // the brick: its grid's pointer and word
            const uint32_t k = (x >> 1 & 1) | (y >> 1 & 1) << 1 | (z >> 1 & 1) << 2;
            const uint32_t hdr = b.words[node];
            if (hdr >> k & 1) __builtin_prefetch(&b.words[b.words[svdag_pointer_word(hdr, node, k)]]);
          }
        }
        out[i] = f.start[i] == inf ? T::ssv_no_hit() : T::ssv_walk(b, levels, f.rays[i], f.start[i], w);
      }
    });
  };
  // Pipelined: C cursors, each descending one ray's start path one level a step (the node it
  // reads was prefetched a step before), taking the next ray when done; rays already walked
  // are skipped.
  struct Cursor { uint32_t stack[32]; int valid = 0, d = -1; uint32_t x = 0, y = 0, z = 0, node = 0; size_t j = 0; };
  auto run_pipe = [&](int C, int lead) {
    return best_of(3, [&] {
      SsvWalk w = T::ssv_walk_cold();
      std::vector<Cursor> cur(static_cast<size_t>(C));
      for (auto& c : cur) c.stack[0] = F::root(b);
      size_t next = 0;
      auto take = [&](Cursor& c, size_t i) {
        if (next < i + 1) next = i + 1;
        while (next < n && f.start[next] == inf) ++next;
        if (next >= n || next > i + size_t(lead)) { c.d = -1; return; }
        c.j = next++;
        const uint32_t x = cell[c.j][0], y = cell[c.j][1], z = cell[c.j][2];
        const uint32_t diff = (x ^ c.x) | (y ^ c.y) | (z ^ c.z);
        c.d = diff ? std::min(c.valid, int(levels) - 1 - (31 - std::countl_zero(diff))) : c.valid;
        c.x = x, c.y = y, c.z = z;
        c.node = c.stack[c.d];
      };
      for (size_t i = 0; i < n; ++i) {
        for (auto& c : cur) {
          if (c.d < 0 || c.j <= i) take(c, i);
          if (c.d < 0) continue;
          if (c.d == leaf + 1) {  // the grid's pointer, prefetched a step before: its grid word
            __builtin_prefetch(&b.words[b.words[c.node]]);
            c.d = -1;
            continue;
          }
          if (c.d == leaf) {
            const uint32_t k = (c.x >> 1 & 1) | (c.y >> 1 & 1) << 1 | (c.z >> 1 & 1) << 2;
            const uint32_t hdr = b.words[c.node];
            c.valid = leaf;
            if (hdr >> k & 1) {
              c.node = svdag_pointer_word(hdr, c.node, k);
              __builtin_prefetch(&b.words[c.node]);
              c.d = leaf + 1;
            } else {
              c.d = -1;
            }
            continue;
          }
          const int bit = int(levels) - 1 - c.d;
          const uint32_t s = (c.x >> bit & 1) | (c.y >> bit & 1) << 1 | (c.z >> bit & 1) << 2;
          if (!F::has_child(b, c.d, c.node, s)) { c.valid = c.d; c.d = -1; continue; }
          ssv_uint tag;
          c.node = F::child(b, c.d, c.node, s, tag);
          ++c.d;
          c.stack[c.d] = c.node;
          c.valid = c.d;
          __builtin_prefetch(&b.words[c.node]);
        }
        out[i] = f.start[i] == inf ? T::ssv_no_hit() : T::ssv_walk(b, levels, f.rays[i], f.start[i], w);
      }
    });
  };
  for (int round = 0; round < 5; ++round) {
    const double t0 = run(0, false), a = run_pipe(2, 16), c4 = run_pipe(4, 16), c8 = run_pipe(8, 32);
    std::printf("round %d: plain %.1f ms, pipelined C=2 %.3f, C=4 %.3f, C=8 %.3f\n", round, t0 * 1e3, a / t0, c4 / t0, c8 / t0);
  }
}
