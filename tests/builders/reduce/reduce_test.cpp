#include "builders/reduce/reduce.h"

#include <gtest/gtest.h>

#include "builders/reduce/symmetry.h"
#include "common/errors.h"
#include "common/morton.h"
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

// Every level's records, stabilisers and reference counts, and the root.
void expect_same_graph(const DagCommon& a, const DagCommon& b, const std::string& what) {
  ASSERT_EQ(a.levels(), b.levels()) << what;
  EXPECT_EQ(a.root().id, b.root().id) << what;
  EXPECT_EQ(a.root().tag, b.root().tag) << what;
  for (int l = 0; l < a.levels(); ++l) {
    EXPECT_TRUE(a.level(l).words == b.level(l).words) << what << " level " << l;
    EXPECT_TRUE(a.level(l).first == b.level(l).first) << what << " level " << l;
    EXPECT_TRUE(a.level(l).stabilizer == b.level(l).stabilizer) << what << " level " << l;
    EXPECT_TRUE(a.level(l).refs == b.level(l).refs) << what << " level " << l;
  }
}

TEST(Reduce, ThreadedReductionGivesTheSameGraphs) {
  // Enough bricks for many hand-overs to the reducer's thread (a batch is 2^16 bricks),
  // fed in slices of one brick up to several batches.
  const int levels = 10;
  test::SplitMix rng{42};
  std::vector<uint64_t> codes;
  const uint32_t n = 1u << levels;
  for (int i = 0; i < 600000; ++i) {
    const uint32_t x = rng.below(n), y = rng.below(n);
    codes.push_back(morton_encode(x, y, (x * 7 + y * 3) % n));   // a surface: shared bricks
    codes.push_back(morton_encode(x, y, rng.below(n)));          // and noise
  }
  const auto bricks = test::to_bricks(codes);
  ASSERT_GT(bricks.size(), size_t{3} << 16);
  for (Matching m : {Matching::kExact, Matching::kPaper, Matching::kSymvox}) {
    auto run = [&](int threads) {
      ReduceOptions o;
      o.levels = levels;
      o.sym_matching = m;
      o.svo_stream = true;
      o.tree = true;
      o.threads = threads;
      Reducer r(o);
      EXPECT_EQ(r.threaded(), threads > 1);
      for (size_t i = 0, k = 1; i < bricks.size(); i += k, k = k * 3 % 199999 + 1)
        r.consume(std::span<const Brick>(bricks).subspan(i, std::min(k, bricks.size() - i)));
      EXPECT_FALSE(r.memory_use().empty());
      auto res = r.finish();
      EXPECT_EQ(r.worker_cpu_seconds() > 0, threads > 1);
      return res;
    };
    const auto one = run(1), two = run(2);
    const std::string name = matching_name(m);
    expect_same_graph(*one.plain, *two.plain, name + " plain");
    expect_same_graph(*one.sym, *two.sym, name + " sym");
    expect_same_graph(*one.tree, *two.tree, name + " tree");
    EXPECT_EQ(one.svo.nodes_per_level, two.svo.nodes_per_level);
  }
}

TEST(Reduce, ThreadedReducerLeftUnfinishedStopsItsThread) {
  // A build that fails mid-stream destroys its reducer without finish(): the thread must
  // stop, dropping what is queued, instead of hanging or outliving the builders.
  ReduceOptions o;
  o.levels = 8;
  o.threads = 2;
  const auto bricks = test::to_bricks(test::make_grid(GridKind::kRandomDense, 8, 3));
  for (int i = 0; i < 20; ++i) {
    Reducer r(o);
    r.consume(bricks);
  }
  Reducer bad(o);
  const Brick b[2] = {{5, 1}, {3, 1}};
  EXPECT_THROW(bad.consume(b), UsageError);
}

}  // namespace
}  // namespace ssv
