#pragma once
// The sweep runner: datasets x resolutions x structures x option axes (x trace backends
// and cameras), one JSON record per run, resumable, shardable, with structures cached
// on disk so that a finished sweep reruns without building anything.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/grid.h"
#include "structures/structure.h"

namespace ssv {

struct TraceSpec {
  std::string backend;  // cpu | gl
  std::string camera;
  int width = 256, height = 144;
  int frames = 5;  // timed frames (config `repeats.frames`, or `trace.frames`), after the warm-up
                   // frame; interleaved with the other structures of the same view
  bool shadows = true;
  bool accuracy = false;  // also compare the cpu backend's rays with Embree on the mesh
};

// One point of the sweep. Its canonical JSON (config_json) names it: run_id is its hash.
struct RunSpec {
  std::string scene;
  int levels = 0;
  Format format = Format::kSvdag;
  Matching matching = Matching::kIdentity;
  std::optional<Ordering> ordering;  // compact formats
  bool compaction = true;            // compact formats
  LeafSize leaf = LeafSize::k4;      // DAG formats (resolved: the paper default or an ablation)
  std::optional<TraceSpec> trace;
  bool reference_storage = false;    // also measure OpenVDB / zstd-SVO storage of the voxels
  RootPlacement placement = RootPlacement::kCentred;  // where the root cube sits on the bounding box

  nlohmann::json config_json() const;
  std::string run_id() const;
};

// How often each timed quantity is measured (config `repeats`). Every repeat is recorded
// raw; `timings_s` and `median_frame_seconds` are the medians.
struct Repeats {
  // Timed builds of each (scene, levels) group; 0 = auto: 3 where the group's first build
  // took under kWarmupBuildSeconds, else 1.
  int builds = 0;
  // A first build under kWarmupBuildSeconds is a warm-up (not counted), as is one frame of
  // each traced structure. A longer first build is the first timed build: warm-up effects
  // are small against it, and repeating a build of minutes to hours costs too much.
  bool warmup = true;
  static constexpr double kWarmupBuildSeconds = 10;
  static constexpr int kAutoBuilds = 3;
  int calibrations = 3;  // runs of the calibration workload, at the sweep's start
};

struct SweepConfig {
  std::string name;
  std::vector<RunSpec> runs;  // in a fixed order: shards and resumes rely on it
  int threads = 0;            // 0: all hardware threads
  // Above this level the voxelization is not cached (as the pointerless SVO, it is
  // gigabytes at 64K^3); every matching of a group is reduced in the same single pass
  // over the voxels either way.
  int voxel_cache_max_levels = kMaxLevels;
  Repeats repeats;
  // trace.views: a views document (the `render --views` format) replacing the built-in
  // views; empty: the built-in ones (raytrace/views/ and the generic ones).
  std::string views_json;
};

// A traced view must exercise the structure: at least this share of its pixels hit, and
// (with shadows) at least this share of the hit pixels reached by the light. The sweep
// refuses a view below either (InputError naming scene, camera, level and the fractions).
constexpr double kMinViewHitFraction = 0.30, kMinViewLitFraction = 0.05;

// Parses a sweep config; throws UsageError naming the file and the field on any problem.
SweepConfig load_sweep_config(const std::filesystem::path& file);
SweepConfig parse_sweep_config(const nlohmann::json& j, const std::string& origin);

struct SweepOptions {
  std::filesystem::path out;
  std::filesystem::path data_root;
  int shard_index = 0, shard_count = 1;
  bool force = false, dry_run = false, progress = false;
};

struct SweepSummary {
  size_t runs = 0, done_before = 0, executed = 0, builds = 0, cache_hits = 0;
  double seconds = 0;
};

SweepSummary run_sweep(const SweepConfig& cfg, const SweepOptions& opt);

// The runs that share one voxelization: same scene, resolution and root placement.
struct GroupKey {
  std::string scene;
  int levels = 0;
  RootPlacement placement = RootPlacement::kCentred;
  auto operator<=>(const GroupKey&) const = default;
};
inline GroupKey group_key(const RunSpec& r) { return {r.scene, r.levels, r.placement}; }

// Shards: a shard takes whole (scene, levels, placement) groups, so no voxelization is repeated across
// shards and no two shards write one cache folder. Groups are balanced by estimated cost
// (4^levels x the reductions the group needs: one per matching of its symmetric runs, one
// for the plain graph), greedy longest-processing-time first: the costliest group goes to
// the least loaded shard, ties by config order and shard index. The assignment depends on
// the config only (not on what is already done), so every shard computes the same one.
double group_cost(const std::vector<RunSpec>& group);
// Indices into cfg.runs of shard `index` of `count`, in config order.
std::vector<size_t> shard_runs(const SweepConfig& cfg, int index, int count);

}  // namespace ssv
