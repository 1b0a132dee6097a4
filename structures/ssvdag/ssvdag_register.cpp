// Registration of ssvdag (structures/registry.h).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions& opt) { return encode_ssvdag(reflective_graph(r), in, opt); }
void validate(const Structure& s) { validate_compact_layout(s, true); }

}  // namespace

const FormatEntry& register_ssvdag() {
  static const FormatEntry e{
      .id = Format::kSsvdag,
      .name = "ssvdag",
      .description = "subtrees equal up to one of 8 reflections merged; compact layout with tagged pointers, 64-bit 4^3 leaves (the paper)",
      .graph = SourceGraph::kReflective,
      .options = {.matching = true, .ordering = true, .compaction = true, .leaf_size = true},
      .default_leaf = LeafSize::k4,
      .default_build = true,
      .layout_header = "structures/ssvdag/ssvdag_layout.h",
      .layout_prefix = "ssvdag",
      .encode = encode,
      .validate = validate,
      .open_cursor = open_dag_cursor<SsvdagFormat>,
      .trace = trace_with<SsvdagFormat>,
  };
  return e;
}

}  // namespace ssv
