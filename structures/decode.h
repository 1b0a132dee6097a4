#pragma once
// Validation and decoding of encoded structures through their layout headers: the same
// read-node / fetch-child / apply-transform functions the GLSL tracer includes.
#include "builders/voxelize/voxelize.h"
#include "structures/structure.h"

namespace ssv {

// Throws FormatError when the buffer is not a well-formed structure of its format: every
// pointer inside its level, node extents inside the buffer, node counts per level as
// recorded. After it passes, decoding cannot read outside the buffer.
void validate_structure(const Structure& s);

// Streams the structure's voxels as bricks in Morton order (the voxelizer's order).
void decode_bricks(const Structure& s, const BrickSink& sink);

}  // namespace ssv
