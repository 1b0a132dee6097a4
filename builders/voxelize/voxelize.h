#pragma once
// Conservative surface voxelization of a triangle soup, streamed as 4^3 bricks in
// increasing Morton order. A voxel is set when its closed cube overlaps a triangle.
// Work and memory follow the occupied surface: triangles are binned to cubic chunks,
// each chunk is voxelized on its own (in parallel), and chunks are emitted in Morton
// order, so the consumer sees one globally sorted stream and nothing of size N^3 exists.
#include <cstdint>
#include <functional>
#include <span>

#include "builders/mesh/triangle_soup.h"
#include "common/grid.h"

namespace ssv {

struct VoxelizeStats {
  uint64_t voxels = 0;
  uint64_t bricks = 0;
  uint64_t chunks = 0;       // non-empty chunks processed
  uint64_t bin_entries = 0;  // (chunk, triangle) pairs after binning
};

// How far the emission is, updated on the sink's thread just before each chunk's bricks
// are sunk: the bin entries (chunk, triangle pairs) measure each chunk's work, so
// entries_done / entries_total is the share of the voxelization done.
struct VoxelizeProgress {
  uint64_t chunks_done = 0, chunks_total = 0;
  uint64_t entries_done = 0, entries_total = 0;
};

// Receives consecutive runs of bricks; across calls the codes strictly increase. Called
// on the thread that called voxelize().
using BrickSink = std::function<void(std::span<const Brick>)>;

// Deterministic: the same bricks, in the same order, for any thread count.
VoxelizeStats voxelize(const TriangleSoup& soup, const GridSpec& grid, int threads, const BrickSink& sink,
                       VoxelizeProgress* progress = nullptr);

// The triangle's vertices in grid space: voxel (i,j,k) is the cube [i,i+1]x[j,j+1]x[k,k+1].
struct GridTriangle {
  double v[3][3];
};
GridTriangle to_grid_space(const TriangleSoup& soup, size_t triangle, const GridSpec& grid);

// Separating-axis test (13 axes) of a triangle against the closed voxel cube at
// integer corner (x,y,z), in double precision. The predicate the voxelizer computes.
bool triangle_overlaps_voxel(const GridTriangle& t, int64_t x, int64_t y, int64_t z);

}  // namespace ssv
