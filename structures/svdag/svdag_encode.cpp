#include "structures/svdag/svdag_encode_impl.h"

namespace ssv {

Structure encode_svdag(const PlainDag& dag, const EncodeInput& in) {
  return detail::encode_svdag_layout(dag, in, Format::kSvdag);
}

}  // namespace ssv
