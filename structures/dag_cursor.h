#pragma once
// The brick cursor of every DAG layout, templated on a format interface (the duck-typed
// traits of structures/format_traits.h): a structure registers
// `open_dag_cursor<ItsFormat>` as its cursor.
#include <memory>
#include <vector>

#include "structures/brick_cursor.h"
#include "structures/common/layout_shim.h"
#include "structures/format_traits.h"

namespace ssv {

// Depth-first walk in Morton order, resumable between batches. The state is the composed
// transform of the path (FormatTransforms<F>): actual slot a of a node is its stored slot
// T::slot(state, a), and entering a child composes the pointer's tag into the state.
template <class F>
class DagCursor final : public BrickCursor {
  using T = FormatTransforms<F>;

 public:
  explicit DagCursor(const Structure& s) : b_{s.words().data()}, leaf_(s.info().levels - 2) {
    const ssv_uint root = F::root(b_), state = T::compose(0, F::root_tag(b_));
    if (leaf_ == 0) {
      root_brick_ = true;
      return;
    }
    stack_.reserve(size_t(leaf_));
    stack_.push_back({root, F::child_mask(b_, 0, root), state, 0, 0});
  }

  size_t next(std::span<Brick> out) override {
    size_t n = 0;
    if (root_brick_ && !out.empty()) {
      root_brick_ = false;
      out[n++] = {0, T::brick(b_, F::root(b_), T::compose(0, F::root_tag(b_)))};
    }
    while (n < out.size() && !stack_.empty()) {
      Frame& f = stack_.back();
      const ssv_uint level = ssv_uint(stack_.size() - 1);
      if (f.next == 8) {
        stack_.pop_back();
        continue;
      }
      const unsigned a = f.next++;
      const unsigned slot = T::slot(f.state, a);
      if (!(f.mask >> slot & 1u)) continue;
      ssv_uint tag = 0;
      const ssv_uint child = F::child(b_, level, f.node, slot, tag);
      const unsigned state = T::compose(f.state, tag);
      const uint64_t prefix = f.prefix << 3 | a;
      if (int(level) + 1 == leaf_)
        out[n++] = {prefix, T::brick(b_, child, state)};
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
