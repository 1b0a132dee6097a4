#pragma once
// Shared fixtures of the microbenchmarks: each procedural scene is generated once per
// process, each (scene, levels) voxelized once, and each (scene, levels, matching)
// reduced once, so every benchmark's timed loop measures only its own stage.
//
// Benchmark configuration from the environment (read once, at registration):
//   SSVDAG_BENCH_MAX_LEVELS   deepest level benchmarked (default 9, from 8; up to 12).
//   SSVDAG_BENCH_MIN_TIME     seconds per benchmark, for every family. Unset, each family
//                             sets its own short MinTime so the default run stays under a
//                             minute on 2 cores; these per-family values take precedence
//                             over --benchmark_min_time, so use this variable instead
//                             (or --benchmark_repetitions) for longer, steadier runs.
//                             The library appends it to every name ("/min_time:0.150").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "builders/mesh/scene_load.h"
#include "builders/reduce/reduce.h"
#include "builders/voxelize/voxelize.h"
#include "common/grid.h"
#include "structures/encode.h"

namespace ssv::bench {

inline constexpr int kMinBenchLevels = 8;
inline constexpr int kDefaultMaxBenchLevels = 9;
inline constexpr int kMaxBenchLevels = 12;  // beyond this a brick cache costs too much memory

// The benchmarked scenes, in registration order (index = the `scene` arg where one is used).
inline constexpr std::array<const char*, 3> kScenes = {"plant", "statue", "atrium"};

inline int max_bench_levels() {
  static const int v = [] {
    int m = kDefaultMaxBenchLevels;
    if (const char* e = std::getenv("SSVDAG_BENCH_MAX_LEVELS"); e && *e) {
      char* end = nullptr;
      const long x = std::strtol(e, &end, 10);
      if (end && *end == '\0') m = int(x);
    }
    return std::clamp(m, kMinBenchLevels, kMaxBenchLevels);
  }();
  return v;
}

// The MinTime of a family: SSVDAG_BENCH_MIN_TIME when set to a positive number, else `dflt`.
inline double min_time(double dflt) {
  static const double v = [] {
    if (const char* e = std::getenv("SSVDAG_BENCH_MIN_TIME"); e && *e) {
      char* end = nullptr;
      const double x = std::strtod(e, &end);
      if (end && *end == '\0' && x > 0) return x;
    }
    return 0.0;
  }();
  return v > 0 ? v : dflt;
}

// Each cache is filled lazily on first use (outside the timed loops) and lives until exit.
inline std::mutex& cache_mutex() {
  static std::mutex m;
  return m;
}

inline const TriangleSoup& scene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<TriangleSoup>> cache;
  std::lock_guard lock(cache_mutex());
  auto& p = cache[name];
  if (!p) p = std::make_unique<TriangleSoup>(make_procedural_scene(name));
  return *p;
}

inline GridSpec scene_grid(const TriangleSoup& soup, int levels) {
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  return grid_for_bounds(lo, hi, levels);
}

struct Voxelized {
  GridSpec grid;
  std::vector<Brick> bricks;
  VoxelizeStats stats;
};

// The brick stream of a scene at a level, collected once (voxelized with 2 threads; the
// stream is the same for any thread count).
inline const Voxelized& voxelized(const std::string& name, int levels) {
  static std::map<std::pair<std::string, int>, std::unique_ptr<Voxelized>> cache;
  const TriangleSoup& soup = scene(name);
  std::lock_guard lock(cache_mutex());
  auto& p = cache[{name, levels}];
  if (!p) {
    p = std::make_unique<Voxelized>();
    p->grid = scene_grid(soup, levels);
    p->stats = voxelize(soup, p->grid, 2, [&](std::span<const Brick> b) {
      p->bricks.insert(p->bricks.end(), b.begin(), b.end());
    });
  }
  return *p;
}

// One full reduction (PlainDag, SymDag with `matching`, SVO counts and bytes): the input
// of every encoder benchmark.
struct Reduced {
  EncodeInput input;
  Reducer::Result result;
};

inline const Reduced& reduced(const std::string& name, int levels, Matching matching) {
  static std::map<std::tuple<std::string, int, Matching>, std::unique_ptr<Reduced>> cache;
  const Voxelized& v = voxelized(name, levels);
  std::lock_guard lock(cache_mutex());
  auto& p = cache[{name, levels, matching}];
  if (!p) {
    ReduceOptions opt;
    opt.levels = levels;
    opt.plain = true;
    opt.symmetric = true;
    opt.sym_matching = matching;
    opt.svo_stream = true;
    Reducer r(opt);
    r.consume(v.bricks);
    p = std::make_unique<Reduced>(Reduced{EncodeInput{v.grid, v.stats.voxels}, r.finish()});
  }
  return *p;
}

}  // namespace ssv::bench
