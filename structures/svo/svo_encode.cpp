#include <bit>
#include <cstring>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode.h"

namespace ssv {

Structure encode_svo(const SvoStream& svo, const SvoCounts& counts, const EncodeInput& in) {
  const auto& levels = svo.levels();
  const uint64_t L = levels.size();
  uint64_t total = 0;
  for (const auto& l : levels) total += l.size();
  const uint64_t word_count = 1 + L + (total + 3) / 4;
  if (word_count > 0xFFFFFFFFull) throw LimitError("svo: more than 2^32 words");
  std::vector<uint32_t> words(word_count, 0);
  words[0] = uint32_t(L);
  // Bytes are packed little-endian into the words, as svo_layout.h reads them.
  static_assert(std::endian::native == std::endian::little);
  auto* bytes = reinterpret_cast<uint8_t*>(words.data() + 1 + L);
  for (uint64_t l = 0; l < L; ++l) {
    if (levels[l].size() > 0xFFFFFFFFull) throw LimitError("svo: a level has more than 2^32 nodes");
    words[1 + l] = uint32_t(levels[l].size());
    std::memcpy(bytes, levels[l].data(), levels[l].size());
    bytes += levels[l].size();
  }
  StructureInfo info;
  info.format = Format::kSvo;
  info.levels = int(L);
  info.grid = in.grid;
  info.voxels = in.voxels;
  info.nodes_per_level = counts.nodes_per_level;
  info.data_bytes = total;
  Structure s = StructureFactory::make(std::move(info), std::move(words));
  validate_structure(s);
  return s;
}

}  // namespace ssv
