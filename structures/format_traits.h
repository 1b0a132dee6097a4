#pragma once
// C++ adapters over the layout headers: one traits struct per traversable format with
// the format interface (root, root tag, child mask, child with tag, leaf) that the
// generic decoder and the C++ tracer are templated on, and the transform group the
// pointer tags of such a format draw from (FormatTransforms).
#include <cstdint>

#include "builders/reduce/symmetry.h"

#include "structures/esvdag/esvdag_layout.h"
#include "structures/ssvdag/ssvdag_layout.h"
#include "structures/svdag/svdag_layout.h"
#include "structures/ussvdag/ussvdag_layout.h"

namespace ssv {

// The traits of the layout whose functions are named prefix_root, prefix_child, ...; a
// structure in its own folder declares its traits with it in its register file. Always
// inlined (SSV_FUNC): the tracer calls them at every descent.
#define SSV_FORMAT_TRAITS_BODY(prefix)                                                                          \
  static SSV_FUNC ssv_uint root(ssv_buf_t b) { return prefix##_root(b); }                                       \
  static SSV_FUNC ssv_uint root_tag(ssv_buf_t b) { return prefix##_root_tag(b); }                               \
  static SSV_FUNC ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return prefix##_child_mask(b, l, n); } \
  static SSV_FUNC ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) {                         \
    return prefix##_has_child(b, l, n, s);                                                                      \
  }                                                                                                             \
  static SSV_FUNC ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) {                 \
    return prefix##_child(b, l, n, s, t);                                                                       \
  }                                                                                                             \
  static SSV_FUNC void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) { prefix##_leaf(b, n, lo, hi); }
#define SSV_FORMAT_TRAITS(Name, prefix) \
  struct Name {                         \
    SSV_FORMAT_TRAITS_BODY(prefix)      \
  };
// The same, for a layout that also gives a gathered brick one 2^3 grid at a time
// (prefix_leaf_blocks, prefix_leaf_block): the C++ walk then reads only the grids its ray
// enters (raytrace/shaders/traverse.h, FMT_LEAF_BLOCKS).
#define SSV_FORMAT_TRAITS_BLOCKS(Name, prefix)                                                                               \
  struct Name {                                                                                                              \
    SSV_FORMAT_TRAITS_BODY(prefix)                                                                                           \
    static SSV_FUNC ssv_uint leaf_blocks(ssv_buf_t b, ssv_uint n) { return prefix##_leaf_blocks(b, n); }                     \
    static SSV_FUNC ssv_uint leaf_block(ssv_buf_t b, ssv_uint n, ssv_uint k) { return prefix##_leaf_block(b, n, k); }        \
  };
SSV_FORMAT_TRAITS_BLOCKS(SvdagFormat, svdag)
SSV_FORMAT_TRAITS_BLOCKS(UssvdagFormat, ussvdag)
SSV_FORMAT_TRAITS_BLOCKS(EsvdagFormat, esvdag)
SSV_FORMAT_TRAITS_BLOCKS(SsvdagFormat, ssvdag)

// The state of a walk is the composed transform of its path. By default the tags are the
// 8 reflections (state ^ tag; stored slot a ^ state). A format with a richer group gives
// F::compose(state, tag), F::slot(state, a) (the stored slot that actual slot a holds) and
// F::transform_brick(state, bits): the one place the decoder and the C++ tracer learn it.
template <class F>
struct FormatTransforms {
  static ssv_uint compose(ssv_uint state, ssv_uint tag) {
    if constexpr (requires { F::compose(state, tag); })
      return F::compose(state, tag);
    else
      return state ^ tag;
  }
  static ssv_uint slot(ssv_uint state, ssv_uint a) {
    if constexpr (requires { F::slot(state, a); })
      return F::slot(state, a);
    else
      return a ^ state;
  }
  // The 4^3 brick of leaf `node` as seen through `state`.
  static uint64_t brick(ssv_buf_t b, ssv_uint node, ssv_uint state) {
    ssv_uint lo = 0, hi = 0;
    F::leaf(b, node, lo, hi);
    const uint64_t bits = uint64_t(lo) | uint64_t(hi) << 32;
    if constexpr (requires { F::transform_brick(state, bits); })
      return F::transform_brick(state, bits);
    else
      return sym::reflect64(bits, state);
  }
};

}  // namespace ssv
