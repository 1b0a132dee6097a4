// Registration of ussvdag (structures/registry.h).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions& opt) { return encode_ussvdag(reflective_graph(r), in, opt); }
void validate(const Structure& s) { validate_svdag_layout(s, true); }

}  // namespace

const FormatEntry& register_ussvdag() {
  static const FormatEntry e{
      .id = Format::kUssvdag,
      .name = "ussvdag",
      .description = "subtrees equal up to one of 8 reflections merged; SVDAG layout with 3-bit tags in the header padding",
      .graph = SourceGraph::kReflective,
      .options = {.matching = true, .ordering = false, .compaction = false, .leaf_size = true},
      .default_leaf = LeafSize::k2,
      .default_build = true,
      .layout_header = "structures/ussvdag/ussvdag_layout.h",
      .layout_prefix = "ussvdag",
      .encode = encode,
      .validate = validate,
      .open_cursor = open_dag_cursor<UssvdagFormat>,
      .trace = trace_with<UssvdagFormat>,
  };
  return e;
}

}  // namespace ssv
