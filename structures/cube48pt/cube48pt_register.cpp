// Registration of cube48pt (structures/registry.h): cube48's graph, pointers coded by
// frequency; traced by the generic traversal through cube48's transform interface.
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/registry.h"

namespace ssv {
namespace {

struct Cube48ptFormat {
  static SSV_FUNC ssv_uint root(ssv_buf_t b) { return cube48pt_root(b); }
  static SSV_FUNC ssv_uint root_tag(ssv_buf_t b) { return cube48pt_root_tag(b); }
  static SSV_FUNC ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return cube48pt_child_mask(b, l, n); }
  static SSV_FUNC ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) { return cube48pt_has_child(b, l, n, s); }
  static SSV_FUNC ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) { return cube48pt_child(b, l, n, s, t); }
  static SSV_FUNC void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) { cube48pt_leaf(b, n, lo, hi); }
  static SSV_FUNC ssv_uint compose(ssv_uint state, ssv_uint tag) { return cube48pt_compose(state, tag); }
  static SSV_FUNC ssv_uint slot(ssv_uint state, ssv_uint a) { return cube48pt_slot(state, a); }
  static SSV_FUNC uint64_t transform_brick(ssv_uint state, uint64_t bits) { return cube48::transform_brick(state, bits); }
};

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions&) {
  return cube48pt::encode(cube48::reduce(plain_graph(r), in.threads), in);
}

}  // namespace

const FormatEntry& register_cube48pt() {
  static const FormatEntry e{
      .id = cube48pt::kFormat,
      .name = "cube48pt",
      .description = "cube48's DAG (48 cube symmetries, exact); bit-packed nodes, per-level tables of the most referenced (child, transform) pairs under 2 or 3 index widths, runs of singly referenced children as deltas (per level, the smaller), direct pointers as wide as their level, 64-bit 4^3 leaves",
      .graph = SourceGraph::kPlain,
      .options = {},
      .default_leaf = LeafSize::k4,
      .default_build = false,
      .layout_header = "structures/cube48pt/cube48pt_layout.h",
      .layout_prefix = "cube48pt",
      .transforms = true,
      .encode = encode,
      .validate = cube48pt::validate,
      .open_cursor = open_dag_cursor<Cube48ptFormat>,
      .trace = trace_with<Cube48ptFormat>,
  };
  return e;
}

}  // namespace ssv
