#include "structures/svdag/svdag_encode_impl.h"

namespace ssv {

Structure encode_ussvdag(const SymDag& dag, const EncodeInput& in, const EncodeOptions& opt) {
  return detail::encode_svdag_layout(dag, in, Format::kUssvdag, opt.leaf_for(Format::kUssvdag));
}

}  // namespace ssv
