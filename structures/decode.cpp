#include "structures/decode.h"

#include <bit>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/brick_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

[[noreturn]] void bad(const Structure& s, const std::string& what) {
  throw FormatError(std::string(format_name(s.info().format)) + " structure: " + what);
}

// The flags word (root tag, leaf size) of both DAG layouts; the leaf size must be the
// one the file header records.
void check_flags(const Structure& s, uint32_t flags, bool tagged, uint32_t leaf2_flag) {
  if ((flags & 7u) > (tagged ? 7u : 0u)) bad(s, "bad root tag");
  if (flags & ~(7u | leaf2_flag)) bad(s, "unknown flag bits in word 1");
  if (bool(flags & leaf2_flag) != (s.info().leaf == LeafSize::k2)) bad(s, "leaf size differs from the file header");
}

// A 2^3 leaf word or half-word: a non-empty voxel mask, nothing above bit 7.
void check_grid_leaf(const Structure& s, uint32_t v, const char* unit, uint64_t at) {
  if (v == 0 || v > 0xFFu) bad(s, "bad 2^3 leaf at " + std::string(unit) + " " + std::to_string(at));
}

// Walks every reachable node once; checks extents and pointers before any read past them.
}  // namespace

void validate_svdag_layout(const Structure& s, bool tagged) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const bool leaf2 = info.leaf == LeafSize::k2;
  const int leaf = leaf2 ? info.levels - 1 : info.levels - 2;
  const uint64_t wc = w.size();
  if (wc < SVDAG_ROOT_WORD + 2) bad(s, "buffer too small");
  check_flags(s, w[1], tagged, SVDAG_FLAG_LEAF2);
  std::vector<uint8_t> seen(wc, 0);  // level + 1 at which a node was validated
  std::vector<uint64_t> count(size_t(leaf + 1), 0);
  std::vector<std::pair<uint64_t, int>> todo{{SVDAG_ROOT_WORD, 0}};
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    if (node < SVDAG_ROOT_WORD || node >= wc) bad(s, "pointer " + std::to_string(node) + " outside the buffer");
    if (seen[node]) {
      if (seen[node] != l + 1) bad(s, "node at word " + std::to_string(node) + " reached at two levels");
      continue;
    }
    seen[node] = uint8_t(l + 1);
    ++count[size_t(l)];
    if (l == leaf && leaf2) {
      check_grid_leaf(s, w[node], "word", node);
      continue;
    }
    if (l == leaf) {
      if (node + 2 > wc) bad(s, "leaf at word " + std::to_string(node) + " runs past the buffer");
      if (w[node] == 0 && w[node + 1] == 0) bad(s, "empty leaf at word " + std::to_string(node));
      continue;
    }
    const uint32_t h = w[node];
    const unsigned mask = h & 0xFFu;
    if (!mask) bad(s, "empty node at word " + std::to_string(node));
    if (!tagged && (h >> 8)) bad(s, "non-zero header padding at word " + std::to_string(node));
    const uint64_t k = unsigned(std::popcount(mask));
    if (node + 1 + k > wc) bad(s, "node at word " + std::to_string(node) + " runs past the buffer");
    for (uint64_t i = 1; i <= k; ++i) todo.push_back({w[node + i], l + 1});
  }
  for (int l = 0; l <= leaf; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad(s, "level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
                 std::to_string(info.nodes_per_level[size_t(l)]));
}

void validate_compact_layout(const Structure& s, bool tagged) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const bool leaf2 = info.leaf == LeafSize::k2;
  const int n = leaf2 ? info.levels : info.levels - 1, leaf = n - 1;
  const ssv_buf_t b{w.data()};
  if (w.size() < 2 + uint64_t(n) || w[0] != uint32_t(n)) bad(s, "level index does not match the header");
  check_flags(s, w[1], tagged, SSVDAG_FLAG_LEAF2);
  const uint64_t halves = 2 * uint64_t(w.size());
  std::vector<uint64_t> start(size_t(n) + 1);
  for (int l = 0; l < n; ++l) start[size_t(l)] = w[2 + size_t(l)];
  start[size_t(n)] = halves;
  const uint64_t first = 2 * (2 + uint64_t(n));
  if (start[0] != (leaf == 0 && !leaf2 ? (first + 3) & ~uint64_t(3) : first)) bad(s, "level 0 does not follow the index");
  for (int l = 0; l < n; ++l)
    if (start[size_t(l)] > start[size_t(l) + 1]) bad(s, "level starts out of order or outside the buffer");
  if (!leaf2 && start[size_t(leaf)] % 4) bad(s, "leaf level not 8-byte aligned");
  std::vector<uint8_t> seen(halves, 0);
  std::vector<uint64_t> count(size_t(n), 0);
  std::vector<std::pair<uint64_t, int>> todo{{start[0], 0}};
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    const uint64_t lo = start[size_t(l)], hi = start[size_t(l) + 1];
    if (node < lo || node >= hi) bad(s, "pointer to half-word " + std::to_string(node) + " outside level " + std::to_string(l));
    if (seen[node]) continue;
    seen[node] = 1;
    ++count[size_t(l)];
    if (l == leaf && leaf2) {
      check_grid_leaf(s, ssv_read16(b, ssv_uint(node)), "half-word", node);
      continue;
    }
    if (l == leaf) {
      if ((node - lo) % 4 || node + 4 > hi) bad(s, "misplaced leaf at half-word " + std::to_string(node));
      if (w[node / 2] == 0 && w[node / 2 + 1] == 0) bad(s, "empty leaf at half-word " + std::to_string(node));
      continue;
    }
    const ssv_uint h = ssv_read16(b, ssv_uint(node));
    if (!h) bad(s, "empty node at half-word " + std::to_string(node));
    if (node + ssvdag_node_halves(h) > hi) bad(s, "node at half-word " + std::to_string(node) + " runs past its level");
    const ssv_uint mask = ssvdag_child_mask(b, ssv_uint(l), ssv_uint(node));
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      if (!(mask >> slot & 1u)) continue;
      ssv_uint tag = 0;
      // The pointer lies inside the checked node extent; the level start it adds is
      // from the checked index, so the target is computed without reading further.
      const uint64_t child = ssvdag_child(b, ssv_uint(l), ssv_uint(node), slot, tag);
      if (!tagged && tag) bad(s, "non-zero tag at half-word " + std::to_string(node));
      todo.push_back({child, l + 1});
    }
  }
  for (int l = 0; l < n; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad(s, "level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
                 std::to_string(info.nodes_per_level[size_t(l)]));
}

void validate_structure(const Structure& s) {
  const StructureInfo& info = s.info();
  if (info.levels < kMinLevels || info.levels > kMaxLevels) bad(s, "levels out of range");
  if (info.nodes_per_level.size() != size_t(info.levels)) bad(s, "node counts per level missing");
  const FormatEntry* e = find_format_id(uint32_t(info.format));
  if (!e) bad(s, "unknown format");
  e->validate(s);
}

void decode_bricks(const Structure& s, const BrickSink& sink) {
  // One walk for every consumer: the pull cursor, drained in batches.
  const auto cursor = open_brick_cursor(s);
  std::vector<Brick> batch(4096);
  while (const size_t n = cursor->next(batch)) sink(std::span<const Brick>(batch.data(), n));
}

}  // namespace ssv
