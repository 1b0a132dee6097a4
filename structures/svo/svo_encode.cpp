#include <bit>
#include <cstring>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode.h"
#include "structures/svo/svo_stream.h"

namespace ssv {

Structure encode_svo(const SvoStream& svo, const SvoCounts& counts, const EncodeInput& in) {
  const ByteLevels& levels = svo.levels();
  const uint64_t L = uint64_t(levels.count());
  const uint64_t total = levels.total();
  std::vector<uint32_t> head(size_t(1 + L));
  head[0] = uint32_t(L);
  for (uint64_t l = 0; l < L; ++l) head[1 + l] = svo_count_word(levels.size(int(l)));
  StructureInfo info;
  info.format = Format::kSvo;
  info.levels = int(L);
  info.grid = in.grid;
  info.voxels = in.voxels;
  info.nodes_per_level = counts.nodes_per_level;
  info.data_bytes = total;
  if (!levels.resident()) {
    // Spilled: the structure reads the spill files, and they go with its last copy.
    Structure s = StructureFactory::make_streamed(std::move(info), std::move(head), svo.shared());
    validate_structure(s);
    return s;
  }
  std::vector<uint32_t> words(size_t(1 + L + (total + 3) / 4), 0);
  std::copy(head.begin(), head.end(), words.begin());
  // Bytes are packed little-endian into the words, as svo_layout.h reads them.
  static_assert(std::endian::native == std::endian::little);
  auto* bytes = reinterpret_cast<uint8_t*>(words.data() + 1 + L);
  for (const auto& level : levels.levels)
    for (const ByteRun& r : level) {
      std::memcpy(bytes, r.data, size_t(r.size));
      bytes += r.size;
    }
  Structure s = StructureFactory::make(std::move(info), std::move(words));
  validate_structure(s);
  return s;
}

}  // namespace ssv
