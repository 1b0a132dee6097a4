#include "structures/brick_cursor.h"

#include <bit>

#include "builders/reduce/symmetry.h"
#include "common/errors.h"
#include "structures/format_traits.h"
#include "structures/svo/svo_stream.h"

namespace ssv {
namespace {

// Depth-first walk in Morton order, resumable between batches. The state is the composed
// reflection of the path: actual slot a of a node is its stored slot a ^ state, and
// entering a child XORs the pointer's tag into the state.
template <class F>
class DagCursor final : public BrickCursor {
 public:
  explicit DagCursor(const Structure& s) : b_{s.words().data()}, leaf_(s.info().levels - 2) {
    const ssv_uint root = F::root(b_);
    if (leaf_ == 0) {
      root_brick_ = true;
      return;
    }
    stack_.reserve(size_t(leaf_));
    stack_.push_back({root, F::child_mask(b_, 0, root), F::root_tag(b_), 0, 0});
  }

  size_t next(std::span<Brick> out) override {
    size_t n = 0;
    if (root_brick_ && !out.empty()) {
      root_brick_ = false;
      out[n++] = {0, sym::reflect64(F::leaf64(b_, F::root(b_)), F::root_tag(b_))};
    }
    while (n < out.size() && !stack_.empty()) {
      Frame& f = stack_.back();
      const ssv_uint level = ssv_uint(stack_.size() - 1);
      if (f.next == 8) {
        stack_.pop_back();
        continue;
      }
      const unsigned a = f.next++;
      const unsigned slot = a ^ f.state;
      if (!(f.mask >> slot & 1u)) continue;
      ssv_uint tag = 0;
      const ssv_uint child = F::child(b_, level, f.node, slot, tag);
      const unsigned state = f.state ^ tag;
      const uint64_t prefix = f.prefix << 3 | a;
      if (int(level) + 1 == leaf_)
        out[n++] = {prefix, sym::reflect64(F::leaf64(b_, child), state)};
      else
        stack_.push_back({child, F::child_mask(b_, level + 1, child), state, 0, prefix});
    }
    return n;
  }

 private:
  struct Frame {
    ssv_uint node, mask;
    unsigned state, next;
    uint64_t prefix;
  };
  ssv_buf_t b_;
  int leaf_;
  bool root_brick_ = false;
  std::vector<Frame> stack_;
};

unsigned popcount64(uint64_t bits) { return unsigned(std::popcount(bits)); }

}  // namespace

std::unique_ptr<BrickCursor> open_brick_cursor(const Structure& s) {
  switch (s.info().format) {
    case Format::kSvo: return open_svo_cursor(s);
    case Format::kSvdag:
    case Format::kPointerSvo: return std::make_unique<DagCursor<SvdagFormat>>(s);
    case Format::kUssvdag: return std::make_unique<DagCursor<UssvdagFormat>>(s);
    case Format::kEsvdag: return std::make_unique<DagCursor<EsvdagFormat>>(s);
    case Format::kSsvdag: return std::make_unique<DagCursor<SsvdagFormat>>(s);
  }
  throw FormatError("brick cursor: unknown format");
}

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
