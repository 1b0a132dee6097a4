// Registration of cube48 (structures/registry.h). Traced by the generic traversal through
// its layout's transform interface (cube48_compose, cube48_slot).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/format_traits.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_layout.h"
#include "structures/registry.h"

namespace ssv {
namespace {

SSV_FORMAT_TRAITS(Cube48Layout, cube48)
struct Cube48Format : Cube48Layout, cube48::TraceTransforms {};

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
