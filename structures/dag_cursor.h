#pragma once
// The brick cursor of every DAG layout, templated on a format interface (the duck-typed
// traits of structures/format_traits.h): a structure registers
// `open_dag_cursor<ItsFormat>` as its cursor.
#include <memory>
#include <vector>

#include "builders/reduce/symmetry.h"
#include "structures/common/layout_shim.h"
#include "structures/brick_cursor.h"

namespace ssv {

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

template <class F>
std::unique_ptr<BrickCursor> open_dag_cursor(const Structure& s) {
  return std::make_unique<DagCursor<F>>(s);
}

}  // namespace ssv
