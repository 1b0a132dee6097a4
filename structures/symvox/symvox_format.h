#pragma once
// The SSVDAG authors' own files (SymVox v0.1: RvanderLaan/SVDAG-Compression a74a219,
// src/symvox/encoded_{svdag,ussvdag,ssvdag}.cpp), read and written independently of our
// layouts. docs/symvox-formats.md is the full description with its sources. Their code
// writes raw x86 memory, so every field is little-endian.
//
//   .svdag / .ussvdag                        .ssvdag
//   off  size  field                         off  size  field
//     0    12  bbox min x,y,z (float32)        0    12  bbox min x,y,z (float32)
//    12    12  bbox max x,y,z (float32)       12    12  bbox max x,y,z (float32)
//    24     4  root side (float32)            24     4  root side (float32)
//    28     4  levels L (u32)                 28     4  levels L (u32, >= 3)
//    32     4  nodes N (u32)                  32     4  nodes N (u32)
//    36     4  first leaf word F (u32)        36     4  I, inner half-words (u32)
//    40     4  W, node words (u32)            40    2I  inner nodes (u16 each)
//    44    4W  node words (u32)               ..     4  B, leaf bytes (u32, 8 per leaf)
//                                             ..     B  leaves (64 bits each)
//                                             ..     4  K = L-2 (u32)
//                                             ..    4K  level offsets (u32, half-words)
//
// The root cube is centred on the bbox centre with side `root side`; 2^L voxels a side.
// Child slot in their files: c = 4x + 2y + z (x the high bit); ours is x | y<<1 | z<<2.
// A mirror flag (mx,my,mz) on a pointer reflects the child's subtree about its centre;
// flags compose by XOR down a path, as our tags do.
//
// SVDAG / USSVDAG, levels 0..L-2 (words 0..F-1), then one word per 2^3 grid (level L-1):
//   header  31..24 mz of slot c at bit 24+c | 23..16 my at 16+c | 15..8 mx at 8+c
//           (all zero in .svdag and in grids) | 7..0 child mask (grid: voxel mask, bit c)
//   then per present child, slot 7 first: the child's absolute word index (u32).
//   N counts every node (.svdag) or every node but the root (.ussvdag).
//
// SSVDAG inner node, levels 0..L-3, at half-word levelOffsets[l] + offset:
//   header (u16): bits 2c+1..2c of slot c: 00 absent, 01 16-bit pointer, 1X 32-bit
//                 pointer whose address bit 29 is X
//   then per present child, slot 7 first:
//     16-bit:   15 mz | 14 my | 13 mx | 12..0 address
//     32-bit:   first half-word 15 mz | 14 my | 13 mx | 12..0 address bits 28..16,
//               second half-word address bits 15..0
//   address: the child's half-word offset inside its level, or at level L-2 a leaf index.
// SSVDAG leaf (level L-2, the 4^3 brick): u64 little-endian, voxel (x,y,z) in 0..3 of the
// brick at bit 16x + 4y + z. N counts every node of levels 1..L-1 (2^3 grids included,
// though the file stores them inside the leaves).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "builders/reduce/dag.h"
#include "builders/voxelize/voxelize.h"
#include "structures/structure.h"

namespace ssv {

enum class SymvoxFormat : uint8_t { kSvdag, kUssvdag, kSsvdag };
const char* symvox_name(SymvoxFormat f);  // "svdag", "ussvdag", "ssvdag" (= the file extension)
std::optional<SymvoxFormat> parse_symvox_format(const std::string& name);
// From the file extension, case-insensitive.
std::optional<SymvoxFormat> symvox_format_for_path(const std::filesystem::path& p);
// Our structure of the same name.
Format symvox_native_format(SymvoxFormat f);

struct SymvoxHeader {
  std::array<float, 3> bbox_min{}, bbox_max{};
  float root_side = 0;
  uint32_t levels = 0;
  uint32_t nodes = 0;  // as their builder counts (see above)
  // The root cube: centred on the bbox centre, side root_side.
  GridSpec grid() const;
  // The header of a cube written by us: the bbox is the root cube itself.
  static SymvoxHeader for_grid(const GridSpec& g, uint32_t nodes);
};

// A file's graph in our conventions (slots, tags, Brick::bits), after full validation.
// `inner` holds levels 0..L-2 (svdag, ussvdag) or 0..L-3 (ssvdag) as records of the
// reduced graph (builders/reduce/dag.h): header mask | tag of slot s at 8+3s, then the
// child ids in the level below, in slot order. The last inner level points into `grids`
// (2^3 voxel masks of level L-1) or `bricks` (4^3 leaves of level L-2).
struct SymvoxGraph {
  SymvoxFormat format = SymvoxFormat::kSvdag;
  SymvoxHeader header;
  std::vector<DagLevel> inner;
  std::vector<uint8_t> grids;
  std::vector<uint64_t> bricks;
  // Nodes per level as stored in the file: L levels, or L-1 for ssvdag (whose 2^3 grids
  // are not nodes of the file).
  std::vector<uint64_t> nodes_per_level() const;
  uint64_t file_bytes = 0;  // the node data bytes their builder reports (no header)
};

// Bit-level helpers shared by the reader, the writer and the tests.
// Their slot <-> ours: swap the x and z bits (an involution).
constexpr unsigned symvox_slot(unsigned s) { return (s & 2u) | (s >> 2 & 1u) | (s << 2 & 4u); }
// A child mask or 2^3 voxel mask, their bit order <-> ours.
constexpr uint8_t symvox_mask(uint8_t m) {
  uint8_t r = 0;
  for (unsigned s = 0; s < 8; ++s)
    if (m >> s & 1u) r |= uint8_t(1u << symvox_slot(s));
  return r;
}
// A 4^3 brick: Brick::bits layout <-> their leaf word (bit 16x + 4y + z).
uint64_t symvox_leaf_from_brick(uint64_t bits);
uint64_t brick_from_symvox_leaf(uint64_t leaf);

// Parses and validates a whole file. Throws FormatError naming `name` and what is wrong
// (truncated, counts that do not fit the file, pointers outside their level, unreferenced
// or empty nodes, header fields out of range); allocation follows the bytes present.
SymvoxGraph parse_symvox(std::span<const uint8_t> bytes, SymvoxFormat f, const std::string& name);
SymvoxGraph read_symvox(const std::filesystem::path& path, SymvoxFormat f);

// Streams the graph's voxels as bricks in Morton order (the voxelizer's order).
void decode_symvox(const SymvoxGraph& g, const BrickSink& sink);

// Their layouts of our graphs. The graph kind fixes what the format can hold: a PlainDag
// makes a .svdag, a SymDag a .ussvdag or .ssvdag. Throws LimitError where a count or an
// address does not fit their field widths (32-bit words, 30-bit SSVDAG addresses).
std::vector<uint8_t> symvox_svdag_bytes(const PlainDag& dag, const GridSpec& grid);
std::vector<uint8_t> symvox_ussvdag_bytes(const SymDag& dag, const GridSpec& grid);
std::vector<uint8_t> symvox_ssvdag_bytes(const SymDag& dag, const GridSpec& grid);

// ssvdag import: their file -> our structure `to` (voxels, grid and levels as stored).
struct SymvoxImport {
  SymvoxGraph graph;  // what the file held
  std::vector<Structure> structures;
};
SymvoxImport import_symvox(const std::filesystem::path& path, SymvoxFormat from, const std::vector<Format>& to,
                           Matching matching = Matching::kExact, const EncodeOptions& encode = {});

// ssvdag export: our structure -> their file, reduced again to the graph kind `to` needs.
// `matching` applies to ussvdag/ssvdag. Returns the file's node data bytes.
uint64_t export_symvox(const Structure& s, const std::filesystem::path& path, SymvoxFormat to,
                       Matching matching = Matching::kExact);

}  // namespace ssv
