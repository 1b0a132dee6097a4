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
Structure encode_svdag_layout(const DagT& dag, const EncodeInput& in, Format format, LeafSize leaf) {
  const int L = dag.levels();
  const bool leaf2 = leaf == LeafSize::k2;
  const int leaf_level = leaf2 ? L - 1 : L - 2;
  const unsigned leaf_words = leaf2 ? 1 : 2;
  // Word position of every node: inner levels as 1 + k words, the leaves as 1 (a 2^3
  // grid) or 2 (a 4^3 brick). 32-bit, as the pointers are: at 256K^3 these arrays sit
  // beside the graph and the output, so they are the encoder's only other large part.
  std::vector<std::vector<uint32_t>> pos(size_t(leaf_level + 1));
  uint64_t cur = SVDAG_ROOT_WORD;
  uint64_t nodes = 0;
  for (int l = 0; l <= leaf_level; ++l) {
    const DagLevel& lv = dag.level(l);
    auto& p = pos[size_t(l)];
    p.resize(lv.size());
    for (uint32_t id = 0; id < lv.size(); ++id) {
      p[id] = uint32_t(cur);  // checked below: cur < 2^32 throughout, or a LimitError
      cur += l == leaf_level ? leaf_words : 1 + uint64_t(std::popcount(lv.mask(id)));
    }
    nodes += lv.size();
  }
  if (cur > 0xFFFFFFFFull)
    throw LimitError(std::string(format_name(format)) + ": " + std::to_string(cur) +
                     " words exceed the 32-bit pointer range");
  std::vector<uint32_t> words(cur, 0);
  words[0] = uint32_t(nodes);
  words[1] = svdag_pack_flags(format == Format::kUssvdag ? dag.root().tag : 0u, leaf2);
  for (int l = 0; l < leaf_level; ++l) {
    const DagLevel& lv = dag.level(l);
    const auto& below = pos[size_t(l + 1)];
    for (uint32_t id = 0; id < lv.size(); ++id) {
      uint64_t w = pos[size_t(l)][id];
      uint32_t header = lv.mask(id);
      if (format == Format::kUssvdag)
        for (unsigned s = 0; s < 8; ++s)
          if (header >> s & 1u) header |= svdag_pack_tag(s, lv.tag(id, s));
      words[w] = header;
      for (uint32_t c : lv.children(id)) words[++w] = below[c];
    }
  }
  for (uint32_t id = 0; id < dag.level(leaf_level).size(); ++id) {
    const uint64_t w = pos[size_t(leaf_level)][id];
    if (leaf2) {
      words[w] = dag.level(leaf_level).mask(id);
    } else {
      const uint64_t b = dag.brick_bits(id);
      words[w] = uint32_t(b);
      words[w + 1] = uint32_t(b >> 32);
    }
  }
  return finish_encode({.format = format,
                        .levels = L,
                        .matching = format == Format::kUssvdag ? dag.matching() : Matching::kIdentity,
                        .leaf = leaf,
                        .data_bytes = (cur - SVDAG_ROOT_WORD) * 4},
                       in, dag.nodes_per_level(), std::move(words), validate_structure);
}

}  // namespace ssv::detail
