#pragma once
// A minimal PNG writer for 8-bit RGB images: IHDR, IDAT (zlib deflate, split into chunks
// of at most 1 MiB), IEND; every row filtered with the filter type that minimises the
// sum of absolute byte values (the usual heuristic). Rows are top to bottom, 3 bytes per
// pixel, no padding.
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace ssv {

// The PNG file's bytes. Throws UsageError when rgb.size() != width * height * 3 or a
// dimension is 0 or over 2^31 - 1. level: zlib level 0 (store) to 9.
std::vector<std::uint8_t> encode_png_rgb8(std::uint32_t width, std::uint32_t height, std::span<const std::uint8_t> rgb,
                                          int level = 6);

// Encodes and writes atomically (common/atomic_file.h): a reader never sees a partial
// file and a failure leaves nothing behind. Throws ssv::Error on I/O failure.
void write_png(const std::filesystem::path& path, std::uint32_t width, std::uint32_t height,
               std::span<const std::uint8_t> rgb, int level = 6);

}  // namespace ssv
