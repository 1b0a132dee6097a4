// Registration of svdag (structures/registry.h).
#include "raytrace/cpu/traversal.h"
#include "structures/dag_cursor.h"
#include "structures/dag_validate.h"
#include "structures/format_traits.h"
#include "structures/registry.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions& opt) { return encode_svdag(plain_graph(r), in, opt); }
void validate(const Structure& s) { validate_svdag_layout(s, false); }

}  // namespace

const FormatEntry& register_svdag() {
  static const FormatEntry e{
      .id = Format::kSvdag,
      .name = "svdag",
      .description = "identical subtrees merged; 32-bit header and pointers, 2^3 leaf words (Kampe et al.)",
      .graph = SourceGraph::kPlain,
      .options = {.matching = false, .ordering = false, .compaction = false, .leaf_size = true},
      .default_leaf = LeafSize::k2,
      .default_build = true,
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
