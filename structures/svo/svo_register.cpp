// Registration of the pointerless SVO (structures/registry.h).
#include "common/errors.h"
#include "structures/registry.h"
#include "structures/svo/svo_stream.h"

namespace ssv {
namespace {

Structure encode(const Reducer::Result& r, const EncodeInput& in, const EncodeOptions&) {
  if (!r.svo_stream) throw UsageError("the reduction did not keep the SVO bytes");
  return encode_svo(*r.svo_stream, r.svo, in);
}

}  // namespace

const FormatEntry& register_svo() {
  static const FormatEntry e{
      .id = Format::kSvo,
      .name = "svo",
      .description = "pointerless SVO: one child-mask byte per node, breadth-first (storage only)",
      .graph = SourceGraph::kSvoStream,
      .options = {},
      .default_leaf = LeafSize::k4,
      .default_build = true,
      .layout_header = "structures/svo/svo_layout.h",
      .layout_prefix = "",
      .encode = encode,
      .validate = validate_svo,
      .open_cursor = open_svo_cursor,
      .trace = nullptr,
  };
  return e;
}

}  // namespace ssv
