// Registration of cube48tr (structures/registry.h): cube48pt with the 8^3 nodes that are
// shifts of others stored as aliases; traced by the generic traversal through cube48's
// transform interface, its leaf read assembling an alias's bricks.
#include "raytrace/cpu/traversal.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48tr/cube48tr_encode.h"
#include "structures/cube48tr/cube48tr_layout.h"
#include "structures/dag_cursor.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

SSV_FORMAT_TRAITS(Cube48trLayout, cube48tr)
struct Cube48trFormat : Cube48trLayout, cube48::TraceTransforms {};

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions&) {
  return cube48tr::encode(cube48::reduce(plain_graph(r), in.threads), in);
}

}  // namespace

const FormatEntry& register_cube48tr() {
  static const FormatEntry e{
      .id = cube48tr::kFormat,
      .name = "cube48tr",
      .description = "cube48pt with translations: the 8^3 nodes equal to another one shifted (after a cube symmetry; exact) stored as 20+a-bit aliases of it, their bricks assembled from the other's at trace time",
      .graph = SourceGraph::kPlain,
      .options = {},
      .default_leaf = LeafSize::k4,
      .default_build = false,
      .layout_header = "structures/cube48tr/cube48tr_layout.h",
      .layout_prefix = "cube48tr",
      .transforms = true,
      .encode = encode,
      .validate = cube48tr::validate,
      .open_cursor = open_dag_cursor<Cube48trFormat>,
      .trace = trace_with<Cube48trFormat>,
  };
  return e;
}

}  // namespace ssv
