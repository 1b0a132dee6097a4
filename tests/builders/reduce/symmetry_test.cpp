#include "builders/reduce/symmetry.h"

#include <gtest/gtest.h>

#include <set>

#include "tests/test_grids.h"

namespace ssv {
namespace {

TEST(LeafTable, ExactlyFortySixCanonicalForms) {
  std::set<uint8_t> forms;
  for (unsigned m = 0; m < 256; ++m) forms.insert(sym::kLeafTable.v[m].canonical);
  EXPECT_EQ(forms.size(), 46u);
}

TEST(LeafTable, TransformMapsEveryGridToItsCanonicalForm) {
  for (unsigned m = 0; m < 256; ++m) {
    const auto& e = sym::kLeafTable.v[m];
    EXPECT_EQ(sym::reflect8(uint8_t(m), e.transform), e.canonical) << m;
    EXPECT_EQ(sym::reflect8(e.canonical, e.transform), m) << m;  // involution
    for (unsigned t = 0; t < 8; ++t) EXPECT_LE(sym::reflect8(uint8_t(m), t), e.canonical);
    for (unsigned t = 0; t < 8; ++t)
      EXPECT_EQ(bool(e.stabilizer >> t & 1), sym::reflect8(uint8_t(m), t) == m) << m << " " << t;
  }
}

TEST(LeafTable, SomeStabilisersAreNotGeneratedBySingleAxisMirrors) {
  // Voxels (0,0,0) and (1,1,0): invariant under x+y together, under neither alone.
  const uint8_t m = 0b00001001;
  const uint8_t st = sym::kLeafTable.v[m].stabilizer;
  EXPECT_TRUE(st >> 3 & 1);
  EXPECT_FALSE(st >> 1 & 1);
  EXPECT_FALSE(st >> 2 & 1);
  EXPECT_EQ(sym::axis_generated(st), 1);
}

TEST(Reflect64, MatchesCoordinateMirror) {
  test::SplitMix rng{7};
  for (int i = 0; i < 200; ++i) {
    const uint64_t w = rng.next() & rng.next();
    for (unsigned t = 0; t < 8; ++t) {
      uint64_t expect = 0;
      for (unsigned v = 0; v < 64; ++v) {
        if (!(w >> v & 1)) continue;
        Coord3 p = morton_decode(v);
        if (t & 1) p.x = 3 - p.x;
        if (t & 2) p.y = 3 - p.y;
        if (t & 4) p.z = 3 - p.z;
        expect |= uint64_t(1) << morton_encode(p.x, p.y, p.z);
      }
      EXPECT_EQ(sym::reflect64(w, t), expect);
    }
  }
}

TEST(ReduceTag, PicksOneRepresentativePerCoset) {
  for (unsigned s = 0; s < 256; ++s) {
    // Only subgroups: closed under XOR and containing the identity.
    bool group = s & 1;
    for (unsigned a = 0; a < 8 && group; ++a)
      for (unsigned b = 0; b < 8; ++b)
        if ((s >> a & 1) && (s >> b & 1) && !(s >> (a ^ b) & 1)) group = false;
    if (!group) continue;
    for (unsigned t = 0; t < 8; ++t)
      for (unsigned u = 0; u < 8; ++u) {
        const bool same_coset = s >> (t ^ u) & 1;
        EXPECT_EQ(sym::kReduceTag.v[s][t] == sym::kReduceTag.v[s][u], same_coset);
      }
  }
}

}  // namespace
}  // namespace ssv
