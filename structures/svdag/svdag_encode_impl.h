#pragma once
// The SVDAG layout writer, shared by SVDAG (tags dropped) and USSVDAG (tags kept).
// The layout it writes is described once, in structures/svdag/svdag_layout.h.
#include <bit>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode.h"
#include "structures/svdag/svdag_layout.h"

namespace ssv::detail {

template <class DagT>
Structure encode_svdag_layout(const DagT& dag, const EncodeInput& in, Format format) {
  const int L = dag.levels();
  const int leaf_level = L - 2;
  // Word position of every node: levels 0 .. L-3 as 1 + k words, the leaves as 2.
  std::vector<std::vector<uint64_t>> pos(size_t(leaf_level + 1));
  uint64_t cur = SVDAG_ROOT_WORD;
  uint64_t nodes = 0;
  for (int l = 0; l <= leaf_level; ++l) {
    const DagLevel& lv = dag.level(l);
    auto& p = pos[size_t(l)];
    p.resize(lv.size());
    for (uint32_t id = 0; id < lv.size(); ++id) {
      p[id] = cur;
      cur += l == leaf_level ? 2 : 1 + uint64_t(std::popcount(lv.mask(id)));
    }
    nodes += lv.size();
  }
  if (cur > 0xFFFFFFFFull)
    throw LimitError(std::string(format_name(format)) + ": " + std::to_string(cur) +
                     " words exceed the 32-bit pointer range");
  std::vector<uint32_t> words(cur, 0);
  words[0] = uint32_t(nodes);
  words[1] = format == Format::kUssvdag ? dag.root().tag : 0u;
  for (int l = 0; l < leaf_level; ++l) {
    const DagLevel& lv = dag.level(l);
    const auto& below = pos[size_t(l + 1)];
    for (uint32_t id = 0; id < lv.size(); ++id) {
      uint64_t w = pos[size_t(l)][id];
      words[w] = format == Format::kUssvdag ? lv.header(id) : lv.mask(id);
      for (uint32_t c : lv.children(id)) words[++w] = uint32_t(below[c]);
    }
  }
  for (uint32_t id = 0; id < dag.level(leaf_level).size(); ++id) {
    const uint64_t b = dag.brick_bits(id);
    const uint64_t w = pos[size_t(leaf_level)][id];
    words[w] = uint32_t(b);
    words[w + 1] = uint32_t(b >> 32);
  }
  StructureInfo info;
  info.format = format;
  info.levels = L;
  info.grid = in.grid;
  info.voxels = in.voxels;
  info.matching = format == Format::kUssvdag ? dag.matching() : Matching::kIdentity;
  info.nodes_per_level = dag.nodes_per_level();
  info.data_bytes = (cur - SVDAG_ROOT_WORD) * 4;
  Structure s = StructureFactory::make(std::move(info), std::move(words));
  validate_structure(s);
  return s;
}

}  // namespace ssv::detail
