// cube48pt: cube48's graph with frequency-coded pointers. Exact decode, node counts equal
// to cube48's, the pointer code's optimality against a brute force, and corrupt input as
// a FormatError.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "common/errors.h"
#include "common/morton.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48/cube48_reduce.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/registry.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using test::GridKind;

struct Built {
  Structure pt, cube;
  cube48::Dag dag;
  EncodeInput in;
  std::vector<uint64_t> codes;
};

Built build(const std::vector<uint64_t>& codes, int levels) {
  StructureRequest req;
  req.formats = {cube48pt::kFormat, cube48::kFormat};
  const test::Reduced x = test::reduce_codes(codes, levels, req);
  auto all = encode_all(x.r, x.in, req);
  return {std::move(all[0]), std::move(all[1]), cube48::reduce(plain_graph(x.r)), x.in, test::to_codes(test::to_bricks(codes))};
}

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

// The same motif in every 8^3 block at a random one of the 48 symmetries: references
// concentrate on few (child, transform) pairs, so the tables are used.
std::vector<uint64_t> motifs(int levels, uint64_t seed) {
  test::SplitMix rng{seed};
  const uint32_t n = 1u << levels, b = std::min(8u, n);
  std::vector<std::array<uint32_t, 3>> motif;
  for (int i = 0; i < 40; ++i) motif.push_back({rng.below(b), rng.below(b), rng.below(b)});
  std::vector<uint64_t> v;
  for (uint32_t bz = 0; bz < n; bz += b)
    for (uint32_t by = 0; by < n; by += b)
      for (uint32_t bx = 0; bx < n; bx += b) {
        if (rng.below(3) == 0) continue;
        const unsigned t = unsigned(rng.below(6));  // a few of the symmetries: axis swaps and mirrors
        for (const auto& m : motif) {
          uint32_t y[3];
          const uint32_t x[3] = {m[0], m[1], m[2]};
          cube48::apply_point(t * 9 % 48, x, b, y);
          v.push_back(morton_encode(bx + y[0], by + y[1], bz + y[2]));
        }
      }
  if (v.empty()) v.push_back(0);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

TEST(Cube48pt, DecodesToExactlyItsVoxelsWithCube48sNodes) {
  for (int levels : {2, 3, 5, 6})
    for (GridKind k : {GridKind::kRandomSparse, GridKind::kRandomDense, GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
      const Built b = build(test::make_grid(k, levels, 31 + levels), levels);
      EXPECT_EQ(decoded(b.pt), b.codes) << "L" << levels << " kind " << int(k);
      EXPECT_EQ(b.pt.info().nodes_per_level, b.cube.info().nodes_per_level);
    }
  int runs = 0, tables = 0, third = 0;
  for (int levels : {4, 6, 7}) {
    const Built b = build(motifs(levels, 5), levels);
    EXPECT_EQ(decoded(b.pt), b.codes) << "motifs L" << levels;
    const ssv_buf_t buf{b.pt.words().data()};
    for (ssv_uint l = 0; l + 2 < ssv_uint(levels); ++l) {
      runs += cube48pt_delta_bits(cube48pt_widths(buf, l)) > 0;
      tables += cube48pt_table_size(buf, l) > 0;
      third += cube48pt_has_runs(cube48pt_widths(buf, l)) == 0;
    }
  }
  // Every part of the code is exercised: runs with deltas, tables, a third table class.
  EXPECT_GT(runs, 0);
  EXPECT_GT(tables, 0);
  EXPECT_GT(third, 0);
}

// Two threads (the reduction's canonical forms found ahead of its table, the three-class
// code's pairs beside the runs') give the graph and the bytes of one, on grids whose
// levels span many of the reduction's chunks.
TEST(Cube48pt, SameGraphAndBytesWithTwoThreads) {
  StructureRequest req;
  req.formats = {cube48pt::kFormat, cube48::kFormat};
  for (uint64_t seed : {3, 4}) {
    // One voxel in 16 set at random: 8^3 blocks all distinct, 4^3 bricks often alike.
    test::SplitMix rng{seed};
    std::vector<uint64_t> codes;
    for (uint32_t i = 0; i < (1u << 24) / 16; ++i) codes.push_back(morton_encode(rng.below(256), rng.below(256), rng.below(256)));
    const test::Reduced x = test::reduce_codes(codes, 8, req);
    const cube48::Dag one = cube48::reduce(plain_graph(x.r), 1), two = cube48::reduce(plain_graph(x.r), 2);
    uint64_t widest = 0;
    for (uint64_t n : one.nodes_per_level()) widest = std::max(widest, n);
    EXPECT_GT(widest, 20000u) << "the grid should span several chunks of a level";
    ASSERT_EQ(one.levels.size(), two.levels.size());
    EXPECT_EQ(one.root, two.root);
    EXPECT_EQ(one.root_tag, two.root_tag);
    for (size_t l = 0; l < one.levels.size(); ++l) {
      EXPECT_EQ(one.levels[l].mask, two.levels[l].mask) << l;
      EXPECT_EQ(one.levels[l].first, two.levels[l].first) << l;
      EXPECT_EQ(one.levels[l].child, two.levels[l].child) << l;
      EXPECT_EQ(one.levels[l].tag, two.levels[l].tag) << l;
      EXPECT_EQ(one.levels[l].stabiliser, two.levels[l].stabiliser) << l;
    }
    EncodeInput in2 = x.in;
    in2.threads = 2;
    const auto a = encode_all(x.r, x.in, req), b = encode_all(x.r, in2, req);
    for (size_t i = 0; i < a.size(); ++i) {
      const auto wa = a[i].words(), wb = b[i].words();
      EXPECT_TRUE(std::equal(wa.begin(), wa.end(), wb.begin(), wb.end())) << i;
    }
  }
}

// The encoder's code against every (w0 <= w1 [<= w2], entries) choice priced from the
// definition: 8 bits per node and 2 per pointer, w_c per indexed pointer, 6 + o per
// direct pointer and per table entry.
uint64_t brute_best(const std::vector<uint64_t>& f, uint64_t nodes, unsigned o, unsigned classes) {
  const uint64_t D = 6 + o;
  uint64_t K = 0;
  for (uint64_t x : f) K += x;
  uint64_t best = 8 * nodes + 2 * K + K * D;
  for (unsigned w0 = 0; w0 < D; ++w0)
    for (unsigned w1 = w0; w1 < D; ++w1)
      for (unsigned w2 = w1; w2 < (classes == 3 ? D : w1 + 1); ++w2) {
        const uint64_t c0 = uint64_t(1) << w0, c1 = c0 + (uint64_t(1) << w1);
        const uint64_t cap = classes == 3 ? c1 + (uint64_t(1) << w2) : c1;
        for (uint64_t T = 0; T <= std::min<uint64_t>(cap, f.size()); ++T) {
          uint64_t bits = 8 * nodes + 2 * K;
          for (uint64_t i = 0; i < f.size(); ++i) bits += i >= T ? f[i] * D : f[i] * (i < c0 ? w0 : i < c1 ? w1 : w2) + D;
          best = std::min(best, bits);
        }
      }
  return best;
}

TEST(Cube48pt, PointerCodeIsTheCheapest) {
  test::SplitMix rng{17};
  int used_tables = 0;
  for (int c = 0; c < 30; ++c) {
    std::vector<uint64_t> f(1 + rng.below(40));
    for (auto& x : f) x = 1 + (rng.below(3) == 0 ? rng.below(60) : rng.below(3));
    std::sort(f.rbegin(), f.rend());
    const unsigned o = 1 + unsigned(rng.below(5));
    const uint64_t nodes = 1 + rng.below(20);
    for (unsigned classes : {2u, 3u}) {
      const cube48pt::LevelCode code = cube48pt::choose_code(f, nodes, o, classes);
      EXPECT_EQ(code.bits, brute_best(f, nodes, o, classes)) << "case " << c << " classes " << classes;
      EXPECT_LE(code.bits, cube48pt::choose_code(f, nodes, o, classes, false).bits);
      if (code.entries) ++used_tables;
    }
  }
  EXPECT_GT(used_tables, 20);
}

TEST(Cube48pt, DeltaWidthIsTheCheapest) {
  test::SplitMix rng{23};
  for (int c = 0; c < 40; ++c) {
    const unsigned o = 1 + unsigned(rng.below(12));
    std::vector<uint64_t> d(rng.below(30));
    for (auto& x : d) x = rng.below(uint32_t(1) << (rng.below(3) == 0 ? o : std::min(o, 4u)));
    uint64_t best = UINT64_MAX;
    for (unsigned r = 0; r <= o; ++r) {
      uint64_t bits = 0;
      for (uint64_t x : d) bits += x < (uint64_t(1) << r) ? r : 6 + o;
      best = std::min(best, bits);
    }
    const unsigned r = cube48pt::choose_delta_bits(d, o);
    ASSERT_LE(r, o);
    uint64_t bits = 0;
    for (uint64_t x : d) bits += x < (uint64_t(1) << r) ? r : 6 + o;
    EXPECT_EQ(bits, best) << "case " << c;
  }
}

// The frequency code never costs bytes (all direct is one of its choices: a run's first
// child is a direct pointer, its deltas are never wider), and saves some where
// references repeat.
TEST(Cube48pt, FrequencyCodeNeverAddsBytes) {
  for (int levels : {5, 6, 7}) {
    const Built b = build(motifs(levels, 9), levels);
    const Structure direct = cube48pt::encode(b.dag, b.in, false);
    EXPECT_EQ(decoded(direct), b.codes);
    EXPECT_LT(b.pt.info().data_bytes, direct.info().data_bytes) << "L" << levels;
  }
  for (GridKind k : {GridKind::kRandomSparse, GridKind::kSphereShell}) {
    const Built b = build(test::make_grid(k, 6, 3), 6);
    EXPECT_LE(b.pt.info().data_bytes, cube48pt::encode(b.dag, b.in, false).info().data_bytes);
  }
}

TEST(Cube48pt, CorruptionIsAFormatError) {
  const Built b = build(motifs(6, 4), 6);
  const Structure& s = b.pt;
  ASSERT_NO_THROW(validate_structure(s));
  const auto w = s.words();
  const size_t n = w[0];
  EXPECT_THROW(validate_structure(test::with_word(s, 1, 48)), FormatError);          // no such transform
  EXPECT_THROW(validate_structure(test::with_word(s, 0, uint32_t(n + 1))), FormatError);
  EXPECT_THROW(validate_structure(test::with_word(s, w.size() - 1, 1)), FormatError);  // end word
  int tabled = 0;
  for (size_t l = 0; l + 1 < n; ++l) {
    const uint32_t widths = w[4 + 4 * l], entries = w[5 + 4 * l];
    EXPECT_THROW(validate_structure(test::with_word(s, 4 + 4 * l, widths | 1u << 23)), FormatError);
    EXPECT_THROW(validate_structure(test::with_word(s, 4 + 4 * l, (widths & ~(63u << 16)) | 40u << 16)), FormatError);
    EXPECT_THROW(validate_structure(test::with_word(s, 2 + 4 * l, w[2 + 4 * l] + 1)), FormatError);
    if (entries) {
      ++tabled;
      EXPECT_THROW(validate_structure(test::with_word(s, 5 + 4 * l, 0)), FormatError) << "level " << l;
    }
  }
  EXPECT_GT(tabled, 0);
  // Every single bit flip is caught or still decodes without reading outside the buffer.
  size_t caught = 0, flips = 0;
  for (size_t i = 1; i < w.size(); ++i)
    for (unsigned bit = 0; bit < 32; bit += 3) {
      const Structure c = test::with_word(s, i, w[i] ^ 1u << bit);
      ++flips;
      try {
        validate_structure(c);
        (void)decoded(c);
      } catch (const FormatError&) {
        ++caught;
      }
    }
  EXPECT_GT(caught, flips / 4);
}

}  // namespace
}  // namespace ssv
