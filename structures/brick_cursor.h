#pragma once
// Pull-based decoding: a cursor hands out a structure's bricks in Morton order (the
// voxelizer's order) a batch at a time, with an explicit stack over the layout-header
// functions (structures/format_traits.h), so two streams, or a cursor and the
// voxelizer's push sink, are compared in lockstep with memory independent of N^3.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/grid.h"
#include "structures/structure.h"

namespace ssv {

class BrickCursor {
 public:
  virtual ~BrickCursor() = default;
  // Fills the front of `out` with the next bricks; returns how many (0: the end).
  virtual size_t next(std::span<Brick> out) = 0;
};

// For a validated structure, which must outlive the cursor.
std::unique_ptr<BrickCursor> open_brick_cursor(const Structure& s);

// The lowest voxel where two brick streams differ, from the first pair of bricks that
// differ at the same position (null: that stream has ended), and which stream holds it.
struct VoxelDifference {
  uint64_t morton = 0;     // the voxel's Morton code
  bool in_first = false;   // in the first stream, not the second (else the reverse)
};
VoxelDifference first_voxel_difference(const Brick* first, const Brick* second);

// A pushed stream (the "first", e.g. the voxelizer's) against a cursor's (the "second"),
// batch by batch; it holds one batch of the cursor. After the first difference it only
// counts, so both voxel counts are exact.
class StreamComparer {
 public:
  explicit StreamComparer(std::unique_ptr<BrickCursor> second);
  void feed(std::span<const Brick> first);
  // Drains the cursor; once, after the last feed().
  void finish();
  const std::optional<VoxelDifference>& difference() const { return diff_; }
  uint64_t voxels_first() const { return voxels_first_; }
  uint64_t voxels_second() const { return voxels_second_; }

 private:
  const Brick* peek();  // the cursor's next brick, or null at its end
  std::unique_ptr<BrickCursor> second_;
  std::vector<Brick> buf_;
  size_t pos_ = 0, len_ = 0;
  bool ended_ = false;
  std::optional<VoxelDifference> diff_;
  uint64_t voxels_first_ = 0, voxels_second_ = 0;
};

struct Comparison {
  std::optional<VoxelDifference> difference;  // "first" is a
  uint64_t voxels_a = 0, voxels_b = 0;        // counted from the streams, not the headers
};
// Streams both structures; their levels must be equal (UsageError otherwise).
Comparison compare_structures(const Structure& a, const Structure& b);

}  // namespace ssv
