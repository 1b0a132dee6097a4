// Registration of cube48 (structures/registry.h). Traced by the generic traversal through
// its layout's transform interface (cube48_compose, cube48_slot).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_layout.h"
#include "structures/registry.h"

namespace ssv {
namespace {

struct Cube48Format {
  static SSV_FUNC ssv_uint root(ssv_buf_t b) { return cube48_root(b); }
  static SSV_FUNC ssv_uint root_tag(ssv_buf_t b) { return cube48_root_tag(b); }
  static SSV_FUNC ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return cube48_child_mask(b, l, n); }
  static SSV_FUNC ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) { return cube48_has_child(b, l, n, s); }
  static SSV_FUNC ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) { return cube48_child(b, l, n, s, t); }
  static SSV_FUNC void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) { cube48_leaf(b, n, lo, hi); }
  static SSV_FUNC ssv_uint compose(ssv_uint state, ssv_uint tag) { return cube48_compose(state, tag); }
  static SSV_FUNC ssv_uint slot(ssv_uint state, ssv_uint a) { return cube48_slot(state, a); }
  static SSV_FUNC uint64_t transform_brick(ssv_uint state, uint64_t bits) { return cube48::transform_brick(state, bits); }
};

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions&) {
  return cube48::encode(cube48::reduce(plain_graph(r), in.threads), in);
}

}  // namespace

const FormatEntry& register_cube48() {
  static const FormatEntry e{
      .id = cube48::kFormat,
      .name = "cube48",
      .description = "subtrees equal under any of the 48 cube symmetries merged (exact); compact layout, 6-bit transform per pointer, 64-bit 4^3 leaves",
      .graph = SourceGraph::kPlain,
      .options = {},
      .default_leaf = LeafSize::k4,
      .default_build = false,
      .layout_header = "structures/cube48/cube48_layout.h",
      .layout_prefix = "cube48",
      .transforms = true,
      .encode = encode,
      .validate = cube48::validate,
      .open_cursor = open_dag_cursor<Cube48Format>,
      .trace = trace_with<Cube48Format>,
  };
  return e;
}

}  // namespace ssv
