#include "structures/svdag/svdag_encode_impl.h"

namespace ssv {

Structure encode_svdag(const PlainDag& dag, const EncodeInput& in) {
  return detail::encode_svdag_layout(dag, in, Format::kSvdag);
}

Structure encode_pointer_svo(const PlainDag& tree, const EncodeInput& in) {
  return detail::encode_svdag_layout(tree, in, Format::kPointerSvo);
}

}  // namespace ssv
