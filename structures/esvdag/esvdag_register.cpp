// Registration of esvdag (structures/registry.h).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions& opt) { return encode_esvdag(plain_graph(r), in, opt); }
void validate(const Structure& s) { validate_compact_layout(s, false); }

}  // namespace

const FormatEntry& register_esvdag() {
  static const FormatEntry e{
      .id = Format::kEsvdag,
      .name = "esvdag",
      .description = "identical subtrees merged; compact layout: 16-bit header, 2/4-byte pointers, frequency-ordered levels, 64-bit 4^3 leaves",
      .graph = SourceGraph::kPlain,
      .options = {.matching = false, .ordering = true, .compaction = true, .leaf_size = true},
      .default_leaf = LeafSize::k4,
      .default_build = true,
      .layout_header = "structures/esvdag/esvdag_layout.h",
      .layout_prefix = "esvdag",
      .encode = encode,
      .validate = validate,
      .open_cursor = open_dag_cursor<EsvdagFormat>,
      .trace = trace_with<EsvdagFormat>,
  };
  return e;
}

}  // namespace ssv
