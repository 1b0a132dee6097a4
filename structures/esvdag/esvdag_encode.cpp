#include "structures/ssvdag/ssvdag_encode_impl.h"

namespace ssv {

Structure encode_esvdag(const PlainDag& dag, const EncodeInput& in, const EncodeOptions& opt) {
  return detail::encode_compact_layout(dag, in, opt, Format::kEsvdag);
}

}  // namespace ssv
