#pragma once
// One build: scene -> voxels -> reduction -> the requested structures, with every figure
// and timing recorded; and the verification of a build directory against a fresh
// voxelization of the recorded input. Used by `ssvdag build` / `verify` and the sweeps.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/grid.h"
#include "common/memory_guard.h"
#include "structures/encode_all.h"

namespace ssv {

inline constexpr int kBuildSchemaVersion = 1;

struct BuildConfig {
  std::string input;                // mesh path or "proc:<name>"
  std::filesystem::path data_root;  // for relative mesh paths
  int levels = 10;
  StructureRequest request;
  int threads = 1;
  bool progress = false;            // a progress line on stderr, redrawn (a terminal)
  // > 0: instead, a line on stderr every this many seconds, each ending in a newline (a
  // log of a long build): share of the voxelization done, voxels, elapsed, the remaining
  // time projected from the share (from 1 % on), resident memory.
  double progress_every_s = 0;
  RootPlacement placement = RootPlacement::kCentred;  // recorded in build.json's grid
  // Resident bytes the voxelization and reduction may reach (common/memory_guard.h):
  // kMemoryLimitAuto (resident + MemAvailable at the start), 0 for none.
  uint64_t memory_limit = kMemoryLimitAuto;
};

struct BuildOutcome {
  nlohmann::json record;  // the content of build.json
  std::vector<Structure> structures;
};

// Every structure is kept in the outcome (a caller that checks or traces them).
BuildOutcome run_build(const BuildConfig& cfg);

// Writes <format>.ssv for each structure and build.json (last), each atomically. On a
// failure, files this call wrote are removed again.
void write_build(const std::filesystem::path& dir, BuildOutcome& outcome);

// run_build + write_build in one, holding one structure at a time: each is written the
// moment it is encoded and then dropped. Same files, same record. On a failure, files this
// call wrote are removed again. Returns the record.
nlohmann::json build_to_dir(const BuildConfig& cfg, const std::filesystem::path& dir);

struct VerifyItem {
  Format format;
  std::string file;
  bool ok = false;
  std::string message;  // the first differing voxel, or the load error
};

// Checks every structure listed in dir/build.json against a fresh voxelization of the
// recorded input at the recorded level: one voxelization, each structure's brick cursor
// pulled in lockstep from its sink. Memory is the loaded DAG structures plus a batch
// each (a large SVO streams from its file), independent of N^3. Throws InputError when
// the input cannot be found or has changed (sha256).
std::vector<VerifyItem> verify_build_dir(const std::filesystem::path& dir, int threads,
                                         const std::filesystem::path& data_root);

// The first voxel where two sorted brick streams differ, as "voxel (x, y, z) ...", or
// empty when they are equal.
std::string first_difference(const std::vector<Brick>& expected, const std::vector<Brick>& got);

}  // namespace ssv
