#include "structures/brick_cursor.h"

#include <bit>

#include "common/errors.h"
#include "structures/registry.h"

namespace ssv {
namespace {

unsigned popcount64(uint64_t bits) { return unsigned(std::popcount(bits)); }

}  // namespace

std::unique_ptr<BrickCursor> open_brick_cursor(const Structure& s) { return format_entry(s.info().format).open_cursor(s); }

VoxelDifference first_voxel_difference(const Brick* first, const Brick* second) {
  auto lowest = [](const Brick& b, uint64_t bits, bool in_first) {
    return VoxelDifference{b.code << 6 | unsigned(std::countr_zero(bits)), in_first};
  };
  if (!first) return lowest(*second, second->bits, false);
  if (!second || first->code < second->code) return lowest(*first, first->bits, true);
  if (second->code < first->code) return lowest(*second, second->bits, false);
  const uint64_t diff = first->bits ^ second->bits;
  const uint64_t low = diff & (~diff + 1);
  return lowest(*first, low, bool(first->bits & low));
}

StreamComparer::StreamComparer(std::unique_ptr<BrickCursor> second) : second_(std::move(second)), buf_(4096) {}

const Brick* StreamComparer::peek() {
  if (pos_ == len_ && !ended_) {
    len_ = second_->next(buf_);
    pos_ = 0;
    ended_ = len_ == 0;
  }
  return pos_ < len_ ? &buf_[pos_] : nullptr;
}

void StreamComparer::feed(std::span<const Brick> first) {
  for (const Brick& x : first) {
    voxels_first_ += popcount64(x.bits);
    if (diff_) continue;
    const Brick* y = peek();
    if (!y || !(*y == x)) {
      diff_ = first_voxel_difference(&x, y);
      continue;
    }
    voxels_second_ += popcount64(y->bits);
    ++pos_;
  }
}

void StreamComparer::finish() {
  if (!diff_)
    if (const Brick* y = peek()) diff_ = first_voxel_difference(nullptr, y);
  while (peek()) {
    for (; pos_ < len_; ++pos_) voxels_second_ += popcount64(buf_[pos_].bits);
  }
}

Comparison compare_structures(const Structure& a, const Structure& b) {
  if (a.info().levels != b.info().levels) throw UsageError("compare: the structures have different levels");
  StreamComparer cmp(open_brick_cursor(b));
  const auto ca = open_brick_cursor(a);
  std::vector<Brick> batch(4096);
  while (const size_t n = ca->next(batch)) cmp.feed(std::span<const Brick>(batch.data(), n));
  cmp.finish();
  return {cmp.difference(), cmp.voxels_first(), cmp.voxels_second()};
}

}  // namespace ssv
