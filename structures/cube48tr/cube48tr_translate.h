#pragma once
// Translations at the 8^3 nodes: cube48's graph with the nodes of level L-3 that are
// another one of that level shifted (after a cube symmetry) turned into aliases of it.
// Matched exactly: two nodes are one class when, for some of the 48 symmetries, the one
// transformed is the other moved by an integer offset with no voxel leaving the cube; the
// class key is the least, over the symmetries, of the transformed voxels moved to their
// bounding box's low corner. Each class of two or more keeps its most referenced node
// (ties: the lowest id); the others become aliases of it, and the bricks and grids only
// they referenced go.
#include <cstdint>

#include "structures/cube48/cube48_reduce.h"
#include "structures/cube48pt/cube48pt_encode.h"

namespace ssv::cube48tr {

struct Translated {
  cube48::Dag dag;                // level L-3: the real nodes, then the aliases
  cube48pt::Aliases aliases;
  uint64_t classes = 0;           // level L-3's classes under symmetries and shifts
};

Translated translate(cube48::Dag dag);

}  // namespace ssv::cube48tr
