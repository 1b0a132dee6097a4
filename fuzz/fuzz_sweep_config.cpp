// The sweep config parser (experiments/sweep_config.cpp) on a config file, as `ssvdag
// sweep` reads it; a config that parses gets its run ids computed.
#include <cstdint>

#include "experiments/sweep.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = ssv::fuzz::temp_file("fuzz.json", data, size);
  ssv::fuzz::expect_clear_outcome([&] {
    const ssv::SweepConfig cfg = ssv::load_sweep_config(path);
    for (size_t i = 0; i < cfg.runs.size() && i < 64; ++i) (void)cfg.runs[i].run_id();
  });
  return 0;
}
