#pragma once
// The CUBE48PT structure (cube48pt_layout.h): encoder, validation and brick cursor.
#include <memory>

#include "structures/brick_cursor.h"
#include "structures/cube48/cube48_reduce.h"
#include "structures/encode.h"

namespace ssv::cube48pt {

inline constexpr Format kFormat = Format(8);  // the structure file's format code

// The widths of one level's pointers, as chosen by the encoder: classes 0-2 index the
// first `entries` table entries (class c holds at most 2^w[c] of them), the rest are
// direct pointers of 6 + offset_bits bits.
struct LevelCode {
  unsigned w[3] = {0, 0, 0};
  unsigned offset_bits = 1;
  uint64_t entries = 0;
  uint64_t bits = 0;  // node bits of the level with this code, table included
};

// The cheapest code of a level whose (child, transform) pairs are referenced f[i] times
// (sorted, most first), with direct pointers of 6 + offset_bits bits and `nodes` headers.
// With tables off, every pointer is direct.
LevelCode choose_code(const std::vector<uint64_t>& f, uint64_t nodes, unsigned offset_bits, bool tables = true);

// `tables` off: every pointer direct (the tests' reference for what the tables save).
Structure encode(const cube48::Dag& dag, const EncodeInput& in, bool tables = true);
// Throws FormatError unless the descriptors, every reachable pointer, table index and
// transform are in range and the node counts per level are the recorded ones.
void validate(const Structure& s);
std::unique_ptr<BrickCursor> open_cursor(const Structure& s);

}  // namespace ssv::cube48pt
