// Pull cursors and stream comparison over every format, and the streamed SVO: spilled
// while reducing, written and loaded through per-level readers, byte-identical to the
// held one.
#include "structures/brick_cursor.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/byte_levels.h"
#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure_file.h"
#include "structures/svo/svo_stream.h"
#include "tests/test_grids.h"
#include "tests/test_formats.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;
using test::GridKind;

std::vector<Structure> build(const std::vector<uint64_t>& codes, int levels, std::vector<Format> formats,
                             SpillOptions spill = {}) {
  StructureRequest req;
  req.formats = std::move(formats);
  ReduceOptions o = reduce_options_for(req, levels);
  o.svo_spill = spill;
  Reducer red(o);
  const auto bricks = test::to_bricks(codes);
  // Uneven batches: the spill must not depend on how the stream is cut.
  for (size_t i = 0; i < bricks.size(); i += 333)
    red.consume(std::span<const Brick>(bricks).subspan(i, std::min<size_t>(333, bricks.size() - i)));
  const auto r = red.finish();
  EncodeInput in;
  in.grid.levels = levels;
  in.grid.size = 1;
  in.voxels = r.svo.voxels;
  return encode_all(r, in, req);
}

std::vector<Brick> pull(const Structure& s, size_t batch) {
  const auto c = open_brick_cursor(s);
  std::vector<Brick> buf(batch), all;
  while (const size_t n = c->next(buf)) all.insert(all.end(), buf.begin(), buf.begin() + long(n));
  return all;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

class SvoStreaming : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_cursor_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(BrickCursor, YieldsExactlyTheVoxelsInAnyBatchSize) {
  for (int levels : {2, 3, 6}) {
    const auto codes = test::make_grid(GridKind::kRepeatedMirrored, levels, 11);
    const auto expect = test::to_bricks(codes);
    for (const Structure& s : build(codes, levels, test::all_formats()))
      for (size_t batch : {size_t(1), size_t(7), size_t(4096)})
        EXPECT_EQ(pull(s, batch), expect) << format_name(s.info().format) << " L" << levels << " batch " << batch;
  }
}

TEST(CompareStructures, EqualAcrossEveryPairOfFormats) {
  const auto codes = test::make_grid(GridKind::kSphereShell, 6, 0);
  const auto all = build(codes, 6, test::all_formats());
  for (const Structure& a : all)
    for (const Structure& b : all) {
      const Comparison c = compare_structures(a, b);
      EXPECT_FALSE(c.difference) << format_name(a.info().format) << " vs " << format_name(b.info().format);
      EXPECT_EQ(c.voxels_a, codes.size());
      EXPECT_EQ(c.voxels_b, codes.size());
    }
}

TEST(CompareStructures, NamesTheFirstDifferingVoxelAndBothCounts) {
  auto codes = test::make_grid(GridKind::kRandomSparse, 6, 5);
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  // Remove one voxel in the middle and add one beyond it: the removed one comes first.
  const uint64_t removed = codes[codes.size() / 2];
  auto other = codes;
  other.erase(other.begin() + long(codes.size() / 2));
  uint64_t added = removed + 1;
  while (std::binary_search(codes.begin(), codes.end(), added)) ++added;
  other.push_back(added);
  const auto a = build(codes, 6, {Format::kSsvdag, Format::kSvo});
  const auto b = build(other, 6, {Format::kSvdag, Format::kSvo});
  for (const Structure& x : a)
    for (const Structure& y : b) {
      const Comparison c = compare_structures(x, y);
      ASSERT_TRUE(c.difference);
      EXPECT_EQ(c.difference->morton, removed);
      EXPECT_TRUE(c.difference->in_first);
      EXPECT_EQ(c.voxels_a, codes.size());
      EXPECT_EQ(c.voxels_b, codes.size());  // one out, one in
      const Comparison r = compare_structures(y, x);
      ASSERT_TRUE(r.difference);
      EXPECT_EQ(r.difference->morton, removed);
      EXPECT_FALSE(r.difference->in_first);
    }
  // A stream that is a strict prefix of the other: the difference is past its end.
  auto shorter = codes;
  shorter.pop_back();
  const Comparison p = compare_structures(build(shorter, 6, {Format::kEsvdag})[0], a[0]);
  ASSERT_TRUE(p.difference);
  EXPECT_EQ(p.difference->morton, codes.back());
  EXPECT_FALSE(p.difference->in_first);
  EXPECT_EQ(p.voxels_a + 1, p.voxels_b);
  EXPECT_THROW(compare_structures(a[0], build(codes, 7, {Format::kSvo})[0]), UsageError);
}

TEST(LevelSpill, KeepsEveryByteInOrderAcrossChunks) {
  SpillOptions o;
  o.resident_bytes = 10;
  o.chunk_bytes = 4;
  LevelSpill spill(3, o);
  std::vector<std::vector<uint8_t>> expect(3);
  for (int i = 0; i < 100; ++i) {
    const int l = i % 7 == 0 ? 0 : i % 2 ? 1 : 2;
    spill.push(l, uint8_t(i + 1));
    expect[size_t(l)].push_back(uint8_t(i + 1));
  }
  const ByteLevels levels = std::move(spill).finish();
  EXPECT_FALSE(levels.resident());
  for (int l = 0; l < 3; ++l) {
    ByteLevelReader r(levels, l, 3);  // a buffer smaller than a chunk
    std::vector<uint8_t> got;
    while (r.remaining()) got.push_back(r.next());
    EXPECT_EQ(got, expect[size_t(l)]) << l;
    EXPECT_THROW(r.next(), FormatError);
  }
}

TEST_F(SvoStreaming, ReaderReachesOffsetsPast4GiB) {
  // A sparse file: the bytes sit beyond any 32-bit offset, where the SVO's large levels
  // start from 64K^3 on.
  const fs::path p = dir_ / "sparse";
  const uint64_t at = (uint64_t(1) << 32) + 12345;
  {
    std::ofstream f(p, std::ios::binary);
    f.seekp(std::streamoff(at));
    f.write("\x01\x02\x03\x04\x05", 5);
  }
  ByteLevels v;
  v.levels.push_back({{nullptr, FileHandle::open_read(p), at + 1, 3}});
  ByteLevelReader r(v, 0, 2);
  EXPECT_EQ(r.next(), 2);
  EXPECT_EQ(r.next(), 3);
  EXPECT_EQ(r.next(), 4);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(SvoCountWord, SaturatesAbove32Bits) {
  EXPECT_EQ(svo_count_word(5), 5u);
  EXPECT_EQ(svo_count_word(0xFFFFFFFEull), 0xFFFFFFFEu);
  EXPECT_EQ(svo_count_word(0xFFFFFFFFull), 0xFFFFFFFFu);
  EXPECT_EQ(svo_count_word((uint64_t(1) << 32) + 7), 0xFFFFFFFFu);
}

// The SVO spills in many chunks, is written from the spill files and loaded back as a
// stream: the file is byte for byte the held SVO's, and every path decodes the voxels.
TEST_F(SvoStreaming, StreamedSvoRoundTripsThroughSpillChunksAndFile) {
  const int levels = 7;
  const auto codes = test::make_grid(GridKind::kSphereShell, levels, 0);
  const auto expect = test::to_bricks(codes);
  SpillOptions spill;
  spill.resident_bytes = 0;
  spill.chunk_bytes = 64;
  spill.dir = dir_;
  const Structure streamed = build(codes, levels, {Format::kSvo}, spill)[0];
  const Structure held = build(codes, levels, {Format::kSvo})[0];
  ASSERT_TRUE(streamed.streamed());
  ASSERT_FALSE(held.streamed());
  // Several chunks on the largest levels.
  ASSERT_GT(streamed.streamed_levels()->size(levels - 1), 10 * spill.chunk_bytes);
  EXPECT_THROW(streamed.words(), LimitError);
  EXPECT_EQ(streamed.buffer_words(), held.buffer_words());
  EXPECT_EQ(content_hash(streamed), content_hash(held));
  EXPECT_EQ(pull(streamed, 100), expect);

  write_structure(dir_ / "streamed.ssv", streamed);
  write_structure(dir_ / "held.ssv", held);
  const std::string bytes = slurp(dir_ / "held.ssv");
  EXPECT_EQ(slurp(dir_ / "streamed.ssv"), bytes);

  LoadOptions stream_all;
  stream_all.stream_svo_above = 0;
  const Structure loaded = load_structure(dir_ / "streamed.ssv", stream_all);
  EXPECT_TRUE(loaded.streamed());
  EXPECT_EQ(loaded.info().nodes_per_level, held.info().nodes_per_level);
  EXPECT_EQ(pull(loaded, 4096), expect);
  std::vector<Brick> decoded;
  decode_bricks(loaded, [&](std::span<const Brick> b) { decoded.insert(decoded.end(), b.begin(), b.end()); });
  EXPECT_EQ(decoded, expect);
  EXPECT_FALSE(compare_structures(loaded, build(codes, levels, {Format::kSsvdag})[0]).difference);
  // From a streamed source to a new file, and back held: the same bytes again.
  write_structure(dir_ / "again.ssv", loaded);
  EXPECT_EQ(slurp(dir_ / "again.ssv"), bytes);
  const Structure back = load_structure(dir_ / "again.ssv");
  EXPECT_FALSE(back.streamed());
  EXPECT_TRUE(std::equal(back.words().begin(), back.words().end(), held.words().begin(), held.words().end()));
}

TEST_F(SvoStreaming, StreamedLoadRejectsCorruptionAndBadStreams) {
  const auto codes = test::make_grid(GridKind::kRandomSparse, 6, 3);
  const Structure held = build(codes, 6, {Format::kSvo})[0];
  const fs::path p = dir_ / "svo.ssv";
  write_structure(p, held);
  const std::string good = slurp(p);
  LoadOptions stream_all;
  stream_all.stream_svo_above = 0;
  auto spit = [&](const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; };
  // Flipped byte: the checksum names it.
  std::string bad = good;
  bad[good.size() / 2] ^= 0x10;
  spit(bad);
  try {
    load_structure(p, stream_all);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("svo.ssv"), std::string::npos) << e.what();
  }
  // An empty node in the last level with a valid checksum: validation, streamed, finds it.
  bad = good;
  size_t at = good.size() - 8 - 1;
  while (bad[at] == 0) --at;  // the last level's last byte, past the zero padding
  bad[at] = 0;
  const uint64_t sum = fnv1a64(bad.data(), bad.size() - 8);
  std::memcpy(bad.data() + bad.size() - 8, &sum, 8);
  spit(bad);
  EXPECT_THROW(load_structure(p, stream_all), FormatError);
  EXPECT_THROW(load_structure(p), FormatError);  // the held path agrees
  // Truncated: size no longer matches the header.
  spit(good.substr(0, good.size() - 5));
  EXPECT_THROW(load_structure(p, stream_all), FormatError);
}

}  // namespace
}  // namespace ssv
