#pragma once
// C++ adapters over the layout headers: one traits struct per traversable format with
// the format interface (root, root tag, child mask, child with tag, leaf) that the
// generic decoder and the C++ tracer are templated on.
#include <cstdint>

#include "structures/esvdag/esvdag_layout.h"
#include "structures/ssvdag/ssvdag_layout.h"
#include "structures/svdag/svdag_layout.h"
#include "structures/ussvdag/ussvdag_layout.h"

namespace ssv {

#define SSV_FORMAT_TRAITS(Name, prefix)                                                                      \
  struct Name {                                                                                              \
    static ssv_uint root(ssv_buf_t b) { return prefix##_root(b); }                                           \
    static ssv_uint root_tag(ssv_buf_t b) { return prefix##_root_tag(b); }                                   \
    static ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return prefix##_child_mask(b, l, n); } \
    static ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) {                             \
      return prefix##_has_child(b, l, n, s);                                                                 \
    }                                                                                                        \
    static ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) {                     \
      return prefix##_child(b, l, n, s, t);                                                                  \
    }                                                                                                        \
    static void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) { prefix##_leaf(b, n, lo, hi); }   \
    static uint64_t leaf64(ssv_buf_t b, ssv_uint n) {                                                        \
      ssv_uint lo, hi;                                                                                       \
      prefix##_leaf(b, n, lo, hi);                                                                           \
      return uint64_t(lo) | uint64_t(hi) << 32;                                                              \
    }                                                                                                        \
  };
SSV_FORMAT_TRAITS(SvdagFormat, svdag)
SSV_FORMAT_TRAITS(UssvdagFormat, ussvdag)
SSV_FORMAT_TRAITS(EsvdagFormat, esvdag)
SSV_FORMAT_TRAITS(SsvdagFormat, ssvdag)
#undef SSV_FORMAT_TRAITS

}  // namespace ssv
