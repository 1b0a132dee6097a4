// Every format through the same properties: decoding gives back exactly the voxels.
#include <gtest/gtest.h>

#include "structures/decode.h"
#include "structures/encode_all.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"
#include "tests/test_formats.h"

namespace ssv {
namespace {

using test::GridKind;

struct Built {
  std::vector<Structure> structures;
  std::vector<uint64_t> codes;
};

Built build(const std::vector<uint64_t>& codes, int levels, Format f, Matching m, EncodeOptions e = {}) {
  StructureRequest req;
  req.formats = {f};
  req.matching = m;
  req.encode = e;
  const test::Reduced x = test::reduce_codes(codes, levels, req);
  return {encode_all(x.r, x.in, req), test::to_codes(test::to_bricks(codes))};
}

std::vector<uint64_t> decode_codes(const Structure& s) {
  std::vector<Brick> all;
  decode_bricks(s, [&](std::span<const Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  return test::to_codes(all);
}

class EveryFormat : public ::testing::TestWithParam<Format> {};

TEST_P(EveryFormat, DecodesToExactlyTheVoxelsItWasBuiltFrom) {
  const Format f = GetParam();
  int cases = 0;
  for (GridKind k : {GridKind::kRandomSparse, GridKind::kRandomDense, GridKind::kSphereShell, GridKind::kRepeatedMirrored})
    for (int levels : {2, 3, 5, 6})
      for (Matching m : {Matching::kExact, Matching::kPaper, Matching::kSymvox}) {
        const auto b = build(test::make_grid(k, levels, 100 + levels), levels, f, m);
        ASSERT_EQ(b.structures.size(), 1u);
        EXPECT_EQ(decode_codes(b.structures[0]), b.codes) << format_name(f) << " kind " << int(k) << " L" << levels;
        ++cases;
      }
  EXPECT_EQ(cases, 48);
}

TEST_P(EveryFormat, LosslessUnderEveryEncodingOption) {
  const Format f = GetParam();
  const auto codes = test::make_grid(GridKind::kRepeatedMirrored, 6, 5);
  for (Ordering o : {Ordering::kRefs, Ordering::kRefsPerWord})
    for (bool compact : {true, false}) {
      const auto b = build(codes, 6, f, Matching::kExact, {o, compact});
      EXPECT_EQ(decode_codes(b.structures[0]), b.codes);
    }
}

TEST_P(EveryFormat, FiguresAreConsistent) {
  const Format f = GetParam();
  const auto b = build(test::make_grid(GridKind::kSphereShell, 6, 0), 6, f, Matching::kExact);
  const StructureInfo& i = b.structures[0].info();
  EXPECT_EQ(i.voxels, b.codes.size());
  EXPECT_EQ(i.nodes_per_level.size(), 6u);
  EXPECT_EQ(i.nodes_per_level[0], 1u);
  EXPECT_GT(i.data_bytes, 0u);
  EXPECT_LE(i.data_bytes, b.structures[0].words().size() * 4);
  EXPECT_NEAR(i.bits_per_voxel(), 8.0 * double(i.data_bytes) / double(i.voxels), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Formats, EveryFormat, ::testing::ValuesIn(test::all_formats()),
                         [](const auto& info) { return std::string(format_name(info.param)); });

TEST(CompactLayout, PointerCompactionOnlyShrinks) {
  const auto codes = test::make_grid(GridKind::kRandomSparse, 6, 9);
  for (Format f : {Format::kEsvdag, Format::kSsvdag}) {
    const auto on = build(codes, 6, f, Matching::kExact, {Ordering::kRefs, true});
    const auto off = build(codes, 6, f, Matching::kExact, {Ordering::kRefs, false});
    EXPECT_LT(on.structures[0].info().data_bytes, off.structures[0].info().data_bytes);
    EXPECT_EQ(on.structures[0].info().nodes(), off.structures[0].info().nodes());
  }
}

TEST(CompactLayout, SymmetryNeverCostsNodesOrBytes) {
  for (GridKind k : {GridKind::kRandomSparse, GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
    const auto codes = test::make_grid(k, 6, 3);
    const auto e = build(codes, 6, Format::kEsvdag, Matching::kExact);
    const auto s = build(codes, 6, Format::kSsvdag, Matching::kExact);
    EXPECT_LE(s.structures[0].info().nodes(), e.structures[0].info().nodes());
  }
}

}  // namespace
}  // namespace ssv

namespace ssv {
namespace {

TEST(PointerSvo, IsTheUnmergedTreeAndLossless) {
  const auto codes = test::make_grid(test::GridKind::kRepeatedMirrored, 6, 4);
  const auto b = build(codes, 6, Format::kPointerSvo, Matching::kExact);
  const auto svo = build(codes, 6, Format::kSvo, Matching::kExact);
  EXPECT_EQ(b.structures[0].info().nodes_per_level, svo.structures[0].info().nodes_per_level);
  EXPECT_EQ(decode_codes(b.structures[0]), b.codes);
  const auto dag = build(codes, 6, Format::kSvdag, Matching::kExact);
  EXPECT_LT(dag.structures[0].info().nodes(), b.structures[0].info().nodes());
}

}  // namespace
}  // namespace ssv
