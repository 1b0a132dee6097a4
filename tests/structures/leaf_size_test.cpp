// The leaf size of every DAG layout (2^3 grids as nodes of their own, or 4^3 bricks):
// both decode to the same voxels from the same graph, the bytes follow the accounting
// each one documents, the file records which one it holds, and the defaults are the paper's.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure_file.h"
#include "tests/test_formats.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using test::GridKind;

// Every registered format with a leaf-size option.
const std::vector<Format> kDagFormats = test::leaf_sized_formats();

struct Encoded {
  Reducer::Result graphs;
  std::vector<Structure> structures;
  std::vector<uint64_t> codes;
};

Encoded encode(const std::vector<uint64_t>& codes, int levels, Format f, std::optional<LeafSize> leaf,
               Matching m = Matching::kExact) {
  StructureRequest req;
  req.formats = {f};
  req.matching = m;
  req.encode.leaf = leaf;
  test::Reduced x = test::reduce_codes(codes, levels, req);
  Encoded e{std::move(x.r), {}, test::to_codes(test::to_bricks(codes))};
  e.structures = encode_all(e.graphs, x.in, req);
  return e;
}

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

const DagCommon& graph_of(const Encoded& e, Format f) {
  switch (format_entry(f).graph) {
    case SourceGraph::kTree: return *e.graphs.tree;
    case SourceGraph::kReflective: return *e.graphs.sym;
    default: return *e.graphs.plain;
  }
}

TEST(LeafSize, DefaultsFollowThePaper) {
  EXPECT_EQ(default_leaf_size(Format::kSvdag), LeafSize::k2);
  EXPECT_EQ(default_leaf_size(Format::kUssvdag), LeafSize::k2);
  EXPECT_EQ(default_leaf_size(Format::kPointerSvo), LeafSize::k2);
  EXPECT_EQ(default_leaf_size(Format::kEsvdag), LeafSize::k4);
  EXPECT_EQ(default_leaf_size(Format::kSsvdag), LeafSize::k4);
  const auto codes = test::make_grid(GridKind::kSphereShell, 5, 1);
  for (Format f : kDagFormats) EXPECT_EQ(encode(codes, 5, f, std::nullopt).structures[0].info().leaf, default_leaf_size(f));
}

TEST(LeafSize, BothSizesDecodeToTheSameVoxelsWithTheSameNodes) {
  int cases = 0;
  for (Format f : kDagFormats)
    for (GridKind k : {GridKind::kRandomSparse, GridKind::kRandomDense, GridKind::kSphereShell, GridKind::kRepeatedMirrored})
      for (int levels : {2, 3, 5, 6})
        for (Matching m : {Matching::kExact, Matching::kPaper}) {
          const auto codes = test::make_grid(k, levels, 40 + levels);
          const auto two = encode(codes, levels, f, LeafSize::k2, m);
          const auto four = encode(codes, levels, f, LeafSize::k4, m);
          const Structure &s2 = two.structures[0], &s4 = four.structures[0];
          EXPECT_EQ(decoded(s2), two.codes) << format_name(f) << " kind " << int(k) << " L" << levels;
          EXPECT_EQ(decoded(s4), four.codes) << format_name(f) << " kind " << int(k) << " L" << levels;
          EXPECT_EQ(s2.info().nodes_per_level, s4.info().nodes_per_level);
          ++cases;
        }
  EXPECT_EQ(cases, int(kDagFormats.size()) * 4 * 4 * 2);
}

// The authors' accounting of SVDAG/USSVDAG: one 32-bit word per node (its header, or a
// 2^3 grid's mask) and one per child pointer, counted here from the graph itself.
TEST(LeafSize, SvdagLayoutBytesAreFourPerNodeAndPointer) {
  for (Format f : {Format::kSvdag, Format::kUssvdag, Format::kPointerSvo}) {
    const auto e = encode(test::make_grid(GridKind::kRepeatedMirrored, 6, 7), 6, f, LeafSize::k2);
    const DagCommon& g = graph_of(e, f);
    uint64_t nodes = 0, pointers = 0;
    for (int l = 0; l < g.levels(); ++l) {
      nodes += g.level(l).size();
      if (l + 1 < g.levels())
        for (uint32_t id = 0; id < g.level(l).size(); ++id) pointers += unsigned(std::popcount(g.level(l).mask(id)));
    }
    EXPECT_EQ(e.structures[0].info().data_bytes, 4 * (nodes + pointers)) << format_name(f);
    EXPECT_EQ(e.structures[0].info().nodes(), nodes);
  }
}

// The compact layout with 2^3 leaves: inner nodes down to level L-2 (header plus short or
// long pointers), then one half-word per grid.
TEST(LeafSize, CompactLayoutBytesCountHalfWordGrids) {
  for (Format f : {Format::kEsvdag, Format::kSsvdag}) {
    const auto e = encode(test::make_grid(GridKind::kSphereShell, 6, 3), 6, f, LeafSize::k2);
    const DagCommon& g = graph_of(e, f);
    const int L = g.levels();
    uint64_t halves = 0;
    for (int l = 0; l + 1 < L; ++l)
      for (uint32_t id = 0; id < g.level(l).size(); ++id)
        halves += 1 + unsigned(std::popcount(g.level(l).mask(id)));  // all short: levels are tiny here
    halves += g.level(L - 1).size();
    EXPECT_EQ(e.structures[0].info().data_bytes, 2 * halves) << format_name(f);
  }
}

TEST(LeafSize, TheFileRecordsItAndTheBufferMustAgree) {
  const auto dir = std::filesystem::temp_directory_path() / "ssvdag_leaf_size_test";
  std::filesystem::create_directories(dir);
  const auto codes = test::make_grid(GridKind::kRandomSparse, 5, 2);
  for (Format f : kDagFormats)
    for (LeafSize leaf : {LeafSize::k2, LeafSize::k4}) {
      const auto e = encode(codes, 5, f, leaf);
      const auto path = dir / (std::string(format_name(f)) + std::to_string(leaf_side(leaf)) + ".ssv");
      write_structure(path, e.structures[0]);
      const Structure back = load_structure(path);
      EXPECT_EQ(back.info().leaf, leaf);
      EXPECT_EQ(decoded(back), e.codes);
      // Flip the header's leaf bit and recompute the checksum: the buffer's own flag then
      // disagrees, which validation must catch behind the checksum.
      std::string bytes;
      {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
      }
      bytes[20] = char(bytes[20] ^ 16);
      const uint64_t sum = fnv1a64(bytes.data(), bytes.size() - 8);
      std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
      {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
      }
      EXPECT_THROW(load_structure(path), FormatError) << format_name(f) << " leaf " << leaf_side(leaf);
    }
  std::filesystem::remove_all(dir);
}

TEST(LeafSize, ParsesOnlyTwoAndFour) {
  EXPECT_EQ(parse_leaf_size("2"), LeafSize::k2);
  EXPECT_EQ(parse_leaf_size("4"), LeafSize::k4);
  EXPECT_FALSE(parse_leaf_size("8"));
  EXPECT_FALSE(parse_leaf_size("paper"));
}

}  // namespace
}  // namespace ssv
