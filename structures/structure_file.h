#pragma once
// The versioned structure file, one per structure. Little-endian throughout:
//
//   offset  size  field
//        0     8  magic "SSVDAGS\0"
//        8     4  version (1)
//       12     4  format (structures/structure.h: 1 svo .. 5 ssvdag, 6 psvo)
//       16     4  levels L
//       20     4  flags: bits 0-1 matching, bit 2 ordering (1 = refs-per-word),
//                 bit 3 pointer compaction on, bit 4 2^3 leaves (DAG formats;
//                 0 = 4^3 bricks, what files written before the option hold)
//       24    32  world transform of the root cube: origin x, y, z, side (double)
//       56     8  non-empty voxels
//       64     8  node data bytes (the figure reported as bytes / MiB)
//       72     8  W, number of 32-bit buffer words
//       80   8*L  nodes per level of the construction graph
//   80+8L    4*W  the buffer, as its layout header describes
//      end     8  checksum: FNV-1a 64 of every byte before it
//
// Loading checks size, magic, version, format, levels, checksum, then the structure
// itself (validate_structure), and throws FormatError naming the file on any failure.
#include <filesystem>

#include "structures/structure.h"

namespace ssv {

inline constexpr uint32_t kStructureFileVersion = 1;

// The file name a format gets inside a build directory: "<format>.ssv".
std::string structure_file_name(Format f);

// Streams the buffer: a streamed SVO goes from its spill or source file to this one.
void write_structure(const std::filesystem::path& path, const Structure& s);

struct LoadOptions {
  // An SVO file larger than this is streamed (Structure::streamed()): checked and decoded
  // through per-level buffers, never read whole. The DAG formats are always held.
  uint64_t stream_svo_above = uint64_t(256) << 20;
};
Structure load_structure(const std::filesystem::path& path, const LoadOptions& opt = {});

// FNV-1a 64 over bytes; also the build's content hash of a structure.
uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xCBF29CE484222325ull);
// A 64-bit hash as the 16 lowercase hex digits every record uses.
std::string hex64(uint64_t v);
// fnv1a64 of a structure's buffer (the build records' content_hash), streamed.
uint64_t content_hash(const Structure& s);

}  // namespace ssv
