// The structure file loader, every format. FUZZ_FIX_CHECKSUM: before loading, the word
// count W is set from the input's size and the FNV-1a checksum recomputed, so mutations
// get past both and exercise the validation behind them (validate_structure: levels,
// pointers, node extents, counts). A structure that loads is traced with a few rays where
// traversable, and decoded up to 2^8 a side (deeper grids can hold more voxels than a run
// can visit): validation promises that neither reads outside the buffer.
#include <cstdint>
#include <cstring>
#include <vector>

#include "builders/voxelize/voxelize.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "structures/decode.h"
#include "structures/structure_file.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
#ifdef FUZZ_FIX_CHECKSUM
  // Layout: structures/structure_file.h (80-byte header, 8 bytes per level, words, sum).
  if (bytes.size() >= 88) {
    uint32_t levels;
    std::memcpy(&levels, bytes.data() + 16, 4);
    const uint64_t fixed = 80 + 8ull * levels + 8;
    if (levels <= 64 && bytes.size() >= fixed && (bytes.size() - fixed) % 4 == 0) {
      const uint64_t words = (bytes.size() - fixed) / 4;
      std::memcpy(bytes.data() + 72, &words, 8);
    }
    const uint64_t sum = ssv::fnv1a64(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  }
#endif
  const auto path = ssv::fuzz::temp_file("fuzz.ssv", bytes.data(), bytes.size());
  // An SVO is loaded a second time streamed (read level by level from the file), the path
  // files over 256 MiB take.
  if (bytes.size() >= 16 && bytes[12] == uint8_t(ssv::Format::kSvo))
    ssv::fuzz::expect_clear_outcome([&] {
      const ssv::Structure s = ssv::load_structure(path, ssv::LoadOptions{0});
      if (s.info().levels <= 8) ssv::decode_bricks(s, [](std::span<const ssv::Brick>) {});
    });
  ssv::fuzz::expect_clear_outcome([&] {
    const ssv::Structure s = ssv::load_structure(path);
    if (ssv::format_is_traversable(s.info().format)) {
      // Rays are bounded by the traversal's iteration limit at any depth.
      const ssv::GridSpec& g = s.info().grid;
      for (int k = 0; k < 4; ++k) {
        const double o[3] = {g.origin[0] - g.size, g.origin[1] + g.size * (0.3 + 0.1 * k), g.origin[2] + g.size * 0.45};
        const double d[3] = {1.0, 0.05 * k, k == 3 ? 0.0 : 0.01};
        ssv::trace_ray(s, ssv::make_grid_ray(g, o, d, 1e30));
      }
    }
    if (s.info().levels <= 8) ssv::decode_bricks(s, [](std::span<const ssv::Brick>) {});
  });
  return 0;
}
