#pragma once
// The CUBE48 structure: encoder, validation and brick transform (cube48_layout.h); its
// cursor is the generic one (structures/dag_cursor.h).
#include "structures/common/layout_shim.h"
#include "structures/cube48/cube48_layout.h"
#include "structures/cube48/cube48_reduce.h"
#include "structures/encode.h"

namespace ssv::cube48 {

inline constexpr Format kFormat = Format(7);  // the structure file's format code

Structure encode(const Dag& dag, const EncodeInput& in);
// The same, with every level of more than `wide_above` level-words wide (cube48_layout.h);
// the plain one uses the two-half-word pointers' range, tests smaller values.
Structure encode(const Dag& dag, const EncodeInput& in, uint64_t wide_above);
// Throws FormatError unless every reachable pointer and transform is in range and the
// node counts per level are the recorded ones.
void validate(const Structure& s);
// A 4^3 brick (bit 8 * coarse slot + fine slot) transformed by t: each 3-bit plane of a
// voxel index maps as a child slot does.
uint64_t transform_brick(unsigned t, uint64_t bits);

// The 48 transforms as the C++ trace and cursor traits give them (FormatTransforms in
// structures/format_traits.h), for cube48 and cube48pt, whose pointer tags are the same.
struct TraceTransforms {
  static SSV_FUNC ssv_uint compose(ssv_uint state, ssv_uint tag) { return cube48_compose(state, tag); }
  static SSV_FUNC ssv_uint slot(ssv_uint state, ssv_uint a) { return cube48_slot(state, a); }
  static SSV_FUNC uint64_t transform_brick(ssv_uint state, uint64_t bits) { return cube48::transform_brick(state, bits); }
};

}  // namespace ssv::cube48
