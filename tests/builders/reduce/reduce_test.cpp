#include "builders/reduce/reduce.h"

#include <gtest/gtest.h>

#include "builders/reduce/symmetry.h"
#include "common/errors.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using test::GridKind;

Reducer::Result reduce(const std::vector<uint64_t>& codes, int levels, Matching m, size_t batch = 7) {
  ReduceOptions o;
  o.levels = levels;
  o.sym_matching = m;
  o.svo_stream = true;
  Reducer r(o);
  const auto bricks = test::to_bricks(codes);
  // Feed in uneven batches: the result must not depend on how the stream is cut.
  for (size_t i = 0; i < bricks.size(); i += batch)
    r.consume(std::span<const Brick>(bricks).subspan(i, std::min(batch, bricks.size() - i)));
  return r.finish();
}

struct Case {
  GridKind kind;
  int levels;
  uint64_t seed;
};

class ReduceBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(ReduceBruteForce, CountsEqualDistinctSubtrees) {
  const Case c = GetParam();
  const auto codes = test::make_grid(c.kind, c.levels, c.seed);
  const auto r = reduce(codes, c.levels, Matching::kExact);
  const auto plain = test::brute_force_distinct(codes, c.levels, false);
  const auto sym = test::brute_force_distinct(codes, c.levels, true);
  EXPECT_EQ(r.plain->nodes_per_level(), plain);
  EXPECT_EQ(r.sym->nodes_per_level(), sym);
  // SVO: every non-empty node counted.
  std::vector<uint64_t> svo;
  auto sorted = codes;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  for (int l = 0; l < c.levels; ++l) {
    std::set<uint64_t> p;
    for (uint64_t v : sorted) p.insert(v >> (3 * (c.levels - l)));
    svo.push_back(p.size());
  }
  EXPECT_EQ(r.svo.nodes_per_level, svo);
  EXPECT_EQ(r.svo.voxels, sorted.size());
  const auto paper = reduce(codes, c.levels, Matching::kPaper);
  for (int l = 0; l < c.levels; ++l) {
    EXPECT_LE(r.sym->nodes_per_level()[size_t(l)], paper.sym->nodes_per_level()[size_t(l)]) << l;
    EXPECT_LE(paper.sym->nodes_per_level()[size_t(l)], r.plain->nodes_per_level()[size_t(l)]) << l;
  }
}

INSTANTIATE_TEST_SUITE_P(Grids, ReduceBruteForce,
                         ::testing::Values(Case{GridKind::kRandomSparse, 3, 1}, Case{GridKind::kRandomSparse, 5, 2},
                                           Case{GridKind::kRandomSparse, 6, 3}, Case{GridKind::kRandomDense, 4, 4},
                                           Case{GridKind::kRandomDense, 6, 5}, Case{GridKind::kSphereShell, 5, 0},
                                           Case{GridKind::kSphereShell, 6, 0}, Case{GridKind::kRepeatedMirrored, 5, 6},
                                           Case{GridKind::kRepeatedMirrored, 6, 7}, Case{GridKind::kRandomSparse, 2, 8}));

TEST(Reduce, MirroredGridGivesIdenticalSymmetricCounts) {
  for (GridKind k : {GridKind::kRandomSparse, GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
    const auto codes = test::make_grid(k, 6, 11);
    const auto base = reduce(codes, 6, Matching::kExact);
    for (unsigned t = 1; t < 8; ++t) {
      const auto m = reduce(test::mirror_grid(codes, 6, t), 6, Matching::kExact);
      EXPECT_EQ(m.sym->nodes_per_level(), base.sym->nodes_per_level()) << int(k) << " " << t;
      EXPECT_EQ(m.plain->node_count(), base.plain->node_count());
    }
  }
}

TEST(Reduce, ExactFindsMatchesThePaperBitsMiss) {
  // Leaf 0x09 = voxels (0,0,0), (1,1,0): its stabiliser is {id, x+y}, which the paper's
  // single-axis bits cannot express. Brick A holds it in slot 0; brick B is A mirrored
  // in y (leaf 0x06 in slot 2). The two bricks are one class, but the canonical tags of
  // their leaf pointers differ by x+y, so only exact matching merges them.
  const std::vector<uint64_t> codes = {0, 3, (1u << 6) | (2u << 3) | 1u, (1u << 6) | (2u << 3) | 2u};
  const auto exact = reduce(codes, 3, Matching::kExact);
  const auto paper = reduce(codes, 3, Matching::kPaper);
  EXPECT_EQ(exact.sym->nodes_per_level(), test::brute_force_distinct(codes, 3, true));
  EXPECT_EQ(exact.sym->nodes_per_level()[1], 1u);
  EXPECT_EQ(paper.sym->nodes_per_level()[1], 2u);
  EXPECT_EQ(exact.plain->nodes_per_level()[1], 2u);
}

TEST(Reduce, RejectsUnsortedAndEmptyStreams) {
  ReduceOptions o;
  o.levels = 4;
  Reducer r(o);
  const Brick b[2] = {{5, 1}, {3, 1}};
  EXPECT_THROW(r.consume(b), UsageError);
  Reducer empty(o);
  EXPECT_THROW(empty.finish(), InputError);
}

}  // namespace
}  // namespace ssv
