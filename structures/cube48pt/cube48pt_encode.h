#pragma once
// The CUBE48PT structure (cube48pt_layout.h): encoder and validation; its cursor is the
// generic one (structures/dag_cursor.h).
#include "structures/cube48/cube48_reduce.h"
#include "structures/encode.h"

namespace ssv::cube48pt {

inline constexpr Format kFormat = Format(8);  // the structure file's format code

// The code of one level's pointers, as chosen by the encoder: classes 0 and 1 index the
// first `entries` table entries (class c holds at most 2^w[c] of them), a run's later
// children are deltas of delta_bits bits, the rest are direct pointers of
// 6 + offset_bits bits.
struct LevelCode {
  unsigned w[3] = {0, 0, 0};  // w[2]: the third table class, when not `runs`
  unsigned delta_bits = 0;
  unsigned offset_bits = 1;
  bool runs = true;
  uint64_t entries = 0;
  uint64_t bits = 0;  // what choose_code prices: headers, the table and the pointers of f
};

// The cheapest code with 2 or 3 table classes of a level whose (child, transform) pairs
// outside runs are referenced f[i] times (sorted, most first), with direct pointers of
// 6 + offset_bits bits and `nodes` headers (8 bits each and 2 per pointer of f). With
// tables off, every such pointer is direct.
LevelCode choose_code(const std::vector<uint64_t>& f, uint64_t nodes, unsigned offset_bits, unsigned classes, bool tables = true);
// The delta width (0 .. offset_bits) that codes the later run children, whose offsets
// lie `deltas` after their run's first, cheapest; one too far is a direct pointer
// (6 + offset_bits bits).
unsigned choose_delta_bits(const std::vector<uint64_t>& deltas, unsigned offset_bits);

// Nodes of level L-3 stored as aliases of others shifted (cube48tr, whose layout adds them
// to this one's: cube48pt_layout.h). Node ids `first` and up of that level are the aliases:
// alias i is real node target[i] (an id below `first`) with its voxels moved by the shift
// (ux + 7 | (uy + 7) << 4 | (uz + 7) << 8), its child mask in its own frame mask[i]; in
// the graph an alias has mask 0 and no children. fixed[id]: real node id is the target of
// an alias, so its frame is never changed (it takes no pointer transform into itself).
struct Aliases {
  uint32_t first = 0;
  std::vector<uint32_t> target;
  std::vector<uint16_t> shift;
  std::vector<uint8_t> mask;
  std::vector<uint8_t> fixed;
  size_t size() const { return target.size(); }
};

// The 4^3 brick of node `id` of level L-2 of `dag`: byte s is its child at slot s, that 2^3
// grid seen through the pointer's transform.
uint64_t brick_bits(const cube48::Dag& dag, uint32_t id);

// `coded` off: no tables and no runs, every pointer direct (the tests' reference for
// what the frequency code saves). The graph is taken by value: the encoder rewrites it
// (reframes singly referenced nodes), so a caller done with it moves it in.
// relative: lay the buffer out relative (cube48pt_layout.h) even where it fits 2^32 bits
// (tests); a larger one always is.
Structure encode(cube48::Dag dag, const EncodeInput& in, bool coded = true, bool relative = false);
// With aliases at level L-3 (its flag set), as structure `format`.
Structure encode(cube48::Dag dag, const EncodeInput& in, const Aliases& aliases, Format format, bool relative = false);
// Throws FormatError unless the descriptors, every reachable pointer, table index and
// transform are in range and the node counts per level are the recorded ones.
void validate(const Structure& s);

}  // namespace ssv::cube48pt
