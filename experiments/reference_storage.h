#pragma once
// Reference rows: the same voxel set stored the way a user might otherwise store it, to
// put the SVDAG/SSVDAG bits/voxel next to common practice.
//   - OpenVDB: a topology-only openvdb::MaskGrid written to a .vdb file with the library's
//     default settings (file size) and its in-memory size (Grid::memUsage()).
//   - The pointerless SVO byte stream (node data only) compressed with zstd.
// OpenVDB is included only by reference_storage.cpp, so this header stays light.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "builders/voxelize/voxelize.h"
#include "structures/structure.h"

namespace ssv {

// zstd level used when none is asked for: 19, the highest non-"ultra" level, recorded as
// svo_zstd_level. The ultra maximum (ZSTD_maxCLevel() = 22, zstd 1.5.4) was measured on
// the 4K^3 SVOs of the shipped meshes (19-36 MB of node data, 2-core machine): it took
// 5-17 s per scene (over ~10 s on two of the four) for 1-4% fewer bytes than level 19.
// Ask for it with ReferenceOptions::zstd_level = -1.
inline constexpr int kDefaultSvoZstdLevel = 19;

struct ReferenceOptions {
  // zstd level for the SVO bytes; 0 means kDefaultSvoZstdLevel, -1 means ZSTD_maxCLevel().
  int zstd_level = 0;
  // Also write the grid with compression off (io::COMPRESS_NONE) and record that size.
  bool openvdb_uncompressed = true;
  // Read the written file back and check that its topology equals the built grid.
  bool openvdb_read_back = true;
  // Collapse fully active 8^3 leaves (and whole internal nodes) into active tiles before
  // measuring, as openvdb::tools::prune would. Does not change the voxel set.
  bool openvdb_prune = true;
};

struct ReferenceStorage {
  uint64_t voxels = 0;
  int levels = 0;

  // OpenVDB MaskGrid (topology only).
  std::string openvdb_version;
  uint64_t openvdb_leaf_nodes = 0;
  uint64_t openvdb_active_tiles = 0;        // after pruning
  uint64_t openvdb_file_bytes = 0;          // default compression flags
  uint32_t openvdb_file_compression = 0;    // io::File::compression() used for the above
  uint64_t openvdb_file_uncompressed_bytes = 0;  // io::COMPRESS_NONE; 0 when not measured
  uint64_t openvdb_memory_bytes = 0;        // Grid::memUsage()
  double openvdb_file_bits_per_voxel = 0;
  double openvdb_file_uncompressed_bits_per_voxel = 0;
  double openvdb_memory_bits_per_voxel = 0;

  // Pointerless SVO node data, zstd-compressed (one frame).
  std::string zstd_version;
  uint64_t svo_bytes = 0;       // input: the SVO's data_bytes
  uint64_t svo_zstd_bytes = 0;
  int svo_zstd_level = 0;
  double svo_bits_per_voxel = 0;
  double svo_zstd_bits_per_voxel = 0;

  // Wall-clock seconds.
  double openvdb_build_s = 0;     // activating the voxels (and pruning)
  double openvdb_write_s = 0;     // default-compression write
  double openvdb_check_s = 0;     // active voxel iteration (+ read back)
  double svo_build_s = 0;         // reducing the brick stream to the SVO (0 when given)
  double svo_zstd_s = 0;          // compression
  double svo_unzstd_s = 0;        // decompression for the round-trip check

  // The record's "reference_storage" object (experiments/RECORD_FORMAT.md): its four
  // fields plus the byte counts, sizes, versions and timings above.
  nlohmann::json to_json() const;
};

// Produces the voxel set as a brick stream by calling the sink (any number of times, codes
// strictly increasing across calls), e.g. a voxelize() or decode_bricks() call.
using BrickProducer = std::function<void(const BrickSink&)>;

// One pass over the bricks builds the MaskGrid and the pointerless SVO, then measures
// both. `voxels` is the expected voxel count: the grid's active voxels are counted (and
// hashed) by iteration, and a count or voxel-set mismatch with the stream throws
// VerifyError, as does a failed read-back or zstd round trip. Bricks outside the 2^levels
// grid throw InputError. Temporary .vdb files go to tmpdir (created if missing) and are removed again.
ReferenceStorage measure_reference_storage(const BrickProducer& produce_bricks, uint64_t voxels, int levels,
                                           const std::filesystem::path& tmpdir,
                                           const ReferenceOptions& opt = {});

// The same from an encoded structure of any format: its decoded bricks give the grid, and
// an SVO structure is compressed as it is (another format is reduced to the SVO first).
ReferenceStorage reference_storage(const Structure& svo_or_any, const std::filesystem::path& tmpdir,
                                   const ReferenceOptions& opt = {});

// The zstd part alone: fills the svo_* and zstd_* fields. `svo` must have format svo.
void measure_svo_zstd(const Structure& svo, int level, ReferenceStorage& out);

}  // namespace ssv
