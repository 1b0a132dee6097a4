// SymVox matching (docs/symvox-matching.md): the authors' builder merges a subtree
// with a reflection of a representative only when the reflected record, with tag bits
// cleared for children flagged invariant, equals the representative bit for bit; a
// node is flagged invariant only when its record equals its own mirror with every
// child tag flipped. These tests pin where that merges less than exact matching.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "builders/reduce/reduce.h"
#include "builders/reduce/symmetry.h"
#include "common/morton.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using test::GridKind;

Reducer::Result reduce(const std::vector<uint64_t>& codes, int levels, Matching m, size_t batch = 5) {
  ReduceOptions o;
  o.levels = levels;
  o.sym_matching = m;
  Reducer r(o);
  const auto bricks = test::to_bricks(codes);
  for (size_t i = 0; i < bricks.size(); i += batch)
    r.consume(std::span<const Brick>(bricks).subspan(i, std::min(batch, bricks.size() - i)));
  return r.finish();
}

// Every voxel the graph holds, following the reflection tags from the root.
std::vector<uint64_t> expand(const DagCommon& d) {
  std::vector<uint64_t> out;
  const int L = d.levels();
  std::function<void(int, uint32_t, unsigned, uint64_t)> walk = [&](int l, uint32_t id, unsigned t, uint64_t prefix) {
    const DagLevel& lv = d.level(l);
    const uint8_t mask = lv.mask(id);
    if (l == L - 1) {
      const uint8_t m = sym::reflect8(mask, t);
      for (unsigned i = 0; i < 8; ++i)
        if (m >> i & 1u) out.push_back(prefix << 3 | i);
      return;
    }
    auto kids = lv.children(id);
    size_t k = 0;
    for (unsigned s = 0; s < 8; ++s)
      if (mask >> s & 1u) walk(l + 1, kids[k++], t ^ lv.tag(id, s), prefix << 3 | (s ^ t));
  };
  walk(0, d.root().id, d.root().tag, 0);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<uint64_t> sorted_unique(std::vector<uint64_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// A box of voxels [x0, x1) x [y0, y1) x [z0, z1).
void add_box(std::vector<uint64_t>& v, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1, uint32_t z0, uint32_t z1) {
  for (uint32_t z = z0; z < z1; ++z)
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = x0; x < x1; ++x) v.push_back(morton_encode(x, y, z));
}

TEST(SymvoxMatching, MirrorPairWithAnInvariantChildIsNotMerged) {
  // 16^3, mirror-symmetric about the root's plane x = 8: a 4x2x2 slab at each end.
  // Each slab is one 4^3 brick of two full 2^3 leaves side by side in x. The brick is
  // x-invariant, but its record (two leaves, both tag 0) differs from its x-mirror
  // (both tag x), so SymVox never flags it. The root's two children are x-mirrors of
  // each other; matching them needs the brick's tag x cleared, which only the flag
  // would allow. Exact and paper matching find the pair; SymVox keeps both.
  std::vector<uint64_t> codes;
  add_box(codes, 0, 4, 0, 2, 0, 2);
  add_box(codes, 12, 16, 0, 2, 0, 2);
  const auto exact = reduce(codes, 4, Matching::kExact);
  const auto paper = reduce(codes, 4, Matching::kPaper);
  const auto symvox = reduce(codes, 4, Matching::kSymvox);
  EXPECT_EQ(exact.sym->nodes_per_level(), test::brute_force_distinct(codes, 4, true));
  EXPECT_EQ(exact.sym->nodes_per_level()[1], 1u);
  EXPECT_EQ(paper.sym->nodes_per_level()[1], 1u);
  EXPECT_EQ(symvox.sym->nodes_per_level()[1], 2u);
  EXPECT_EQ(symvox.plain->nodes_per_level()[1], 2u);
  // The brick itself is one node for every matching, and SymVox flags it nowhere.
  EXPECT_EQ(symvox.sym->nodes_per_level()[2], 1u);
  EXPECT_EQ(symvox.sym->level(2).stabilizer[0], 1u);
  EXPECT_EQ(expand(*symvox.sym), sorted_unique(codes));
}

TEST(SymvoxMatching, MirrorPairWithoutInvariantChildrenIsMerged) {
  // The same layout with an L-shaped motif whose bricks and leaves have no mirror
  // symmetry: the x-mirror of the left half is found, as exact matching finds it.
  std::vector<uint64_t> codes;
  for (const auto& p : {std::array<uint32_t, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 1}, {3, 1, 1}}) {
    codes.push_back(morton_encode(p[0], p[1], p[2]));
    codes.push_back(morton_encode(15 - p[0], p[1], p[2]));
  }
  const auto exact = reduce(codes, 4, Matching::kExact);
  const auto symvox = reduce(codes, 4, Matching::kSymvox);
  EXPECT_EQ(exact.plain->nodes_per_level()[1], 2u);
  EXPECT_EQ(symvox.sym->nodes_per_level(), exact.sym->nodes_per_level());
  EXPECT_EQ(symvox.sym->nodes_per_level()[1], 1u);
  EXPECT_EQ(expand(*symvox.sym), sorted_unique(codes));
}

TEST(SymvoxMatching, LeafRepresentativeIsTheFirstGridOfItsOrbit) {
  // Two leaves in one orbit (0x01 first, then its x-mirror 0x02): SymVox stores 0x01 as
  // it came, where exact matching stores the orbit's canonical (largest) grid, 0x80.
  std::vector<uint64_t> codes = {morton_encode(0, 0, 0), morton_encode(3, 0, 2)};
  const auto symvox = reduce(codes, 3, Matching::kSymvox);
  const auto exact = reduce(codes, 3, Matching::kExact);
  ASSERT_EQ(symvox.sym->nodes_per_level()[2], 1u);
  EXPECT_EQ(symvox.sym->level(2).mask(0), 0x01u);
  EXPECT_EQ(exact.sym->level(2).mask(0), sym::kLeafTable.v[0x01].canonical);
  EXPECT_NE(exact.sym->level(2).mask(0), 0x01u);
  EXPECT_EQ(expand(*symvox.sym), sorted_unique(codes));
}

struct Case {
  GridKind kind;
  int levels;
  uint64_t seed;
};

class SymvoxMatchingGrids : public ::testing::TestWithParam<Case> {};

TEST_P(SymvoxMatchingGrids, MergesOnlyTrueReflectionsAndNeverMoreThanExact) {
  const Case c = GetParam();
  const auto codes = test::make_grid(c.kind, c.levels, c.seed);
  const auto exact = reduce(codes, c.levels, Matching::kExact);
  const auto symvox = reduce(codes, c.levels, Matching::kSymvox);
  const auto sv = symvox.sym->nodes_per_level(), ex = exact.sym->nodes_per_level(), pl = exact.plain->nodes_per_level();
  // Leaves have no child tags, so their orbits are found exactly.
  EXPECT_EQ(sv.back(), ex.back());
  for (size_t l = 0; l < sv.size(); ++l) {
    EXPECT_GE(sv[l], ex[l]) << l;
    EXPECT_LE(sv[l], pl[l]) << l;
  }
  EXPECT_EQ(symvox.sym->matching(), Matching::kSymvox);
  EXPECT_EQ(expand(*symvox.sym), sorted_unique(codes));
  // The graph does not depend on how the stream is cut.
  const auto one = reduce(codes, c.levels, Matching::kSymvox, 1);
  for (int l = 0; l < c.levels; ++l) EXPECT_EQ(one.sym->level(l).words, symvox.sym->level(l).words) << l;
}

INSTANTIATE_TEST_SUITE_P(Grids, SymvoxMatchingGrids,
                         ::testing::Values(Case{GridKind::kRandomSparse, 5, 2}, Case{GridKind::kRandomDense, 6, 5},
                                           Case{GridKind::kSphereShell, 6, 0}, Case{GridKind::kRepeatedMirrored, 6, 7},
                                           Case{GridKind::kRandomSparse, 2, 8}));

TEST(SymvoxMatching, NamesParse) {
  for (Matching m : {Matching::kExact, Matching::kPaper, Matching::kSymvox})
    EXPECT_EQ(parse_reflective_matching(matching_name(m)), m);
  EXPECT_FALSE(parse_reflective_matching("identity"));
}

}  // namespace
}  // namespace ssv
