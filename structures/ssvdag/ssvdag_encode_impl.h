#pragma once
// The compact layout writer, shared by SSVDAG and ESVDAG (all tags 0). The layout is
// described once, in structures/ssvdag/ssvdag_layout.h.
#include <algorithm>
#include <bit>
#include <numeric>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode.h"
#include "structures/ssvdag/ssvdag_layout.h"

namespace ssv::detail {

// Order of one level's nodes: most referenced (or most references per level-word) first,
// ties by id so the result is deterministic.
inline std::vector<uint32_t> frequency_order(const DagLevel& lv, const std::vector<uint32_t>& size, Ordering o) {
  std::vector<uint32_t> order(lv.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const uint64_t ra = lv.refs[a], rb = lv.refs[b];
    if (o == Ordering::kRefsPerWord) {
      const unsigned __int128 x = (unsigned __int128)ra * size[b], y = (unsigned __int128)rb * size[a];
      if (x != y) return x > y;
    } else if (ra != rb) {
      return ra > rb;
    }
    return a < b;
  });
  return order;
}

// The layout's field ranges. The encoders use the real ones; tests inject small ones to
// reach the over-range LimitError and the long-pointer arithmetic with tiny structures.
struct CompactLimits {
  uint64_t short_offsets = SSVDAG_SHORT_OFFSET_LIMIT;  // offsets a 16-bit pointer reaches
  uint64_t level_words = SSVDAG_LONG_OFFSET_LIMIT;     // level-words a level may hold
};

template <class DagT>
Structure encode_compact_layout(const DagT& dag, const EncodeInput& in, const EncodeOptions& opt, Format format,
                                const CompactLimits& limits = {}) {
  const bool tags = format == Format::kSsvdag;
  const char* fname = format_name(format);
  const int L = dag.levels();
  const bool leaf2 = opt.leaf_for(format) == LeafSize::k2;
  // Stored levels 0 .. leaf: the 4^3 bricks at L-2, or the 2^3 grids at L-1.
  const int leaf = leaf2 ? L - 1 : L - 2;
  const int n = leaf + 1;
  const uint64_t leaf_halves = leaf2 ? 1 : 4;
  // offset[l][id]: position of node id in level l, in level-words. 32-bit, as a level
  // holds at most 2^30 level-words (checked as each level is laid out, before its offsets are used); the order is
  // dropped once it has given the offsets. At 256K^3 these arrays sit beside the graph
  // and the output.
  std::vector<std::vector<uint32_t>> offset(static_cast<size_t>(n));
  std::vector<uint64_t> level_words(static_cast<size_t>(n), 0);
  auto check_level = [&](int l, uint64_t k) {
    if (k > limits.level_words)
      throw LimitError(std::string(fname) + ": level " + std::to_string(l) + " has " + std::to_string(k) +
                       " level-words, over the pointer range (" + std::to_string(limits.level_words) +
                       " level-words: 2^30 in the layout)");
  };
  auto lay_out = [&](int l, const std::vector<uint32_t>& size) {
    const std::vector<uint32_t> order = frequency_order(dag.level(l), size, opt.ordering);
    auto& off = offset[size_t(l)];
    off.resize(order.size());
    uint64_t k = 0;
    for (uint32_t id : order) {
      off[id] = uint32_t(k);  // exact unless the check below throws
      k += size[id];
    }
    check_level(l, k);
    level_words[size_t(l)] = k;
  };
  lay_out(leaf, std::vector<uint32_t>(dag.level(leaf).size(), 1));
  auto pointer_halves = [&](uint64_t child_offset) -> uint64_t {
    return opt.compact_pointers && child_offset < limits.short_offsets ? 1 : 2;
  };
  for (int l = leaf - 1; l >= 0; --l) {
    const DagLevel& lv = dag.level(l);
    const auto& below = offset[size_t(l + 1)];
    std::vector<uint32_t> size(lv.size(), 1);
    for (uint32_t id = 0; id < lv.size(); ++id)
      for (uint32_t c : lv.children(id)) size[id] += uint32_t(pointer_halves(below[c]));
    lay_out(l, size);
  }
  // Half-word starts of each level; a 4^3 leaf level on an 8-byte boundary.
  std::vector<uint64_t> start(static_cast<size_t>(n));
  uint64_t h = 2 * (2 + uint64_t(n));
  for (int l = 0; l < n; ++l) {
    if (l == leaf && !leaf2) h = (h + 3) & ~uint64_t(3);
    start[size_t(l)] = h;
    h += level_words[size_t(l)] * (l == leaf ? leaf_halves : 1);
  }
  if (h > 0xFFFFFFFFull)
    throw LimitError(std::string(fname) + ": " + std::to_string(h) + " half-words exceed the 32-bit index range");
  std::vector<uint32_t> words((h + 1) / 2, 0);
  auto put16 = [&](uint64_t i, uint32_t v) { words[i >> 1] |= (v & 0xFFFFu) << ((i & 1) * 16); };
  words[0] = uint32_t(n);
  words[1] = ssvdag_pack_flags(tags ? dag.root().tag : 0u, leaf2);
  for (int l = 0; l < n; ++l) words[2 + size_t(l)] = uint32_t(start[size_t(l)]);
  uint64_t inner_halves = 0;
  for (int l = 0; l < leaf; ++l) {
    const DagLevel& lv = dag.level(l);
    const auto& below = offset[size_t(l + 1)];
    for (uint32_t id = 0; id < lv.size(); ++id) {
      uint64_t p = start[size_t(l)] + offset[size_t(l)][id];
      const uint64_t node = p++;
      uint32_t header = 0;
      auto kids = lv.children(id);
      size_t k = 0;
      for (unsigned s = 0; s < 8; ++s) {
        if (!(lv.mask(id) >> s & 1u)) continue;
        const uint64_t off = below[kids[k++]];
        const uint32_t tag = tags ? lv.tag(id, s) : 0u;
        if (pointer_halves(off) == 1) {
          header |= ssvdag_pack_code_short(s);
          put16(p++, ssvdag_pack_short(tag, uint32_t(off)));
        } else {
          header |= ssvdag_pack_code_long(s, uint32_t(off));
          const uint32_t v = ssvdag_pack_long(tag, uint32_t(off));
          put16(p++, v >> 16);
          put16(p++, v);
        }
      }
      put16(node, header);
      inner_halves += p - node;
    }
  }
  const DagLevel& lv = dag.level(leaf);
  for (uint32_t id = 0; id < lv.size(); ++id) {
    if (leaf2) {
      put16(start[size_t(leaf)] + offset[size_t(leaf)][id], lv.mask(id));
      continue;
    }
    const uint64_t b = dag.brick_bits(id);
    const uint64_t w = (start[size_t(leaf)] + 4 * offset[size_t(leaf)][id]) / 2;
    words[w] = uint32_t(b);
    words[w + 1] = uint32_t(b >> 32);
  }
  return finish_encode({.format = format,
                        .levels = L,
                        .matching = tags ? dag.matching() : Matching::kIdentity,
                        .ordering = opt.ordering,
                        .compact_pointers = opt.compact_pointers,
                        .leaf = opt.leaf_for(format),
                        .data_bytes = 2 * inner_halves + 2 * leaf_halves * uint64_t(lv.size())},
                       in, dag.nodes_per_level(), std::move(words), validate_structure);
}

}  // namespace ssv::detail
