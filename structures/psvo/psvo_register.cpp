// Registration of psvo (structures/registry.h).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions& opt) { return encode_pointer_svo(tree_graph(r), in, opt); }
void validate(const Structure& s) { validate_svdag_layout(s, false); }

}  // namespace

const FormatEntry& register_psvo() {
  static const FormatEntry e{
      .id = Format::kPointerSvo,
      .name = "psvo",
      .description = "pointer SVO: the SVDAG layout over the unmerged tree (the trace baseline, built on request)",
      .graph = SourceGraph::kTree,
      .options = {.matching = false, .ordering = false, .compaction = false, .leaf_size = true},
      .default_leaf = LeafSize::k2,
      .default_build = false,
      .layout_header = "structures/svdag/svdag_layout.h",
      .layout_prefix = "svdag",
      .encode = encode,
      .validate = validate,
      .open_cursor = open_dag_cursor<SvdagFormat>,
      .trace = trace_with<SvdagFormat>,
  };
  return e;
}

}  // namespace ssv
