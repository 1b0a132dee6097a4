#include "structures/cube48tr/cube48tr_encode.h"

#include <string>

#include "common/errors.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48tr/cube48tr_layout.h"
#include "structures/cube48tr/cube48tr_translate.h"

namespace ssv::cube48tr {

Structure encode(cube48::Dag dag, const EncodeInput& in, bool relative) {
  Translated t = translate(std::move(dag));
  return cube48pt::encode(std::move(t.dag), in, t.aliases, kFormat, relative);
}

void validate(const Structure& s) {
  cube48pt::validate(s);
  const auto w = s.words();
  const ssv_buf_t b{w.data()};
  if (!cube48pt_has_aliases(b)) return;
  const ssv_uint n = cube48pt_level_count(b), A = n - 2u;
  const uint64_t na = cube48pt_widths(b, n - 1u), rec = cube48tr_alias_record(b, A);
  const ssv_uint start = cube48pt_alias_start(b, A), end = cube48pt_table_start(b, n - 1u);
  for (uint64_t j = 0; j < na; ++j) {
    const ssv_uint node = start + ssv_uint(j * rec), mask = cube48tr_child_mask(b, A, node);
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      ssv_uint lo = 0, hi = 0;
      cube48tr_leaf(b, end + ssv_uint(8 * j) + slot, lo, hi);
      if (((lo | hi) != 0) != ((mask >> slot & 1u) != 0))
        throw FormatError("cube48tr structure: alias " + std::to_string(j) + "'s mask does not match its bricks at slot " + std::to_string(slot));
    }
  }
}

}  // namespace ssv::cube48tr
