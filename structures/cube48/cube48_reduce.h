#pragma once
// The 48-symmetry DAG: the plain DAG (identical subtrees merged) reduced further, bottom
// up, so that subtrees equal under any symmetry of the cube (cube48_group.h) share one
// node. Matched exactly: a child pointer's transform is reduced modulo the full
// stabiliser of the child (its subgroup of the 48), as `exact` matching does for the 8
// reflections, so each orbit of subtrees gets exactly one node.
#include <cstdint>
#include <vector>

#include "builders/reduce/dag.h"

namespace ssv::cube48 {

struct Level {
  std::vector<uint8_t> mask;         // node -> child mask (level L-1: the 2^3 voxel mask)
  std::vector<uint32_t> first;       // node -> index of its first child in child/tag
  std::vector<uint32_t> child;       // present children in slot order: node ids one level down
  std::vector<uint8_t> tag;          // their transforms (0..47), reduced modulo the child's stabiliser
  std::vector<uint64_t> stabiliser;  // node -> its stabiliser (bit t: t maps the node to itself)
  size_t size() const { return mask.size(); }
};

struct Dag {
  std::vector<Level> levels;  // levels.size() == L; level L-1 holds the 2^3 grids
  uint32_t root = 0;
  uint8_t root_tag = 0;  // the scene is root_tag applied to node `root` of level 0
  std::vector<uint64_t> nodes_per_level() const;
};

// With threads >= 2, each level's canonical forms are found on a second thread ahead of
// the table that merges them; the graph is the same for any thread count.
Dag reduce(const PlainDag& plain, int threads = 1);

}  // namespace ssv::cube48
