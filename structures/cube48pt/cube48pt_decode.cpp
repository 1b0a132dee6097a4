// Validation of cube48pt (cube48pt_layout.h).
#include <bit>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"

namespace ssv::cube48pt {
namespace {

[[noreturn]] void bad(const std::string& what) { throw FormatError("cube48pt structure: " + what); }

}  // namespace

void validate(const Structure& s) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const int n = info.levels - 1, leaf = n - 1;
  const ssv_buf_t b{w.data()};
  if (n < 1 || w.size() < 3 + 4 * uint64_t(n) || w[0] != uint32_t(n)) bad("level index does not match the header");
  const bool rel = (w[1] & CUBE48PT_FLAG_RELATIVE) != 0;
  const bool aliases = (w[1] & CUBE48PT_FLAG_ALIASES) != 0;
  if ((w[1] & ~(CUBE48PT_FLAG_RELATIVE | CUBE48PT_FLAG_ALIASES)) >= cube48::kCount) bad("bad root transform or flags");
  // Aliases (cube48tr) sit at level A = L-3, their number in the brick level's d2.
  const int A = leaf - 1;
  if (aliases && A < 0) bad("aliases without a level above the bricks");
  const uint64_t na = aliases ? cube48pt_widths(b, ssv_uint(leaf)) : 0;
  uint64_t alias0 = 0, alias_rec = 0;  // absolute position of level A's first alias; record bits
  // The last word is the zero word that two-word reads may touch.
  const uint64_t end = 32 * (uint64_t(w.size()) - 1);
  // Per level: absolute bit positions of its nodes (d0) and table (d1); the word its
  // positions count from (base); the position of its first node (first).
  std::vector<uint64_t> d0(static_cast<size_t>(n)), d1(static_cast<size_t>(n)), entry(static_cast<size_t>(n), 0);
  std::vector<ssv_uint> base(static_cast<size_t>(n)), first(static_cast<size_t>(n));
  uint64_t expect = 32 * (2 + 4 * uint64_t(n));
  for (int l = 0; l < n; ++l) {
    const ssv_uint lv = ssv_uint(l);
    base[size_t(l)] = cube48pt_base(b, lv);
    first[size_t(l)] = cube48pt_level_start(b, lv);
    d0[size_t(l)] = 32 * uint64_t(base[size_t(l)]) + first[size_t(l)];
    d1[size_t(l)] = 32 * uint64_t(base[size_t(l)]) + cube48pt_table_start(b, lv);
    const ssv_uint widths = cube48pt_widths(b, lv), entries = cube48pt_table_size(b, lv);
    if (l == leaf || rel) expect = (expect + 63) & ~uint64_t(63);
    if (d0[size_t(l)] != expect || d1[size_t(l)] < d0[size_t(l)])
      bad("level " + std::to_string(l) + " does not follow the one before");
    if (l == leaf) {
      if ((!aliases && widths != 0) || entries != 0) bad("brick level with a pointer code");
      if ((d1[size_t(l)] - d0[size_t(l)]) % 64 || d1[size_t(l)] != end) bad("brick level does not end the buffer");
      break;
    }
    const uint64_t w0 = widths & 31u, w1 = widths >> 5 & 31u, r = cube48pt_delta_bits(widths), o = cube48pt_offset_bits(widths);
    const bool runs = cube48pt_has_runs(widths);
    const uint64_t a = cube48pt_alias_bits(widths);
    if (aliases && l == A ? (widths >> 29 || a < 1 || a > 32) : widths >> 23 != 0) bad("bad alias width at level " + std::to_string(l));
    if (o < 1 || o > 32 || w0 > w1 || w1 >= 6 + o || (runs ? r > o : r > 31 || r < w1 || r >= 6 + o))
      bad("bad pointer widths at level " + std::to_string(l));
    if (entries > (uint64_t(1) << w0) + (uint64_t(1) << w1) + (runs ? 0 : uint64_t(1) << r))
      bad("table of level " + std::to_string(l) + " overflows its classes");
    entry[size_t(l)] = 6 + o;
    expect = d1[size_t(l)] + entries * entry[size_t(l)];
    if (aliases && l == A) {
      alias0 = expect;
      alias_rec = 20 + a;
      expect += na * alias_rec;
    }
    if (expect > end || (rel && expect - d0[size_t(l)] + 32 > 0xFFFFFFFFull))
      bad("table of level " + std::to_string(l) + " runs past the buffer");
  }
  if (w.back() != 0) bad("missing end word");
  const uint64_t bricks = (d1[size_t(leaf)] - d0[size_t(leaf)]) / 64;
  if (aliases && uint64_t(cube48pt_table_start(b, ssv_uint(leaf))) + 8 * na > 0xFFFFFFFFull) bad("aliases past 32-bit virtual brick ids");
  std::vector<bool> seen(size_t(end), false);
  std::vector<uint64_t> count(static_cast<size_t>(n), 0);
  // Nodes by (level, position in the level's frame); `seen` by absolute bit.
  std::vector<std::pair<ssv_uint, int>> todo{{first[0], 0}};
  uint64_t reached_aliases = 0;  // the encoder writes no alias that nothing points to
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    const ssv_uint bw = base[size_t(l)];
    const uint64_t abs = 32 * uint64_t(bw) + node;
    if (abs >= end) bad("pointer past the buffer at level " + std::to_string(l));
    if (seen[size_t(abs)]) continue;
    seen[size_t(abs)] = true;
    ++count[size_t(l)];
    const std::string at = " at bit " + std::to_string(abs);
    if (l == leaf) {
      if (w[size_t(abs / 32)] == 0 && w[size_t(abs / 32) + 1] == 0) bad("empty brick" + at);
      continue;
    }
    if (aliases && l == A && abs >= alias0) {
      if ((abs - alias0) % alias_rec || (abs - alias0) / alias_rec >= na) bad("pointer into an alias record" + at);
      const ssv_uint a = ssv_uint(alias_rec - 20);
      const ssv_uint target = cube48pt_bits(b, bw, node + 8u, a);
      const ssv_uint u = cube48pt_bits(b, bw, node + 8u + a, 12u);
      if (!cube48pt_child_mask(b, ssv_uint(l), node)) bad("empty alias" + at);
      if (32 * uint64_t(bw) + first[size_t(l)] + target >= d1[size_t(l)]) bad("alias of no node" + at);
      if ((u & 15u) == 15u || (u >> 4 & 15u) == 15u || (u >> 8) == 15u) bad("alias shift out of range" + at);
      todo.push_back({first[size_t(l)] + target, l});
      ++reached_aliases;
      continue;
    }
    const uint64_t hi = d1[size_t(l)];
    if (abs < d0[size_t(l)] || abs + 8 > hi) bad("node outside level " + std::to_string(l) + at);
    const ssv_uint mask = cube48pt_child_mask(b, ssv_uint(l), node);
    if (!mask) bad("empty node" + at);
    if (abs + 8 + 2 * uint64_t(std::popcount(mask)) > hi || abs + cube48pt_node_bits(b, ssv_uint(l), node) > hi)
      bad("node runs past its level" + at);
    const ssv_uint entries = cube48pt_table_size(b, ssv_uint(l));
    const ssv_uint codes = cube48pt_bits(b, bw, node + 8u, 2u * ssv_uint(std::popcount(mask)));
    unsigned j = 0;
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      if (!(mask >> slot & 1u)) continue;
      const ssv_uint c = codes >> (2 * j++) & 3u;
      // Where the pointer lies (in the node or its table entry), checked before the read.
      const ssv_uint widths = cube48pt_widths(b, ssv_uint(l));
      const ssv_uint head = node + 8u + 2u * ssv_uint(std::popcount(mask));
      ssv_uint p = head + cube48pt_fields_bits(widths, codes, j - 1);
      const bool run = c == CUBE48PT_RUN && cube48pt_has_runs(widths);
      if (c != CUBE48PT_DIRECT && !run) {
        uint64_t i = cube48pt_bits(b, bw, p, cube48pt_field_bits(widths, c));
        if (c > 0) i += uint64_t(1) << (widths & 31u);
        if (c > 1) i += uint64_t(1) << (widths >> 5 & 31u);
        if (i >= entries) bad("table index " + std::to_string(i) + " past the table" + at);
        p = cube48pt_table_start(b, ssv_uint(l)) + ssv_uint(i * entry[size_t(l)]);
      }
      uint64_t offset = 0;
      if (run) {
        const ssv_uint f = cube48pt_run_first(codes, j - 1);
        const ssv_uint o = cube48pt_offset_bits(widths);
        offset = f == 8u ? cube48pt_bits(b, bw, p, o)
                         : uint64_t(cube48pt_bits(b, bw, head + cube48pt_fields_bits(widths, codes, f), o)) +
                               cube48pt_bits(b, bw, p, cube48pt_delta_bits(widths));
      } else {
        offset = cube48pt_bits(b, bw, p + 6u, ssv_uint(entry[size_t(l)] - 6));
        if (cube48pt_bits(b, bw, p, 6u) >= cube48::kCount) bad("bad transform" + at);
      }
      const uint64_t units = l + 1 == leaf ? bricks : (aliases && l + 1 == A ? alias0 + na * alias_rec : d1[size_t(l) + 1]) - d0[size_t(l) + 1];
      if (offset >= units) bad("pointer past level " + std::to_string(l + 1) + at);
      ssv_uint tag = 0;
      todo.push_back({cube48pt_child(b, ssv_uint(l), node, slot, tag), l + 1});
    }
  }
  if (reached_aliases != na) bad(std::to_string(na) + " aliases recorded, " + std::to_string(reached_aliases) + " reached");
  for (int l = 0; l < n; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad("level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
          std::to_string(info.nodes_per_level[size_t(l)]));
}

}  // namespace ssv::cube48pt
