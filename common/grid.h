#pragma once
// The voxel grid a scene is built at, and the brick stream the voxelizer emits.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace ssv {

// Deepest supported grid: 2^kMaxLevels voxels per axis (Morton codes fit in 63 bits).
inline constexpr int kMaxLevels = 20;
// Shallowest grid every format can encode: the root must be above the 4^3 leaf level.
inline constexpr int kMinLevels = 2;

// A cube of N^3 voxels, N = 2^levels, placed in world space. Voxel (i,j,k) covers
// [origin + i*size/N, origin + (i+1)*size/N) on each axis.
struct GridSpec {
  int levels = 0;
  std::array<double, 3> origin{};  // world position of the cube's minimum corner
  double size = 0;                 // world side length of the root cube
  uint64_t resolution() const { return uint64_t{1} << levels; }
  double voxel_size() const { return size / static_cast<double>(resolution()); }
};

// Where the root cube sits on the bounding box. Its side is the largest extent either
// way; which subtrees line up with the octree, and so how many a symmetry merges, depends
// on the placement, so comparisons with other tools are made on the same voxels.
enum class RootPlacement : uint8_t {
  kCentred,    // on the bounding-box centre: the SSVDAG authors' code (the default)
  kLowCorner,  // its min corner on the box's: cuda_voxelizer, the 2025 transform-aware DAG
};
const char* placement_name(RootPlacement p);  // "centred", "low-corner"
std::optional<RootPlacement> parse_placement(const std::string& name);

// The root cube of 2^levels voxels around a bounding box. Throws InputError on a zero
// extent.
GridSpec grid_for_bounds(const std::array<double, 3>& lo, const std::array<double, 3>& hi, int levels,
                         RootPlacement placement = RootPlacement::kCentred);

// A 4^3 brick of voxels: the unit the voxelizer streams and the compact formats store.
// `code` is the brick's Morton index (voxel Morton code >> 6); bit b of `bits` is the voxel
// whose local 6-bit Morton index is b (low 3 bits: voxel in its 2^3 leaf; high 3 bits:
// which 2^3 leaf of the brick, so byte s of `bits` is the 2^3 leaf in slot s).
struct Brick {
  uint64_t code = 0;
  uint64_t bits = 0;
  friend constexpr bool operator==(const Brick&, const Brick&) = default;
};
static_assert(sizeof(Brick) == 16, "bricks are hashed as raw bytes");

}  // namespace ssv
