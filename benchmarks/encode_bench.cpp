// The five encoders, each fed the same reduction of a scene (PlainDag, SymDag with exact
// matching, SVO bytes), computed once per process.
//
//   BM_EncodeSvo/<scene>/levels:L
//   BM_EncodeSvdag/<scene>/levels:L
//   BM_EncodeUssvdag/<scene>/levels:L
//   BM_EncodeEsvdag/<scene>/levels:L/ordering:O/compact_pointers:C
//   BM_EncodeSsvdag/<scene>/levels:L/ordering:O/compact_pointers:C
//
// ordering 0 = refs (the paper), 1 = refs-per-word; compact_pointers 0 = every pointer
// 32 bits (ablation), 1 = compact. The label repeats the options by name.
// bytes_per_second is the encoded word buffer produced per second; counters: output_bytes
// (buffer), data_bytes (node data, what build.json reports), nodes, bits_per_voxel.
#include <benchmark/benchmark.h>

#include <string>

#include "benchmarks/bench_scenes.h"

namespace ssv::bench {
namespace {

enum class Enc { kSvo, kSvdag, kUssvdag, kEsvdag, kSsvdag };

Structure encode_one(Enc e, const Reduced& r, const EncodeOptions& opt) {
  const Reducer::Result& res = r.result;
  switch (e) {
    case Enc::kSvo: return encode_svo(*res.svo_stream, res.svo, r.input);
    case Enc::kSvdag: return encode_svdag(*res.plain, r.input);
    case Enc::kUssvdag: return encode_ussvdag(*res.sym, r.input);
    case Enc::kEsvdag: return encode_esvdag(*res.plain, r.input, opt);
    case Enc::kSsvdag: return encode_ssvdag(*res.sym, r.input, opt);
  }
  __builtin_unreachable();
}

bool has_options(Enc e) { return e == Enc::kEsvdag || e == Enc::kSsvdag; }

void BM_Encode(benchmark::State& state, const char* name, Enc enc) {
  const int levels = int(state.range(0));
  EncodeOptions opt;
  if (has_options(enc)) {
    opt.ordering = state.range(1) ? Ordering::kRefsPerWord : Ordering::kRefs;
    opt.compact_pointers = state.range(2) != 0;
    state.SetLabel(std::string(ordering_name(opt.ordering)) +
                   (opt.compact_pointers ? ",compact-pointers" : ",no-pointer-compaction"));
  }
  const Reduced& r = reduced(name, levels, Matching::kExact);
  uint64_t out_bytes = 0, data_bytes = 0, nodes = 0;
  double bpv = 0;
  for (auto _ : state) {
    const Structure s = encode_one(enc, r, opt);
    out_bytes = s.words().size() * sizeof(uint32_t);
    data_bytes = s.info().data_bytes;
    nodes = s.info().nodes();
    bpv = s.info().bits_per_voxel();
    benchmark::DoNotOptimize(s.words().data());
  }
  state.SetBytesProcessed(int64_t(out_bytes) * state.iterations());
  state.counters["output_bytes"] = double(out_bytes);
  state.counters["data_bytes"] = double(data_bytes);
  state.counters["nodes"] = double(nodes);
  state.counters["bits_per_voxel"] = bpv;
}

void PlainArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"levels"});
  for (int l = kMinBenchLevels; l <= max_bench_levels(); ++l) b->Args({l});
}

void OptionArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"levels", "ordering", "compact_pointers"});
  for (int l = kMinBenchLevels; l <= max_bench_levels(); ++l)
    for (int o : {0, 1})
      for (int c : {1, 0}) b->Args({l, o, c});
}

const bool registered = [] {
  struct E {
    const char* name;
    Enc enc;
  };
  for (const E& e : {E{"BM_EncodeSvo", Enc::kSvo}, E{"BM_EncodeSvdag", Enc::kSvdag},
                     E{"BM_EncodeEsvdag", Enc::kEsvdag}, E{"BM_EncodeUssvdag", Enc::kUssvdag},
                     E{"BM_EncodeSsvdag", Enc::kSsvdag}})
    for (const char* s : kScenes) {
      const std::string n = std::string(e.name) + "/" + s;
      benchmark::RegisterBenchmark(n.c_str(), BM_Encode, s, e.enc)
          ->Apply(has_options(e.enc) ? OptionArgs : PlainArgs)
          ->MinTime(min_time(0.15))
          ->Unit(benchmark::kMicrosecond);
    }
  return true;
}();

}  // namespace
}  // namespace ssv::bench
