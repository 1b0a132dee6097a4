// The PNG writer, checked by an independent reader written here: chunk layout and CRCs,
// IHDR fields, inflate, unfilter (all five filter types), pixels.
#include "raytrace/image/png_write.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

struct Decoded {
  std::uint32_t width = 0, height = 0;
  std::vector<std::string> chunks;  // types, in order
  std::vector<std::uint8_t> rgb;
};

Decoded decode(const std::string& file) {
  Decoded d;
  const auto* p = reinterpret_cast<const std::uint8_t*>(file.data());
  const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_GE(file.size(), 8u);
  EXPECT_EQ(std::memcmp(p, sig, 8), 0) << "bad signature";
  std::vector<std::uint8_t> idat;
  size_t at = 8;
  while (at + 12 <= file.size()) {
    const std::uint32_t len = be32(p + at);
    EXPECT_LE(at + 12 + len, file.size()) << "chunk runs past the end";
    if (at + 12 + len > file.size()) break;
    const std::string type(reinterpret_cast<const char*>(p + at + 4), 4);
    const std::uint32_t crc = be32(p + at + 8 + len);
    EXPECT_EQ(crc, std::uint32_t(crc32(crc32(0, Z_NULL, 0), p + at + 4, 4 + len))) << type << " CRC";
    d.chunks.push_back(type);
    const std::uint8_t* data = p + at + 8;
    if (type == "IHDR") {
      EXPECT_EQ(len, 13u);
      d.width = be32(data);
      d.height = be32(data + 4);
      EXPECT_EQ(data[8], 8) << "bit depth";
      EXPECT_EQ(data[9], 2) << "colour type RGB";
      EXPECT_EQ(data[10], 0);
      EXPECT_EQ(data[11], 0);
      EXPECT_EQ(data[12], 0) << "interlace";
    } else if (type == "IDAT") {
      idat.insert(idat.end(), data, data + len);
    } else if (type == "IEND") {
      EXPECT_EQ(len, 0u);
    }
    at += 12 + len;
  }
  EXPECT_EQ(at, file.size()) << "trailing bytes";
  const size_t row = size_t(d.width) * 3;
  std::vector<std::uint8_t> raw((row + 1) * d.height);
  uLongf raw_size = uLongf(raw.size());
  EXPECT_EQ(uncompress(raw.data(), &raw_size, idat.data(), uLong(idat.size())), Z_OK);
  EXPECT_EQ(raw_size, raw.size());
  d.rgb.resize(row * d.height);
  for (size_t y = 0; y < d.height; ++y) {
    const std::uint8_t f = raw[y * (row + 1)];
    EXPECT_LE(f, 4) << "filter type of row " << y;
    const std::uint8_t* src = raw.data() + y * (row + 1) + 1;
    std::uint8_t* cur = d.rgb.data() + y * row;
    const std::uint8_t* prev = y ? cur - row : nullptr;
    for (size_t i = 0; i < row; ++i) {
      const int a = i >= 3 ? cur[i - 3] : 0, b = prev ? prev[i] : 0, c = (prev && i >= 3) ? prev[i - 3] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      if (f == 2) pred = b;
      if (f == 3) pred = (a + b) >> 1;
      if (f == 4) {
        const int pp = a + b - c, pa = std::abs(pp - a), pb = std::abs(pp - b), pc = std::abs(pp - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      cur[i] = std::uint8_t(src[i] + pred);
    }
  }
  return d;
}

std::vector<std::uint8_t> gradient(std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> rgb(size_t(w) * h * 3);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      std::uint8_t* p = rgb.data() + (size_t(y) * w + x) * 3;
      p[0] = std::uint8_t(x * 255 / (w - 1));
      p[1] = std::uint8_t(y * 255 / (h - 1));
      p[2] = std::uint8_t((x ^ y) * 7);
    }
  return rgb;
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("ssvdag_png_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(PngWrite, GradientRoundTripsThroughAnIndependentDecoder) {
  const fs::path dir = temp_dir();
  const fs::path file = dir / "gradient.png";
  const std::uint32_t w = 37, h = 23;
  const std::vector<std::uint8_t> rgb = gradient(w, h);
  write_png(file, w, h, rgb);
  const Decoded d = decode(read_file(file));
  EXPECT_EQ(d.width, w);
  EXPECT_EQ(d.height, h);
  EXPECT_EQ(d.chunks, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  EXPECT_EQ(d.rgb, rgb);
  // Nothing but the file is left in the directory (no temporary).
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1u);
  // Overwriting works, and the result is the same bytes as the in-memory encoder.
  write_png(file, w, h, rgb);
  const std::vector<std::uint8_t> mem = encode_png_rgb8(w, h, rgb);
  EXPECT_EQ(read_file(file), std::string(mem.begin(), mem.end()));
  fs::remove_all(dir);
}

TEST(PngWrite, NoiseSpansSeveralIdatChunksAndEveryLevel) {
  const std::uint32_t w = 700, h = 600;  // ~1.26 MB of noise: more than one 1 MiB IDAT
  std::vector<std::uint8_t> rgb(size_t(w) * h * 3);
  std::mt19937 rng(42);
  for (auto& b : rgb) b = std::uint8_t(rng());
  const std::vector<std::uint8_t> png = encode_png_rgb8(w, h, rgb);
  const Decoded d = decode(std::string(png.begin(), png.end()));
  EXPECT_EQ(d.rgb, rgb);
  EXPECT_GE(std::count(d.chunks.begin(), d.chunks.end(), "IDAT"), 2);
  const std::vector<std::uint8_t> small = gradient(5, 4);
  for (int level : {0, 1, 9}) {
    const std::vector<std::uint8_t> p = encode_png_rgb8(5, 4, small, level);
    EXPECT_EQ(decode(std::string(p.begin(), p.end())).rgb, small) << "level " << level;
  }
  // One pixel, one row, one column.
  for (auto [ww, hh] : {std::pair{1u, 1u}, std::pair{9u, 1u}, std::pair{1u, 9u}}) {
    std::vector<std::uint8_t> px(size_t(ww) * hh * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = std::uint8_t(i * 37);
    const std::vector<std::uint8_t> p = encode_png_rgb8(ww, hh, px);
    EXPECT_EQ(decode(std::string(p.begin(), p.end())).rgb, px);
  }
}

TEST(PngWrite, BadArgumentsAndUnwritablePathsThrow) {
  const std::vector<std::uint8_t> rgb(12);
  EXPECT_THROW(encode_png_rgb8(2, 2, std::span(rgb).first(11)), UsageError);
  EXPECT_THROW(encode_png_rgb8(0, 2, rgb), UsageError);
  EXPECT_THROW(encode_png_rgb8(2, 2, rgb, 10), UsageError);
  EXPECT_NO_THROW(encode_png_rgb8(2, 2, rgb));
  const fs::path missing = temp_dir() / "no" / "such" / "dir" / "x.png";
  EXPECT_THROW(write_png(missing, 2, 2, rgb), Error);
  EXPECT_FALSE(fs::exists(missing));
  fs::remove_all(temp_dir());
}

}  // namespace
}  // namespace ssv
