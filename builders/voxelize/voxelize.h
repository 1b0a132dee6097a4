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

// log2 of the chunk side at `levels`: 128 from 1K^3 on, 64 below (where 128 would leave
// too few chunks to share between threads). Against 64^3 chunks, 128^3 bin each triangle
// to fewer chunks, so fewer triangle setups, and the chunk table (16 bytes per non-empty
// chunk) is a quarter: conference at 512K^3 has as many 64^3 chunks as voxels at 8K^3,
// 226 M (3.6 GB), and 56 M 128^3 ones. One thread, same stream, loaded machine:
// conference 4K^3 0.78-0.86 s -> 0.61-0.67 s, 32K^3 15.4 s -> 11.8-13.2 s.
constexpr int kLargeChunkLevels = 10;
int voxelize_chunk_bits(int levels);

// voxelize() with the chunk side forced to 2^chunk_bits (2..7, capped at the grid): the
// voxels and their order never depend on it (tests).
VoxelizeStats voxelize_with_chunk_bits(const TriangleSoup& soup, const GridSpec& grid, int threads, int chunk_bits,
                                       const BrickSink& sink, VoxelizeProgress* progress = nullptr);

// The triangle's vertices in grid space: voxel (i,j,k) is the cube [i,i+1]x[j,j+1]x[k,k+1].
struct GridTriangle {
  double v[3][3];
};
GridTriangle to_grid_space(const TriangleSoup& soup, size_t triangle, const GridSpec& grid);

// Separating-axis test (13 axes) of a triangle against the closed voxel cube at
// integer corner (x,y,z), in double precision. The predicate the voxelizer computes.
bool triangle_overlaps_voxel(const GridTriangle& t, int64_t x, int64_t y, int64_t z);

}  // namespace ssv
