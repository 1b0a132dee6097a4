#include "structures/cube48/cube48_encode.h"

#include <algorithm>
#include <bit>
#include <numeric>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48/cube48_layout.h"

namespace ssv::cube48 {
namespace {

[[noreturn]] void bad(const std::string& what) { throw FormatError("cube48 structure: " + what); }

// The 4^3 brick of node `id` of level L-2: byte s is its child at slot s, that 2^3 grid
// seen through the pointer's transform.
uint64_t brick_of(const Dag& dag, uint32_t id) {
  const int L = int(dag.levels.size());
  const Level& lv = dag.levels[size_t(L) - 2];
  const Level& grids = dag.levels[size_t(L) - 1];
  uint64_t bits = 0;
  uint32_t k = lv.first[id];
  for (unsigned s = 0; s < 8; ++s) {
    if (!(lv.mask[id] >> s & 1u)) continue;
    bits |= uint64_t(apply8(lv.tag[k], grids.mask[lv.child[k]])) << (8 * s);
    ++k;
  }
  return bits;
}

// Most referenced first, ties by id, as the compact layout's `refs` ordering.
std::vector<uint32_t> by_references(const std::vector<uint64_t>& refs) {
  std::vector<uint32_t> order(refs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return refs[a] != refs[b] ? refs[a] > refs[b] : a < b; });
  return order;
}

}  // namespace

uint64_t transform_brick(unsigned t, uint64_t bits) {
  uint64_t out = 0;
  for (unsigned i = 0; i < 64; ++i)
    if (bits >> i & 1u) out |= uint64_t(1) << (apply_slot(t, i >> 3) << 3 | apply_slot(t, i & 7u));
  return out;
}

Structure encode(const Dag& dag, const EncodeInput& in) { return encode(dag, in, CUBE48_LONG_OFFSET_LIMIT); }

Structure encode(const Dag& dag, const EncodeInput& in, uint64_t wide_above) {
  const int L = int(dag.levels.size());
  if (L < 2) throw UsageError("cube48: at least 2 levels");
  const int leaf = L - 2, n = L - 1;
  // References to each node from the level above (the root's from outside).
  std::vector<std::vector<uint64_t>> refs(static_cast<size_t>(n));
  for (int l = 0; l < n; ++l) refs[size_t(l)].assign(dag.levels[size_t(l)].size(), 0);
  refs[0][dag.root] = 1;
  for (int l = 0; l < leaf; ++l)
    for (uint32_t c : dag.levels[size_t(l)].child) ++refs[size_t(l) + 1][c];
  // offset[l][id]: position of node id in level l, in level-words; bottom up, since a
  // node's size depends on its children's offsets (short or long pointers).
  std::vector<std::vector<uint64_t>> offset(static_cast<size_t>(n));
  std::vector<std::vector<uint32_t>> order(static_cast<size_t>(n));
  std::vector<uint64_t> level_words(size_t(n), 0);
  order[size_t(leaf)] = by_references(refs[size_t(leaf)]);
  offset[size_t(leaf)].resize(refs[size_t(leaf)].size());
  for (uint64_t k = 0; k < order[size_t(leaf)].size(); ++k) offset[size_t(leaf)][order[size_t(leaf)][k]] = k;
  level_words[size_t(leaf)] = order[size_t(leaf)].size();
  // A level past the two-half-word pointers' range is wide: pointers into it that are
  // long take three half-words (known bottom up, before its parents are laid out).
  std::vector<uint8_t> wide(size_t(n), 0);
  auto pointer_halves = [&](int child_level, uint64_t child_offset) -> uint64_t {
    return child_offset < CUBE48_SHORT_OFFSET_LIMIT ? 1 : wide[size_t(child_level)] ? 3 : 2;
  };
  for (int l = leaf - 1; l >= 0; --l) {
    const Level& lv = dag.levels[size_t(l)];
    const auto& below = offset[size_t(l) + 1];
    wide[size_t(l) + 1] = level_words[size_t(l) + 1] > wide_above;
    std::vector<uint64_t> size(lv.size(), 1);
    for (uint32_t id = 0; id < lv.size(); ++id) {
      const unsigned k = unsigned(std::popcount(unsigned(lv.mask[id])));
      for (unsigned i = 0; i < k; ++i) size[id] += pointer_halves(l + 1, below[lv.child[lv.first[id] + i]]);
    }
    order[size_t(l)] = by_references(refs[size_t(l)]);
    offset[size_t(l)].resize(lv.size());
    uint64_t k = 0;
    for (uint32_t id : order[size_t(l)]) {
      offset[size_t(l)][id] = k;
      k += size[id];
    }
    level_words[size_t(l)] = k;
  }
  if (n > 24) throw LimitError("cube48: over 24 stored levels");
  std::vector<uint64_t> start(static_cast<size_t>(n));
  uint64_t h = 2 * (2 + uint64_t(n));
  for (int l = 0; l < n; ++l) {
    if (l == leaf) h = (h + 3) & ~uint64_t(3);
    start[size_t(l)] = h;
    h += level_words[size_t(l)] * (l == leaf ? 4 : 1);
  }
  if (h > 0xFFFFFFFFull) throw LimitError("cube48: " + std::to_string(h) + " half-words exceed the 32-bit index range");
  std::vector<uint32_t> words((h + 1) / 2, 0);
  auto put16 = [&](uint64_t i, uint32_t v) { words[i >> 1] |= (v & 0xFFFFu) << ((i & 1) * 16); };
  words[0] = uint32_t(n);
  words[1] = dag.root_tag;
  for (int l = 1; l < n; ++l)
    if (wide[size_t(l)]) words[1] |= cube48_pack_wide(uint32_t(l));
  for (int l = 0; l < n; ++l) words[2 + size_t(l)] = uint32_t(start[size_t(l)]);
  uint64_t inner_halves = 0;
  for (int l = 0; l < leaf; ++l) {
    const Level& lv = dag.levels[size_t(l)];
    const auto& below = offset[size_t(l) + 1];
    for (uint32_t id = 0; id < lv.size(); ++id) {
      uint64_t p = start[size_t(l)] + offset[size_t(l)][id];
      const uint64_t node = p++;
      uint32_t header = 0;
      uint32_t k = lv.first[id];
      for (unsigned s = 0; s < 8; ++s) {
        if (!(lv.mask[id] >> s & 1u)) continue;
        const uint64_t off = below[lv.child[k]];
        const uint32_t t = lv.tag[k++];
        const uint64_t halves = pointer_halves(l + 1, off);
        if (halves == 1) {
          header |= cube48_pack_code_short(s);
          put16(p++, cube48_pack_short(t, uint32_t(off)));
        } else if (halves == 3) {
          header |= cube48_pack_code_long(s, 0);
          put16(p++, cube48_pack_wide_head(t));
          put16(p++, uint32_t(off) >> 16);
          put16(p++, uint32_t(off));
        } else {
          header |= cube48_pack_code_long(s, uint32_t(off));
          const uint32_t v = cube48_pack_long(t, uint32_t(off));
          put16(p++, v >> 16);
          put16(p++, v);
        }
      }
      put16(node, header);
      inner_halves += p - node;
    }
  }
  const uint64_t bricks = dag.levels[size_t(leaf)].size();
  for (uint32_t id = 0; id < bricks; ++id) {
    const uint64_t b = brick_of(dag, id);
    const uint64_t w = (start[size_t(leaf)] + 4 * offset[size_t(leaf)][id]) / 2;
    words[w] = uint32_t(b);
    words[w + 1] = uint32_t(b >> 32);
  }
  // It reads no leaf-size option (always 4^3 bricks): the info keeps the value every
  // such structure records (the file stores no leaf flag for it).
  return finish_encode({.format = kFormat, .levels = L, .leaf = LeafSize::k4, .data_bytes = 2 * inner_halves + 8 * bricks},
                       in, dag.nodes_per_level(), std::move(words), validate);
}

void validate(const Structure& s) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const int n = info.levels - 1, leaf = n - 1;
  const ssv_buf_t b{w.data()};
  if (w.size() < 2 + uint64_t(n) || w[0] != uint32_t(n)) bad("level index does not match the header");
  if ((w[1] & 63u) >= kCount || (w[1] & 0xC0u) != 0 || (w[1] >> 8 & 1u) != 0 || (n < 24 && (w[1] >> (8 + n)) != 0))
    bad("bad root transform or level flags");
  const uint64_t halves = 2 * uint64_t(w.size());
  std::vector<uint64_t> start(size_t(n) + 1);
  for (int l = 0; l < n; ++l) start[size_t(l)] = w[2 + size_t(l)];
  start[size_t(n)] = halves;
  const uint64_t first = 2 * (2 + uint64_t(n));
  if (start[0] != (leaf == 0 ? (first + 3) & ~uint64_t(3) : first)) bad("level 0 does not follow the index");
  for (int l = 0; l < n; ++l)
    if (start[size_t(l)] > start[size_t(l) + 1]) bad("level starts out of order or outside the buffer");
  if (start[size_t(leaf)] % 4) bad("brick level not 8-byte aligned");
  std::vector<uint8_t> seen(halves, 0);
  std::vector<uint64_t> count(size_t(n), 0);
  std::vector<std::pair<uint64_t, int>> todo{{start[0], 0}};
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    const uint64_t lo = start[size_t(l)], hi = start[size_t(l) + 1];
    if (node < lo || node >= hi) bad("pointer to half-word " + std::to_string(node) + " outside level " + std::to_string(l));
    if (seen[node]) continue;
    seen[node] = 1;
    ++count[size_t(l)];
    if (l == leaf) {
      if ((node - lo) % 4 || node + 4 > hi) bad("misplaced brick at half-word " + std::to_string(node));
      if (w[node / 2] == 0 && w[node / 2 + 1] == 0) bad("empty brick at half-word " + std::to_string(node));
      continue;
    }
    const ssv_uint h = ssv_read16(b, ssv_uint(node));
    if (!h) bad("empty node at half-word " + std::to_string(node));
    const ssv_uint wide = cube48_wide(b, ssv_uint(l) + 1u);
    if (node + cube48_node_halves(h, wide) > hi) bad("node at half-word " + std::to_string(node) + " runs past its level");
    if (wide && (h & (h >> 1) & 0x5555u)) bad("long pointer code 11 into a wide level at half-word " + std::to_string(node));
    const ssv_uint mask = cube48_child_mask(b, ssv_uint(l), ssv_uint(node));
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      if (!(mask >> slot & 1u)) continue;
      ssv_uint tag = 0;
      // The pointer lies inside the checked node extent; the level start it adds is from
      // the checked index, so the target is computed without reading further.
      const uint64_t child = cube48_child(b, ssv_uint(l), ssv_uint(node), slot, tag);
      if (tag >= kCount) bad("bad transform at half-word " + std::to_string(node));
      todo.push_back({child, l + 1});
    }
  }
  for (int l = 0; l < n; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad("level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
          std::to_string(info.nodes_per_level[size_t(l)]));
}

}  // namespace ssv::cube48
