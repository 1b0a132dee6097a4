// Registration of cube48pt (structures/registry.h): cube48's graph, pointers coded by
// frequency; traced by the generic traversal through cube48's transform interface.
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/format_traits.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/registry.h"

namespace ssv {
namespace {

SSV_FORMAT_TRAITS(Cube48ptLayout, cube48pt)
struct Cube48ptFormat : Cube48ptLayout, cube48::TraceTransforms {};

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
