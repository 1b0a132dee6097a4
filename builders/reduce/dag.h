#pragma once
// The reduced octree graph the builder produces and the encoders consume.
//
// Levels follow the paper: level 0 is the root, level L-1 holds the 2^3 grids whose
// children are voxels. Every level stores its unique nodes as records of 32-bit words:
//
//   word 0 (header):  bits 0-7    child mask (level L-1: the 2^3 voxel mask)
//                     bits 8-31   3-bit reflection tag of slot s at bits 8+3s .. 10+3s
//                                 (always 0 without symmetry)
//   words 1..n:       id of each present child in the level below, in slot order
//
// A child pointer (id, tag) means "node id of the level below, reflected by tag".
// PlainDag merges identical subtrees (SVDAG, ESVDAG); SymDag merges subtrees equal up
// to a reflection (USSVDAG, SSVDAG). Only the reducer can make them, so an encoder
// given the wrong kind of graph is a compile error.
#include <bit>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "common/pod_vector.h"

namespace ssv {

enum class Matching : uint8_t {
  kIdentity,  // SVDAG: identical subtrees only
  kExact,     // reflections, child tags reduced modulo each subtree's full stabiliser
  kPaper,     // reflections, stabilisers limited to the paper's three single-axis bits
  kSymvox,    // the authors' builder (SymVox v0.1): see docs/symvox-matching.md
};
const char* matching_name(Matching m);
// "exact", "paper" or "symvox" (the user-selectable reflective matchings).
std::optional<Matching> parse_reflective_matching(std::string_view name);

struct ChildRef {
  uint32_t id = 0;
  uint8_t tag = 0;
};

// PodVector, not std::vector: a level grows to gigabytes at 256K^3 and must not hold two
// copies of itself while it grows.
struct DagLevel {
  PodVector<uint32_t> words;
  PodVector<uint32_t> first;       // node id -> index of its header word
  PodVector<uint8_t> stabilizer;   // node id -> subgroup used for matching (SymDag only)
  PodVector<uint32_t> refs;        // node id -> pointers to it from the level above

  size_t size() const { return first.size(); }
  uint32_t header(uint32_t id) const { return words[first[id]]; }
  uint8_t mask(uint32_t id) const { return uint8_t(header(id) & 0xFFu); }
  uint8_t tag(uint32_t id, unsigned slot) const { return uint8_t(header(id) >> (8 + 3 * slot) & 7u); }
  // Present children, in slot order.
  std::span<const uint32_t> children(uint32_t id) const {
    return {words.data() + first[id] + 1, size_t(std::popcount(mask(id)))};
  }
};

class DagCommon {
 public:
  int levels() const { return int(levels_.size()); }
  const DagLevel& level(int l) const { return levels_[size_t(l)]; }
  ChildRef root() const { return root_; }
  Matching matching() const { return matching_; }
  uint64_t node_count() const;
  std::vector<uint64_t> nodes_per_level() const;
  // The 4^3 brick of a node at level L-2 as stored (before its pointer's tag is applied).
  uint64_t brick_bits(uint32_t id) const;

 protected:
  std::vector<DagLevel> levels_;
  ChildRef root_;
  Matching matching_ = Matching::kIdentity;
  friend class Reducer;
};

template <bool Symmetric>
class Dag : public DagCommon {
 public:
  static constexpr bool kSymmetric = Symmetric;

 private:
  Dag() = default;
  friend class Reducer;
};

using PlainDag = Dag<false>;
using SymDag = Dag<true>;

}  // namespace ssv
