#pragma once
// The CUBE48TR structure (cube48tr_layout.h): cube48's graph translated at its 8^3 nodes
// (cube48tr_translate.h), encoded by cube48pt's encoder with the aliases; validation.
#include "structures/cube48/cube48_reduce.h"
#include "structures/encode.h"

namespace ssv::cube48tr {

inline constexpr Format kFormat = Format(9);  // the structure file's format code

Structure encode(cube48::Dag dag, const EncodeInput& in, bool relative = false);
// cube48pt's validation, then every alias's mask against the bricks it is read as.
void validate(const Structure& s);

}  // namespace ssv::cube48tr
