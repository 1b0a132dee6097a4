#pragma once
// Validation of the two DAG layouts (SVDAG words, compact half-words), shared by the
// structures that use them; `tagged`: reflection tags allowed. Throws FormatError.
#include "structures/structure.h"

namespace ssv {

void validate_svdag_layout(const Structure& s, bool tagged);
void validate_compact_layout(const Structure& s, bool tagged);

}  // namespace ssv
