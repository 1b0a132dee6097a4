#include "raytrace/image/png_write.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace ssv {
namespace {

constexpr size_t kBpp = 3;                    // bytes per pixel, RGB8
constexpr size_t kMaxIdatChunk = size_t(1) << 20;

// Writes into a buffer sized up front (vector::insert here trips a GCC 12 false
// -Wstringop-overflow).
struct Out {
  std::vector<std::uint8_t> bytes;
  size_t at = 0;
  void u32(std::uint32_t v) {
    bytes[at++] = std::uint8_t(v >> 24);
    bytes[at++] = std::uint8_t(v >> 16);
    bytes[at++] = std::uint8_t(v >> 8);
    bytes[at++] = std::uint8_t(v);
  }
  void raw(const void* p, size_t n) {
    if (n) std::memcpy(bytes.data() + at, p, n);
    at += n;
  }
  void chunk(const char type[4], const std::uint8_t* data, size_t size) {
    u32(std::uint32_t(size));
    const size_t type_at = at;
    raw(type, 4);
    raw(data, size);
    // The CRC covers the type and the data, not the length.
    u32(std::uint32_t(crc32_z(crc32(0L, Z_NULL, 0), bytes.data() + type_at, 4 + size)));
  }
};

std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return std::uint8_t(a);
  if (pb <= pc) return std::uint8_t(b);
  return std::uint8_t(c);
}

// Filters row `cur` (previous row `prev`, null for the first) with filter type f into out.
void filter_row(int f, const std::uint8_t* cur, const std::uint8_t* prev, size_t n, std::uint8_t* out) {
  for (size_t i = 0; i < n; ++i) {
    const int a = i >= kBpp ? cur[i - kBpp] : 0;
    const int b = prev ? prev[i] : 0;
    const int c = (prev && i >= kBpp) ? prev[i - kBpp] : 0;
    int pred = 0;
    switch (f) {
      case 0: pred = 0; break;
      case 1: pred = a; break;
      case 2: pred = b; break;
      case 3: pred = (a + b) / 2; break;
      default: pred = paeth(a, b, c); break;
    }
    out[i] = std::uint8_t(cur[i] - pred);
  }
}

std::uint64_t cost(const std::uint8_t* row, size_t n) {
  std::uint64_t s = 0;
  for (size_t i = 0; i < n; ++i) s += std::uint64_t(std::abs(int(std::int8_t(row[i]))));
  return s;
}

}  // namespace

std::vector<std::uint8_t> encode_png_rgb8(std::uint32_t width, std::uint32_t height, std::span<const std::uint8_t> rgb,
                                          int level) {
  constexpr std::uint32_t kMaxDim = 0x7fffffffu;
  if (width == 0 || height == 0 || width > kMaxDim || height > kMaxDim)
    throw UsageError("PNG of " + std::to_string(width) + "x" + std::to_string(height) +
                     ": each dimension must be 1 to 2^31-1");
  const size_t row = size_t(width) * kBpp;
  if (rgb.size() != row * height)
    throw UsageError("PNG of " + std::to_string(width) + "x" + std::to_string(height) + " needs " +
                     std::to_string(row * height) + " RGB bytes, got " + std::to_string(rgb.size()));
  if (level < 0 || level > 9) throw UsageError("PNG compression level " + std::to_string(level) + ": expected 0 to 9");

  // Filtered scanlines: one filter-type byte then the row.
  std::vector<std::uint8_t> raw((row + 1) * height);
  std::vector<std::uint8_t> trial(row);
  for (size_t y = 0; y < height; ++y) {
    const std::uint8_t* cur = rgb.data() + y * row;
    const std::uint8_t* prev = y ? cur - row : nullptr;
    std::uint8_t* dst = raw.data() + y * (row + 1);
    int best = 0;
    std::uint64_t best_cost = ~std::uint64_t(0);
    for (int f = 0; f < 5; ++f) {
      filter_row(f, cur, prev, row, trial.data());
      const std::uint64_t c = cost(trial.data(), row);
      if (c < best_cost) {
        best_cost = c;
        best = f;
        std::copy(trial.begin(), trial.end(), dst + 1);
      }
    }
    dst[0] = std::uint8_t(best);
  }

  uLongf zsize = compressBound(uLong(raw.size()));
  std::vector<std::uint8_t> z(zsize);
  const int zr = compress2(z.data(), &zsize, raw.data(), uLong(raw.size()), level);
  if (zr != Z_OK) throw Error("PNG: zlib compress2 failed (" + std::to_string(zr) + ")");
  z.resize(zsize);

  const size_t idat_chunks = (z.size() + kMaxIdatChunk - 1) / kMaxIdatChunk;
  Out out;
  out.bytes.resize(8 + (12 + 13) + 12 * idat_chunks + z.size() + 12);
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.raw(signature, 8);
  std::uint8_t ihdr[13];
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = std::uint8_t(width >> (24 - 8 * i));
    ihdr[4 + i] = std::uint8_t(height >> (24 - 8 * i));
  }
  ihdr[8] = 8;   // bit depth
  ihdr[9] = 2;   // colour type: truecolour
  ihdr[10] = 0;  // compression: deflate
  ihdr[11] = 0;  // filter method 0
  ihdr[12] = 0;  // no interlace
  out.chunk("IHDR", ihdr, sizeof ihdr);
  for (size_t at = 0; at < z.size(); at += kMaxIdatChunk)
    out.chunk("IDAT", z.data() + at, std::min(kMaxIdatChunk, z.size() - at));
  out.chunk("IEND", nullptr, 0);
  return std::move(out.bytes);
}

void write_png(const std::filesystem::path& path, std::uint32_t width, std::uint32_t height,
               std::span<const std::uint8_t> rgb, int level) {
  const std::vector<std::uint8_t> png = encode_png_rgb8(width, height, rgb, level);
  write_file_atomic(path, std::span<const char>(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace ssv
