// Bottom-up reduction per matching mode, fed a brick vector voxelized once per process.
//
//   BM_Reduce/plain/<scene>/levels:L      PlainDag only (SVDAG, ESVDAG)
//   BM_Reduce/sym_exact/<scene>/levels:L  SymDag, exact stabilisers (USSVDAG, SSVDAG)
//   BM_Reduce/sym_paper/<scene>/levels:L  SymDag, the paper's three invariance bits
//
// Each iteration constructs a Reducer, consumes the whole stream and finishes it (the SVO
// is counted, its bytes not kept). Counters: svo_nodes (input SVO nodes/s, also
// items_per_second), bricks (bricks/s), dag_nodes (DAG nodes produced), svo_node_count,
// brick_count (per pass); bytes_per_second is the brick stream consumed (16 bytes/brick).
#include <benchmark/benchmark.h>

#include <string>

#include "benchmarks/bench_scenes.h"

namespace ssv::bench {
namespace {

struct Mode {
  const char* name;
  bool symmetric;
  Matching matching;
};
constexpr Mode kModes[] = {
    {"plain", false, Matching::kIdentity},
    {"sym_exact", true, Matching::kExact},
    {"sym_paper", true, Matching::kPaper},
};

void BM_Reduce(benchmark::State& state, const char* name, Mode mode) {
  const int levels = int(state.range(0));
  const Voxelized& v = voxelized(name, levels);
  ReduceOptions opt;
  opt.levels = levels;
  opt.plain = !mode.symmetric;
  opt.symmetric = mode.symmetric;
  if (mode.symmetric) opt.sym_matching = mode.matching;
  opt.svo_stream = false;
  uint64_t svo_nodes = 0, dag_nodes = 0;
  for (auto _ : state) {
    Reducer r(opt);
    r.consume(v.bricks);
    Reducer::Result res = r.finish();
    svo_nodes = res.svo.total();
    dag_nodes = mode.symmetric ? res.sym->node_count() : res.plain->node_count();
    benchmark::DoNotOptimize(dag_nodes);
  }
  const double it = double(state.iterations());
  state.counters["svo_nodes"] = benchmark::Counter(double(svo_nodes) * it, benchmark::Counter::kIsRate);
  state.counters["bricks"] = benchmark::Counter(double(v.bricks.size()) * it, benchmark::Counter::kIsRate);
  state.counters["dag_nodes"] = double(dag_nodes);
  state.counters["svo_node_count"] = double(svo_nodes);
  state.counters["brick_count"] = double(v.bricks.size());
  state.SetItemsProcessed(int64_t(svo_nodes) * state.iterations());
  state.SetBytesProcessed(int64_t(v.bricks.size() * sizeof(Brick)) * state.iterations());
}

void LevelArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"levels"});
  for (int l = kMinBenchLevels; l <= max_bench_levels(); ++l) b->Args({l});
}

const bool registered = [] {
  for (const Mode& m : kModes)
    for (const char* s : kScenes) {
      const std::string n = std::string("BM_Reduce/") + m.name + "/" + s;
      benchmark::RegisterBenchmark(n.c_str(), BM_Reduce, s, m)->Apply(LevelArgs)
          ->MinTime(min_time(0.2))
          ->Unit(benchmark::kMillisecond);
    }
  return true;
}();

}  // namespace
}  // namespace ssv::bench
