// The SSVDAG authors' file formats (structures/symvox, docs/symvox-formats.md): files
// written byte by byte from the documented layout decode to the voxels they describe,
// every format round-trips our structures voxel for voxel, and damaged files are
// FormatErrors, never crashes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/errors.h"
#include "common/morton.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure_file.h"
#include "structures/symvox/symvox_format.h"
#include "tests/test_grids.h"
#include "tests/test_formats.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;
using test::GridKind;
constexpr SymvoxFormat kAll[] = {SymvoxFormat::kSvdag, SymvoxFormat::kUssvdag, SymvoxFormat::kSsvdag};

// Little-endian bytes, written field by field as the format description lists them.
struct Bytes {
  std::vector<uint8_t> b;
  Bytes& u16(uint16_t v) {
    b.push_back(uint8_t(v));
    b.push_back(uint8_t(v >> 8));
    return *this;
  }
  Bytes& u32(uint32_t v) { return u16(uint16_t(v)).u16(uint16_t(v >> 16)); }
  Bytes& u64(uint64_t v) { return u32(uint32_t(v)).u32(uint32_t(v >> 32)); }
  Bytes& f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    return u32(u);
  }
  // bbox [0, side]^3, root side, levels, nodes.
  Bytes& header(float side, uint32_t levels, uint32_t nodes) {
    for (int i = 0; i < 3; ++i) f32(0);
    for (int i = 0; i < 3; ++i) f32(side);
    return f32(side).u32(levels).u32(nodes);
  }
};

std::vector<uint64_t> sorted_codes(std::vector<uint64_t> v) {
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<uint64_t> codes_of(const SymvoxGraph& g) {
  std::vector<Brick> all;
  decode_symvox(g, [&](std::span<const Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  for (size_t i = 1; i < all.size(); ++i) EXPECT_LT(all[i - 1].code, all[i].code) << "bricks out of Morton order";
  return test::to_codes(all);
}

std::vector<uint64_t> codes_of(const Structure& s) {
  std::vector<Brick> all;
  decode_bricks(s, [&](std::span<const Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  return test::to_codes(all);
}

SymvoxGraph parse(const Bytes& b, SymvoxFormat f) { return parse_symvox(b.b, f, "hand.file"); }

std::string failure(const std::vector<uint8_t>& b, SymvoxFormat f) {
  try {
    parse_symvox(b, f, "bad.file");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

class TempDir {
 public:
  TempDir() : dir_(fs::temp_directory_path() / ("ssvdag_symvox_" + std::to_string(::getpid()))) { fs::create_directories(dir_); }
  ~TempDir() { fs::remove_all(dir_); }
  fs::path operator/(const std::string& n) const { return dir_ / n; }

 private:
  fs::path dir_;
};

std::vector<uint8_t> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Our structures of a voxel set, from one reduction.
std::vector<Structure> build(const std::vector<uint64_t>& codes, int levels, const std::vector<Format>& formats,
                             std::array<double, 3> origin = {-1.5, 2.25, 10}, double size = 3) {
  StructureRequest req;
  req.formats = formats;
  Reducer red(reduce_options_for(req, levels));
  red.consume(test::to_bricks(codes));
  const auto r = red.finish();
  EncodeInput in;
  in.grid.levels = levels;
  in.grid.origin = origin;
  in.grid.size = size;
  in.voxels = r.svo.voxels;
  return encode_all(r, in, req);
}

TEST(SymvoxBits, TheirSlotIsFourXPlusTwoYPlusZ) {
  for (unsigned x = 0; x < 2; ++x)
    for (unsigned y = 0; y < 2; ++y)
      for (unsigned z = 0; z < 2; ++z) {
        EXPECT_EQ(symvox_slot(x | y << 1 | z << 2), 4 * x + 2 * y + z);
        EXPECT_EQ(symvox_slot(4 * x + 2 * y + z), x | y << 1 | z << 2);
      }
  EXPECT_EQ(symvox_mask(0x01), 0x01);
  EXPECT_EQ(symvox_mask(0x02), 0x10);  // our +x voxel is their bit 4
  EXPECT_EQ(symvox_mask(0x04), 0x04);
}

TEST(SymvoxBits, LeafBitIsSixteenXPlusFourYPlusZ) {
  for (uint32_t x = 0; x < 4; ++x)
    for (uint32_t y = 0; y < 4; ++y)
      for (uint32_t z = 0; z < 4; ++z) {
        const uint64_t brick = uint64_t(1) << morton_encode(x, y, z);
        EXPECT_EQ(symvox_leaf_from_brick(brick), uint64_t(1) << (16 * x + 4 * y + z)) << x << y << z;
      }
  test::SplitMix rng{7};
  for (int i = 0; i < 1000; ++i) {
    const uint64_t w = rng.next();
    EXPECT_EQ(brick_from_symvox_leaf(symvox_leaf_from_brick(w)), w);
  }
}

// 4^3 scene: voxels (0,0,0) and (3,1,2), two 2^3 grids under the root.
Bytes tiny_svdag() {
  Bytes b;
  b.header(4, 2, 3).u32(3).u32(5);
  b.u32(0x21);      // root: children in their slots 0 and 5 (x=1, z=1)
  b.u32(3).u32(4);  // slot 5 first, then slot 0
  b.u32(1u << 6);   // grid of slot 5: voxel (1,1,0) = their bit 4+2
  b.u32(1u << 0);   // grid of slot 0: voxel (0,0,0)
  return b;
}

TEST(SymvoxFiles, HandBuiltSvdagDecodesToItsVoxels) {
  const SymvoxGraph g = parse(tiny_svdag(), SymvoxFormat::kSvdag);
  EXPECT_EQ(g.nodes_per_level(), (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(g.file_bytes, 20u);
  EXPECT_EQ(codes_of(g), sorted_codes({morton_encode(0, 0, 0), morton_encode(3, 1, 2)}));
  const GridSpec grid = g.header.grid();
  EXPECT_EQ(grid.levels, 2);
  EXPECT_EQ(grid.size, 4.0);
  EXPECT_EQ(grid.origin, (std::array<double, 3>{0, 0, 0}));
}

TEST(SymvoxFiles, HandBuiltUssvdagComposesMirrorsDownThePath) {
  // 8^3: node A (level 1) under root slots 0 (mirrored y) and 7; A's slot 1 (z=1) holds
  // grid G (voxel (0,0,0)) mirrored z. So A holds (0,0,3); mirrored in y it is (0,3,3).
  Bytes b;
  b.header(8, 3, 2).u32(5).u32(6);
  b.u32(0x81 | 1u << 16).u32(3).u32(3);  // root, slot 0 my; pointers slot 7, slot 0
  b.u32(0x02 | 1u << 25).u32(5);         // A: slot 1, mz
  b.u32(0x01);                           // G
  const SymvoxGraph g = parse(b, SymvoxFormat::kUssvdag);
  EXPECT_EQ(codes_of(g), sorted_codes({morton_encode(0, 3, 3), morton_encode(4, 4, 7)}));
  // The same bytes are no .svdag: that format has no mirror bits.
  EXPECT_NE(failure(b.b, SymvoxFormat::kSvdag).find("mirror bits"), std::string::npos);
  // A node on two levels: root slot 0 pointing to G, which A also points to.
  Bytes two = b;
  two.b[52] = 5;
  EXPECT_NE(failure(two.b, SymvoxFormat::kUssvdag).find("word 5 is a child on levels 1 and 2"), std::string::npos);
}

// 8^3 with one 4^3 leaf holding voxel (1,2,3), under root slot 0 and, mirrored in x,
// under slot 6 (x=1, y=1): there (2,2,3) + (4,4,0).
Bytes tiny_ssvdag(bool wide_pointer) {
  Bytes b;
  b.header(8, 3, 2);
  if (wide_pointer) {
    // Slot 6 as a 32-bit pointer (code 10): high half-word mirror x, low half-word 0.
    b.u32(4).u16(uint16_t(2u << 12 | 1u)).u16(1u << 13).u16(0).u16(0);
  } else {
    b.u32(3).u16(uint16_t(1u << 12 | 1u)).u16(1u << 13).u16(0);
  }
  b.u32(8).u64(uint64_t(1) << (16 * 1 + 4 * 2 + 3));
  b.u32(1).u32(0);
  return b;
}

TEST(SymvoxFiles, HandBuiltSsvdagDecodesToItsVoxels) {
  for (bool wide : {false, true}) {
    const SymvoxGraph g = parse(tiny_ssvdag(wide), SymvoxFormat::kSsvdag);
    EXPECT_EQ(g.nodes_per_level(), (std::vector<uint64_t>{1, 1}));
    EXPECT_EQ(codes_of(g), sorted_codes({morton_encode(1, 2, 3), morton_encode(6, 6, 3)})) << wide;
  }
}

TEST(SymvoxFiles, ThirtyTwoBitPointerHalvesAreHighThenLow) {
  // Two leaves under root slots 0 (16-bit pointer) and 1 (z=1, a 32-bit pointer).
  auto file = [](uint16_t hi, uint16_t lo) {
    Bytes b;
    b.header(8, 3, 3).u32(4).u16(2u << 2 | 1u).u16(hi).u16(lo).u16(0);
    b.u32(16).u64(1).u64(2).u32(1).u32(0);
    return b;
  };
  // Address 1 is the high half 0 then the low half 1: leaf 1, whose voxel (0,0,1) sits
  // at z offset 4.
  EXPECT_EQ(codes_of(parse(file(0, 1), SymvoxFormat::kSsvdag)), sorted_codes({0, morton_encode(0, 0, 4 + 1)}));
  // Halves the other way round make address 1 << 16, past the two leaves.
  EXPECT_NE(failure(file(1, 0).b, SymvoxFormat::kSsvdag).find("points to leaf 65536 of 2"), std::string::npos);
}

TEST(SymvoxFiles, EveryTruncationIsAFormatErrorNamingTheFile) {
  std::vector<std::pair<SymvoxFormat, Bytes>> files = {{SymvoxFormat::kSvdag, tiny_svdag()},
                                                       {SymvoxFormat::kSsvdag, tiny_ssvdag(false)}};
  for (auto& [f, b] : files)
    for (size_t n = 0; n < b.b.size(); ++n) {
      const std::vector<uint8_t> cut(b.b.begin(), b.b.begin() + std::ptrdiff_t(n));
      const std::string e = failure(cut, f);
      EXPECT_EQ(e.rfind("bad.file: ", 0), 0u) << symvox_name(f) << " cut at " << n << ": '" << e << "'";
    }
}

TEST(SymvoxFiles, DamagedFieldsAreRejectedWithTheReason) {
  auto damaged = [](Bytes b, size_t at, uint32_t v) {
    std::memcpy(b.b.data() + at, &v, 4);
    return failure(b.b, SymvoxFormat::kSvdag);
  };
  const Bytes t = tiny_svdag();
  EXPECT_NE(damaged(t, 40, 0xFFFFFFFFu).find("truncated"), std::string::npos);  // huge W: no allocation
  EXPECT_NE(damaged(t, 32, 4).find("header counts 4 nodes"), std::string::npos);
  EXPECT_NE(damaged(t, 36, 9).find("first leaf word"), std::string::npos);
  EXPECT_NE(damaged(t, 48, 9).find("points to word 9"), std::string::npos);
  EXPECT_NE(damaged(t, 48, 4).find("grid at word 3 is not referenced"), std::string::npos);
  EXPECT_NE(damaged(t, 56, 0).find("is empty"), std::string::npos);
  EXPECT_NE(damaged(t, 56, 0x100).find("above its 8-bit voxel mask"), std::string::npos);
  EXPECT_NE(damaged(t, 44, 0x01).find("not referenced"), std::string::npos);  // root drops a child
  EXPECT_NE(damaged(t, 28, 0).find("levels 0 out of range"), std::string::npos);
  EXPECT_NE(damaged(t, 24, 0x7FC00000u).find("root side"), std::string::npos);  // NaN
  Bytes longer = t;
  longer.u32(0);
  EXPECT_NE(failure(longer.b, SymvoxFormat::kSvdag).find("bytes after the last"), std::string::npos);
  Bytes deep = t;
  const uint32_t l25 = 25;
  std::memcpy(deep.b.data() + 28, &l25, 4);
  EXPECT_THROW(parse(deep, SymvoxFormat::kSvdag), LimitError);

  const Bytes s = tiny_ssvdag(false);
  auto sdamaged = [&](size_t at, std::vector<uint8_t> v) {
    Bytes b = s;
    std::copy(v.begin(), v.end(), b.b.begin() + std::ptrdiff_t(at));
    return failure(b.b, SymvoxFormat::kSsvdag);
  };
  EXPECT_NE(sdamaged(44, {5, 0}).find("points to leaf 5 of 1"), std::string::npos);
  EXPECT_NE(sdamaged(40, {0, 0}).find("has no children"), std::string::npos);
  EXPECT_NE(sdamaged(50, {0, 0, 0, 0, 0, 0, 0, 0}).find("leaf 0 is empty"), std::string::npos);
  EXPECT_NE(sdamaged(46, {16, 0, 0, 0}).find("truncated"), std::string::npos);
  EXPECT_NE(sdamaged(58, {2, 0, 0, 0}).find("level offsets"), std::string::npos);
  EXPECT_NE(sdamaged(32, {10, 0, 0, 0}).find("header counts 10 nodes"), std::string::npos);
  EXPECT_NE(sdamaged(28, {2, 0, 0, 0}).find("levels 2 out of range"), std::string::npos);
}

TEST(SymvoxFiles, RandomByteDamageNeverCrashes) {
  // Each damaged file is rejected or, where the damage keeps it well-formed, decodes.
  TempDir tmp;
  const auto ours = build(test::make_grid(GridKind::kRepeatedMirrored, 5, 3), 5, {Format::kUssvdag});
  for (SymvoxFormat f : kAll) {
    const fs::path file = tmp / (std::string("d.") + symvox_name(f));
    export_symvox(ours[0], file, f);
    const std::vector<uint8_t> good = slurp(file);
    test::SplitMix rng{11};
    int rejected = 0, decoded = 0;
    for (int i = 0; i < 300; ++i) {
      std::vector<uint8_t> b = good;
      b[rng.below(uint32_t(b.size()))] ^= uint8_t(1u << rng.below(8));
      try {
        codes_of(parse_symvox(b, f, "x"));
        ++decoded;
      } catch (const FormatError&) {
        ++rejected;
      } catch (const LimitError&) {
        ++rejected;
      }
    }
    EXPECT_EQ(rejected + decoded, 300);
    EXPECT_GT(rejected, 100) << symvox_name(f) << ": most bit flips break a pointer, a count or a mask";
  }
}

struct RoundTrip {
  GridKind kind;
  int levels;
};

class SymvoxRoundTrip : public ::testing::TestWithParam<RoundTrip> {};

TEST_P(SymvoxRoundTrip, EveryFormatGivesBackTheSameVoxels) {
  const auto [kind, levels] = GetParam();
  TempDir tmp;
  const auto codes = test::make_grid(kind, levels, 40 + uint64_t(levels));
  const auto ours = build(codes, levels, test::default_build_formats());
  const auto expect = sorted_codes(test::to_codes(test::to_bricks(codes)));
  for (const Structure& s : ours) {
    ASSERT_EQ(codes_of(s), expect);
    for (SymvoxFormat f : kAll) {
      if (f == SymvoxFormat::kSsvdag && levels < 3) {
        EXPECT_THROW(export_symvox(s, tmp / "x.ssvdag", f), LimitError);
        continue;
      }
      const std::string what = std::string(format_name(s.info().format)) + " -> ." + symvox_name(f);
      const fs::path file = tmp / (std::string("t.") + symvox_name(f));
      const uint64_t bytes = export_symvox(s, file, f);
      const auto imp = import_symvox(file, f, {symvox_native_format(f)});
      EXPECT_EQ(imp.graph.file_bytes, bytes) << what;
      EXPECT_EQ(codes_of(imp.graph), expect) << what;
      const Structure& back = imp.structures.at(0);
      EXPECT_EQ(codes_of(back), expect) << what;
      EXPECT_EQ(back.info().voxels, expect.size()) << what;
      EXPECT_EQ(back.info().levels, levels) << what;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(back.info().grid.origin[size_t(a)], s.info().grid.origin[size_t(a)], 1e-6) << what;
      EXPECT_NEAR(back.info().grid.size, s.info().grid.size, 1e-6) << what;
      // The same voxels reduce to the same graph: exporting again gives the same bytes.
      const fs::path again = tmp / (std::string("u.") + symvox_name(f));
      export_symvox(back, again, f);
      EXPECT_EQ(slurp(file), slurp(again)) << what;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Grids, SymvoxRoundTrip,
                         ::testing::Values(RoundTrip{GridKind::kRandomSparse, 2}, RoundTrip{GridKind::kSphereShell, 3},
                                           RoundTrip{GridKind::kRepeatedMirrored, 5}, RoundTrip{GridKind::kRandomDense, 6},
                                           RoundTrip{GridKind::kSphereShell, 6}));

TEST(SymvoxFiles, SvdagBytesAreFourPerNodeAndPointer) {
  // The authors' accounting of SVDAG: 32-bit words for every node down to the 2^3 grids.
  const auto codes = test::make_grid(GridKind::kSphereShell, 6, 0);
  StructureRequest req;
  req.formats = {Format::kSvdag};
  Reducer red(reduce_options_for(req, 6));
  red.consume(test::to_bricks(codes));
  const auto r = red.finish();
  uint64_t pointers = 0;
  for (int l = 0; l + 1 < r.plain->levels(); ++l)
    for (uint32_t i = 0; i < r.plain->level(l).size(); ++i) pointers += uint64_t(std::popcount(r.plain->level(l).mask(i)));
  GridSpec g;
  g.levels = 6;
  g.size = 1;
  const auto bytes = symvox_svdag_bytes(*r.plain, g);
  EXPECT_EQ(bytes.size(), 44 + 4 * (r.plain->node_count() + pointers));
  const SymvoxGraph back = parse_symvox(bytes, SymvoxFormat::kSvdag, "x");
  EXPECT_EQ(back.header.nodes, r.plain->node_count());
  EXPECT_EQ(back.nodes_per_level(), r.plain->nodes_per_level());
}

TEST(SymvoxFiles, WidePointersRoundTrip) {
  // Over 2^16 distinct 4^3 leaves: SSVDAG addresses need both halves of 32-bit pointers.
  test::SplitMix rng{5};
  std::vector<Brick> bricks;
  for (uint64_t c = 0; c < 70000; ++c) bricks.push_back({c * 3, rng.next() | 1});
  const auto codes = test::to_codes(bricks);
  const auto ours = build(codes, 8, {Format::kSsvdag});
  TempDir tmp;
  export_symvox(ours[0], tmp / "w.ssvdag", SymvoxFormat::kSsvdag);
  const auto imp = import_symvox(tmp / "w.ssvdag", SymvoxFormat::kSsvdag, {Format::kSsvdag});
  ASSERT_GT(imp.graph.bricks.size(), 65536u);
  EXPECT_EQ(codes_of(imp.structures[0]), codes);
}

TEST(SymvoxFiles, AFarOriginSurvivesTheFloatHeader) {
  // float32 cannot hold 1e6 + 0.3 exactly, so the box written for the cube is a little
  // off; the file must still read back, with the cube within float precision.
  const auto ours = build(test::make_grid(GridKind::kSphereShell, 4, 0), 4, {Format::kSvdag}, {1e6 + 0.3, -2e5, 7}, 1.7);
  TempDir tmp;
  export_symvox(ours[0], tmp / "f.svdag", SymvoxFormat::kSvdag);
  const auto imp = import_symvox(tmp / "f.svdag", SymvoxFormat::kSvdag, {Format::kSvdag});
  EXPECT_NEAR(imp.structures[0].info().grid.origin[0], 1e6 + 0.3, 0.2);
  EXPECT_NEAR(imp.structures[0].info().grid.size, 1.7, 1e-6);
  EXPECT_EQ(codes_of(imp.structures[0]), codes_of(ours[0]));
  GridSpec huge = ours[0].info().grid;
  huge.origin[1] = 1e300;
  StructureRequest req;
  req.formats = {Format::kSvdag};
  Reducer red(reduce_options_for(req, 4));
  red.consume(test::to_bricks(test::make_grid(GridKind::kSphereShell, 4, 0)));
  EXPECT_THROW(symvox_svdag_bytes(*red.finish().plain, huge), LimitError);
}

TEST(SymvoxFiles, FormatFromTheExtension) {
  EXPECT_EQ(symvox_format_for_path("a/b.SVDAG"), SymvoxFormat::kSvdag);
  EXPECT_EQ(symvox_format_for_path("b.ussvdag"), SymvoxFormat::kUssvdag);
  EXPECT_EQ(symvox_format_for_path("b.ssvdag"), SymvoxFormat::kSsvdag);
  EXPECT_EQ(symvox_format_for_path("b.ssv"), std::nullopt);
  EXPECT_EQ(symvox_format_for_path("svdag"), std::nullopt);
}

}  // namespace
}  // namespace ssv
