#include "structures/ssvdag/ssvdag_encode_impl.h"

namespace ssv {

Structure encode_ssvdag(const SymDag& dag, const EncodeInput& in, const EncodeOptions& opt) {
  return detail::encode_compact_layout(dag, in, opt, Format::kSsvdag);
}

}  // namespace ssv
