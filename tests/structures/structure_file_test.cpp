#include "structures/structure_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "common/errors.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

std::vector<Structure> build_all(int levels) {
  StructureRequest req;
  Reducer red(reduce_options_for(req, levels));
  red.consume(test::to_bricks(test::make_grid(test::GridKind::kRepeatedMirrored, levels, 3)));
  const auto r = red.finish();
  EncodeInput in;
  in.grid.levels = levels;
  in.grid.origin = {-1, -2, -3};
  in.grid.size = 4;
  in.voxels = r.svo.voxels;
  return encode_all(r, in, req);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << s;
}

class StructureFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_file_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(StructureFile, RoundTripsEveryFormatExactly) {
  for (const Structure& s : build_all(6)) {
    const fs::path p = dir_ / structure_file_name(s.info().format);
    write_structure(p, s);
    const Structure t = load_structure(p);
    EXPECT_EQ(t.info().format, s.info().format);
    EXPECT_EQ(t.info().nodes_per_level, s.info().nodes_per_level);
    EXPECT_EQ(t.info().data_bytes, s.info().data_bytes);
    EXPECT_EQ(t.info().grid.origin, s.info().grid.origin);
    EXPECT_EQ(t.info().grid.size, s.info().grid.size);
    EXPECT_EQ(t.info().matching, s.info().matching);
    EXPECT_TRUE(std::equal(t.words().begin(), t.words().end(), s.words().begin(), s.words().end()));
    EXPECT_FALSE(fs::exists(p.string() + ".tmp." + std::to_string(::getpid())));
  }
}

TEST_F(StructureFile, RejectsTruncationAtEveryLength) {
  for (const Structure& s : build_all(5)) {
    const fs::path p = dir_ / "t.ssv";
    write_structure(p, s);
    const std::string full = slurp(p);
    for (size_t n : {size_t(0), size_t(7), size_t(40), size_t(80), full.size() / 2, full.size() - 9, full.size() - 1}) {
      spit(p, full.substr(0, n));
      EXPECT_THROW(load_structure(p), FormatError) << format_name(s.info().format) << " cut at " << n;
    }
    spit(p, full + "x");
    EXPECT_THROW(load_structure(p), FormatError);
  }
}

TEST_F(StructureFile, RejectsEveryFlippedByte) {
  const Structure s = build_all(5)[4];  // ssvdag
  const fs::path p = dir_ / "f.ssv";
  write_structure(p, s);
  const std::string full = slurp(p);
  for (size_t i = 0; i < full.size(); i += 13) {
    std::string bad = full;
    bad[i] ^= 0x5A;
    spit(p, bad);
    EXPECT_THROW(load_structure(p), FormatError) << "byte " << i;
  }
}

// A file whose checksum is right but whose pointers are wrong (a buggy writer, or a
// deliberate edit) must still be rejected by validation, never crash the decoder.
TEST_F(StructureFile, RejectsOutOfRangeOffsetsEvenWithAValidChecksum) {
  for (const Structure& s : build_all(6)) {
    if (s.info().format == Format::kSvo) continue;
    const fs::path p = dir_ / "o.ssv";
    write_structure(p, s);
    std::string bytes = slurp(p);
    const size_t words_at = 80 + 8 * size_t(s.info().levels);
    int rejected = 0, tried = 0;
    for (size_t w = 2; w < s.words().size(); w += 3) {
      std::string bad = bytes;
      uint32_t v;
      std::memcpy(&v, bad.data() + words_at + 4 * w, 4);
      v ^= 0x7FFF0000u | 0x1F;
      std::memcpy(bad.data() + words_at + 4 * w, &v, 4);
      const uint64_t sum = fnv1a64(bad.data(), bad.size() - 8);
      std::memcpy(bad.data() + bad.size() - 8, &sum, 8);
      spit(p, bad);
      ++tried;
      try {
        const Structure t = load_structure(p);
        // Accepted: it must then decode without reading out of bounds.
        uint64_t n = 0;
        decode_bricks(t, [&](std::span<const Brick> b) { n += b.size(); });
      } catch (const FormatError&) {
        ++rejected;
      }
    }
    EXPECT_GT(rejected, tried / 2) << format_name(s.info().format);
  }
}

TEST_F(StructureFile, NamesTheFileInErrors) {
  const fs::path p = dir_ / "missing.ssv";
  try {
    load_structure(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.ssv"), std::string::npos);
  }
  spit(dir_ / "junk.ssv", std::string(200, 'j'));
  try {
    load_structure(dir_ / "junk.ssv");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.ssv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("magic"), std::string::npos);
  }
}

}  // namespace
}  // namespace ssv
