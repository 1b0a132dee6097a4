#include "structures/svdag/svdag_encode_impl.h"

namespace ssv {

Structure encode_svdag(const PlainDag& dag, const EncodeInput& in, const EncodeOptions& opt) {
  return detail::encode_svdag_layout(dag, in, Format::kSvdag, opt.leaf_for(Format::kSvdag));
}

Structure encode_pointer_svo(const PlainDag& tree, const EncodeInput& in, const EncodeOptions& opt) {
  return detail::encode_svdag_layout(tree, in, Format::kPointerSvo, opt.leaf_for(Format::kPointerSvo));
}

}  // namespace ssv
