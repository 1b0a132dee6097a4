#pragma once
// The code versions in the sweep cache key: one per build stage, each a hash of that
// stage's sources taken at build time (scripts/code_hash.cmake), so a cached voxelization
// or structure is reused only by code built from the very same sources.
#include <string>

namespace ssv {

struct StageCodeVersions {
  std::string voxelize;  // mesh readers, voxelizer, grid, Morton order
  std::string reduce;    // the reducer
  std::string encode;    // encoders, layouts, structure file
};

// The versions of this executable (generated).
const StageCodeVersions& build_code_versions();

// The cache folder's code part: a prefix of each stage's hash, so it changes whenever any
// stage's sources do.
std::string build_code_key(const StageCodeVersions& v);

}  // namespace ssv
