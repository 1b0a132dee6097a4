#include "structures/svdag/svdag_encode_impl.h"

namespace ssv {

Structure encode_ussvdag(const SymDag& dag, const EncodeInput& in) {
  return detail::encode_svdag_layout(dag, in, Format::kUssvdag);
}

}  // namespace ssv
