// The compact layout's paths that real scenes reach only at billions of nodes: the 2^30
// level-word LimitError and the short/long pointer boundary (through injected limits),
// the long pointer code 11 that carries offset bit 29, and the frequency ordering the
// encoder promises, read back from the buffer through the layout header.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <functional>
#include <map>
#include <string>

#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/ssvdag/ssvdag_encode_impl.h"
#include "structures/ssvdag/ssvdag_layout.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

struct Graph {
  Reducer::Result r;
  EncodeInput in;
  std::vector<uint64_t> codes;
};

Graph reduce(int levels, test::GridKind kind, uint64_t seed) {
  StructureRequest req;
  req.formats = {Format::kSsvdag};
  Reducer red(reduce_options_for(req, levels));
  const auto bricks = test::to_bricks(test::make_grid(kind, levels, seed));
  red.consume(bricks);
  Graph g{red.finish(), {}, test::to_codes(bricks)};
  g.in.grid.levels = levels;
  g.in.grid.size = 1;
  g.in.voxels = g.r.svo.voxels;
  return g;
}

std::vector<uint64_t> decode_codes(const Structure& s) {
  std::vector<Brick> all;
  decode_bricks(s, [&](std::span<const Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  return test::to_codes(all);
}

TEST(CompactLimits, LevelWordLimitIsALimitErrorExactlyPastTheLargestLevel) {
  const Graph g = reduce(6, test::GridKind::kRandomDense, 11);
  const SymDag& dag = *g.r.sym;
  // Every pointer long: a level's words are its nodes' 1 + 2 x children half-words; the
  // 4^3 leaf level counts one level-word per brick.
  EncodeOptions opt;
  opt.compact_pointers = false;
  const int leaf = dag.levels() - 2;
  uint64_t most = dag.level(leaf).size();
  for (int l = 0; l < leaf; ++l) {
    uint64_t w = 0;
    for (uint32_t id = 0; id < dag.level(l).size(); ++id) w += 1 + 2 * uint64_t(std::popcount(dag.level(l).mask(id)));
    most = std::max(most, w);
  }
  ASSERT_GT(most, 8u);
  detail::CompactLimits lim;
  lim.level_words = most;
  const Structure s = detail::encode_compact_layout(dag, g.in, opt, Format::kSsvdag, lim);
  EXPECT_EQ(decode_codes(s), g.codes);
  lim.level_words = most - 1;
  try {
    detail::encode_compact_layout(dag, g.in, opt, Format::kSsvdag, lim);
    ADD_FAILURE() << "expected a LimitError at " << lim.level_words << " level-words";
  } catch (const LimitError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(most) + " level-words, over the pointer range"),
              std::string::npos)
        << e.what();
  }
  // The real limit is the default.
  EXPECT_EQ(detail::CompactLimits{}.level_words, uint64_t(1) << 30);
  EXPECT_EQ(detail::CompactLimits{}.short_offsets, uint64_t(1) << 13);
}

TEST(CompactLimits, PointersPastTheShortRangeTakeTwoHalfWords) {
  const Graph g = reduce(6, test::GridKind::kRepeatedMirrored, 3);
  EncodeOptions opt;
  uint64_t prev = 0;
  // From every pointer long (0) up to the real limit: lossless, and each step shrinks.
  for (uint64_t limit : {uint64_t(0), uint64_t(1), uint64_t(2), uint64_t(8), uint64_t(8192)}) {
    detail::CompactLimits lim;
    lim.short_offsets = limit;
    const Structure s = detail::encode_compact_layout(*g.r.sym, g.in, opt, Format::kSsvdag, lim);
    EXPECT_EQ(decode_codes(s), g.codes) << limit;
    if (prev) EXPECT_LE(s.info().data_bytes, prev) << limit;
    prev = s.info().data_bytes;
  }
  EncodeOptions wide;
  wide.compact_pointers = false;
  detail::CompactLimits none;
  none.short_offsets = 0;
  EXPECT_EQ(detail::encode_compact_layout(*g.r.sym, g.in, opt, Format::kSsvdag, none).words().size(),
            detail::encode_compact_layout(*g.r.sym, g.in, wide, Format::kSsvdag).words().size());
}

TEST(CompactLayout, LongPointerCodeCarriesOffsetBit29) {
  // A root whose slot 5 points 2^29 + 7 level-words into level 1 (code 11), slot 2 to
  // 2^29 - 1 (code 10, all 29 low bits set): the header's code, then the reader's offset.
  for (const uint32_t off : {(1u << 29) + 7u, (1u << 29) - 1u, (1u << 30) - 1u}) {
    std::vector<uint32_t> w(16, 0);
    w[0] = 3;                                  // three stored levels
    w[1] = ssvdag_pack_flags(0, 0);
    w[2] = 10, w[3] = 20, w[4] = 24;           // level starts (half-words)
    auto put16 = [&](uint32_t i, uint32_t v) { w[i >> 1] |= (v & 0xFFFFu) << ((i & 1) * 16); };
    const uint32_t header = ssvdag_pack_code_long(2, 5) | ssvdag_pack_code_long(5, off);
    put16(10, header);
    const uint32_t a = ssvdag_pack_long(1, 5), b = ssvdag_pack_long(6, off);
    put16(11, a >> 16), put16(12, a), put16(13, b >> 16), put16(14, b);
    EXPECT_EQ(header >> 10 & 3u, off >> 29 ? 3u : 2u) << off;
    const ssv_buf_t buf{w.data()};
    ssv_uint tag = 0;
    EXPECT_EQ(ssvdag_child(buf, 0, 10, 5, tag), 20u + off) << off;
    EXPECT_EQ(tag, 6u);
    EXPECT_EQ(ssvdag_child(buf, 0, 10, 2, tag), 25u);
    EXPECT_EQ(tag, 1u);
    EXPECT_EQ(ssvdag_node_halves(header), 5u);
  }
}

// References to each node of `level + 1`, by its half-word position, from the buffer.
std::map<uint32_t, uint64_t> refs_by_position(const Structure& s, uint32_t level) {
  const ssv_buf_t buf{s.words().data()};
  std::map<uint32_t, uint64_t> refs;
  const uint32_t end = ssvdag_level_start(buf, level + 1);
  for (uint32_t node = ssvdag_level_start(buf, level); node < end;) {
    const uint32_t h = ssv_read16(buf, node);
    if (h == 0) break;  // the padding before an 8-byte aligned brick level
    for (uint32_t slot = 0; slot < 8; ++slot) {
      if (!(h >> (2 * slot) & 3u)) continue;
      ssv_uint tag;
      ++refs[ssvdag_child(buf, level, node, slot, tag)];
    }
    node += ssvdag_node_halves(h);
  }
  return refs;
}

TEST(CompactLayout, FrequencyOrderingIsWhatTheBufferHolds) {
  bool some_level_has_distinct_counts = false;
  for (const test::GridKind kind : {test::GridKind::kSphereShell, test::GridKind::kRandomSparse})
  for (const Ordering o : {Ordering::kRefs, Ordering::kRefsPerWord}) {
    const Graph g = reduce(7, kind, 9);
    EncodeOptions opt;
    opt.ordering = o;
    const Structure s = encode_ssvdag(*g.r.sym, g.in, opt);
    const ssv_buf_t buf{s.words().data()};
    const uint32_t n = ssvdag_level_count(buf);
    for (uint32_t l = 0; l + 1 < n; ++l) {
      const auto refs = refs_by_position(s, l);
      const bool leaf = l + 2 == n;
      // Key: what the ordering sorts by, per position (bricks are all one level-word).
      std::vector<double> key;
      for (auto it = refs.begin(); it != refs.end(); ++it) {
        double size = 1;
        if (o == Ordering::kRefsPerWord && !leaf) size = ssvdag_node_halves(ssv_read16(buf, it->first));
        key.push_back(double(it->second) / size);
      }
      EXPECT_TRUE(std::is_sorted(key.rbegin(), key.rend())) << ordering_name(o) << " kind " << int(kind) << " level " << l + 1;
      if (std::adjacent_find(key.begin(), key.end(), std::not_equal_to<>()) != key.end())
        some_level_has_distinct_counts = true;
      EXPECT_EQ(refs.size(), g.r.sym->level(int(l) + 1).size()) << "level " << l + 1;
    }
  }
  EXPECT_TRUE(some_level_has_distinct_counts) << "the grid does not tell an order from another";
}

}  // namespace
}  // namespace ssv
