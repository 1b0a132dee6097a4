// Voxelizer throughput on the procedural scenes, and the calibration workload.
//
//   BM_Voxelize/<scene>/levels:L/threads:1            CPU time of the calling thread
//   BM_Voxelize/<scene>/levels:L/threads:2/real_time  wall time (the workers' CPU time is
//                                                      not the caller's)
//   BM_Calibration                                     fixed pure-CPU hash-cons loop
//
// Counters: voxels (voxels/s), bricks (bricks/s), voxel_count / brick_count / triangles /
// chunks (per pass); bytes_per_second is the emitted brick stream (16 bytes per brick).
// This file also sets the run's custom context (git revision, level range, scenes).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "benchmarks/bench_scenes.h"
#include "common/version.h"

namespace ssv::bench {
namespace {

void BM_Voxelize(benchmark::State& state, const char* name) {
  const int levels = int(state.range(0));
  const int threads = int(state.range(1));
  const TriangleSoup& soup = scene(name);
  const GridSpec grid = scene_grid(soup, levels);
  VoxelizeStats st;
  for (auto _ : state) {
    uint64_t last = 0;
    st = voxelize(soup, grid, threads, [&](std::span<const Brick> b) { last = b.back().code; });
    benchmark::DoNotOptimize(last);
  }
  const double it = double(state.iterations());
  state.counters["voxels"] = benchmark::Counter(double(st.voxels) * it, benchmark::Counter::kIsRate);
  state.counters["bricks"] = benchmark::Counter(double(st.bricks) * it, benchmark::Counter::kIsRate);
  state.counters["voxel_count"] = double(st.voxels);
  state.counters["brick_count"] = double(st.bricks);
  state.counters["triangles"] = double(soup.triangle_count());
  state.counters["chunks"] = double(st.chunks);
  state.SetBytesProcessed(int64_t(st.bricks * sizeof(Brick)) * state.iterations());
}

template <int Threads>
void VoxelizeArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"levels", "threads"});
  for (int l = kMinBenchLevels; l <= max_bench_levels(); ++l) b->Args({l, Threads});
}

// A fixed, deterministic pure-CPU workload for normalising throughput across machines:
// hash-consing 2^18 synthetic 4-word keys (2^14 distinct, visited in a scrambled order)
// into an open-addressing table, the reducer's inner loop without any project code.
// ~1 MiB of working set; nothing depends on the scenes, the thread count or the environment.
constexpr uint32_t kCalibDistinct = 1u << 14;
constexpr uint32_t kCalibKeys = 1u << 18;

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint32_t calibration_pass(std::vector<uint64_t>& slots, std::vector<uint32_t>& records) {
  std::fill(slots.begin(), slots.end(), 0);
  records.clear();
  const size_t mask = slots.size() - 1;
  for (uint32_t i = 0; i < kCalibKeys; ++i) {
    const uint32_t k = (i * 0x9E3779B1u) & (kCalibDistinct - 1);  // odd multiplier: a permutation
    const uint64_t a = splitmix64(k), b = splitmix64(a);
    const uint32_t key[4] = {uint32_t(a), uint32_t(a >> 32), uint32_t(b), uint32_t(b >> 32)};
    uint64_t h = 0x243F6A8885A308D3ull;
    for (uint32_t w : key) h = ((h ^ w) * 0x9E3779B97F4A7C15ull) ^ (h >> 29);
    const uint32_t tag = uint32_t(h >> 32);
    for (size_t s = tag & mask;; s = (s + 1) & mask) {
      const uint64_t e = slots[s];
      if (e == 0) {
        records.insert(records.end(), key, key + 4);
        slots[s] = uint64_t(tag) << 32 | uint32_t(records.size() / 4);
        break;
      }
      if (uint32_t(e >> 32) == tag) {
        const uint32_t* r = records.data() + 4 * (uint32_t(e) - 1);
        if (r[0] == key[0] && r[1] == key[1] && r[2] == key[2] && r[3] == key[3]) break;
      }
    }
  }
  return uint32_t(records.size() / 4);
}

void BM_Calibration(benchmark::State& state) {
  std::vector<uint64_t> slots(2 * kCalibDistinct);
  std::vector<uint32_t> records;
  records.reserve(4 * kCalibDistinct);
  uint32_t unique = 0;
  for (auto _ : state) {
    unique = calibration_pass(slots, records);
    benchmark::DoNotOptimize(unique);
    benchmark::ClobberMemory();
  }
  if (unique != kCalibDistinct) state.SkipWithError("calibration workload is not deterministic");
  state.counters["unique"] = double(unique);
  state.counters["keys"] = double(kCalibKeys);
  state.SetItemsProcessed(int64_t(kCalibKeys) * state.iterations());
}

const bool registered = [] {
  benchmark::AddCustomContext("git_revision", git_revision());
  benchmark::AddCustomContext("ssvdag_version", project_version());
  // How ssvdag itself was compiled (library_build_type is the benchmark library's): the
  // report shows benchmark figures of optimised builds only.
#if defined(NDEBUG) && defined(__OPTIMIZE__)
  benchmark::AddCustomContext("ssvdag_build", "release");
#else
  benchmark::AddCustomContext("ssvdag_build", "debug");
#endif
  benchmark::AddCustomContext("bench_levels",
                              std::to_string(kMinBenchLevels) + ".." + std::to_string(max_bench_levels()));
  std::string scenes;
  for (const char* s : kScenes) scenes += (scenes.empty() ? "proc:" : ",proc:") + std::string(s);
  benchmark::AddCustomContext("bench_scenes", scenes);
  const char* mt = std::getenv("SSVDAG_BENCH_MIN_TIME");
  benchmark::AddCustomContext("bench_min_time", mt && *mt ? mt : "per-family defaults");
  benchmark::AddCustomContext("hardware_concurrency", std::to_string(std::thread::hardware_concurrency()));

  benchmark::RegisterBenchmark("BM_Calibration", BM_Calibration)->MinTime(min_time(0.5))->Unit(benchmark::kMicrosecond);
  for (const char* s : kScenes) {
    const std::string n = std::string("BM_Voxelize/") + s;
    benchmark::RegisterBenchmark(n.c_str(), BM_Voxelize, s)->Apply(VoxelizeArgs<1>)
        ->MinTime(min_time(0.4))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(n.c_str(), BM_Voxelize, s)
        ->Apply(VoxelizeArgs<2>)
        ->MinTime(min_time(0.4))
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
}  // namespace ssv::bench
