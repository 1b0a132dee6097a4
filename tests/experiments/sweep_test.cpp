// The sweep runner: enumeration, shards, resume, caching, and config errors.
#include "experiments/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/atomic_file.h"
#include "common/errors.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

nlohmann::json small_config() {
  return nlohmann::json::parse(R"({
    "name": "t", "datasets": ["proc:plant", "proc:atrium"], "levels": [5, 6],
    "structures": ["svo", "svdag", "esvdag", "ussvdag", "ssvdag"],
    "axes": {"matching": ["exact", "paper"], "pointer_compaction": [true, false]},
    "trace": {"backends": ["cpu"], "cameras": ["overview"], "width": 16, "height": 12, "frames": 1,
              "structures": ["svdag", "ssvdag"]},
    "repeats": {"calibrations": 1}
  })");
}

class Sweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_sweep_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  SweepOptions options() {
    SweepOptions o;
    o.out = dir_;
    return o;
  }
  size_t record_count() {
    size_t n = 0;
    for (auto& e : fs::directory_iterator(dir_ / "records")) n += e.path().extension() == ".json";
    return n;
  }
  fs::path dir_;
};

TEST(SweepConfig, EnumeratesTheProductOfItsAxes) {
  const SweepConfig c = parse_sweep_config(small_config(), "test");
  // Per scene and level: svo 1, svdag 1 (traced), esvdag 2 (compaction), ussvdag 2
  // (matching), ssvdag 4 (matching x compaction); traces only for default options.
  EXPECT_EQ(c.runs.size(), size_t(2 * 2 * (1 + 1 + 2 + 2 + 4)));
  std::set<std::string> ids;
  for (const RunSpec& r : c.runs) ids.insert(r.run_id());
  EXPECT_EQ(ids.size(), c.runs.size()) << "run ids must be unique";
  size_t traced = 0;
  for (const RunSpec& r : c.runs) {
    traced += r.trace.has_value();
    // The record's config (and so the run id) says whether and how the run traces.
    EXPECT_EQ(r.config_json()["trace"].is_null(), !r.trace.has_value());
    if (r.trace) EXPECT_EQ(r.config_json()["trace"]["backend"], r.trace->backend);
  }
  EXPECT_EQ(traced, size_t(2 * 2 * 2));
  // The id is a function of the configuration only.
  EXPECT_EQ(parse_sweep_config(small_config(), "again").runs[3].run_id(), c.runs[3].run_id());
}

TEST(SweepConfig, RejectsBadConfigsNamingTheField) {
  auto bad = [](const char* text, const char* expect) {
    try {
      parse_sweep_config(nlohmann::json::parse(text), "cfg.json");
      ADD_FAILURE() << text;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos) << e.what();
    }
  };
  bad(R"({"levels": [5]})", "datasets");
  bad(R"({"datasets": ["proc:plant"], "levels": [1]})", "level 1");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "structures": ["octree"]})", "octree");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "axes": {"matching": ["fuzzy"]}})", "fuzzy");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "colour": 1})", "colour");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "trace": {"backends": ["vulkan"]}})", "vulkan");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "trace": {"structures": ["octree"]}})", "'octree' in trace.structures");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "trace": {"structures": ["svo"]}})", "not traversable");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "axes": {"leaf_size": [8]}})", "leaf_size");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "axes": {"leaf_size": []}})", "leaf_size");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "axes": {"placement": ["middle"]}})", "middle");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "axes": {"leaf_sizes": [2]}})", "unknown axis 'leaf_sizes'");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": {"builds": 0}})", "repeats.builds");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": {"builds": "many"}})", "repeats.builds");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": {"frames": 0}})", "repeats.frames");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": {"runs": 2}})", "repeats.runs");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": 3})", "'repeats'");
  bad(R"({"datasets": ["proc:plant"], "levels": [5], "repeats": {"frames": 4}, "trace": {"frames": 3}})",
      "trace.frames and repeats.frames differ");
}

TEST(SweepConfig, RepeatsDefaultToAutoBuildsAndFiveFramesAfterAWarmUp) {
  const auto j = nlohmann::json::parse(R"({"datasets": ["proc:plant"], "levels": [5], "structures": ["svdag"],
                                           "trace": {}})");
  const SweepConfig c = parse_sweep_config(j, "test");
  EXPECT_EQ(c.repeats.builds, 0);
  EXPECT_TRUE(c.repeats.warmup);
  ASSERT_TRUE(c.runs.at(0).trace);
  EXPECT_EQ(c.runs[0].trace->frames, 5);
  auto k = j;
  k["repeats"] = {{"builds", 2}, {"frames", 9}, {"warmup", false}};
  const SweepConfig d = parse_sweep_config(k, "test");
  EXPECT_EQ(d.repeats.builds, 2);
  EXPECT_FALSE(d.repeats.warmup);
  EXPECT_EQ(d.runs.at(0).trace->frames, 9);
  EXPECT_EQ(d.runs[0].config_json()["trace"]["frames"], 9) << "the timed frame count is part of the run id";
  k["repeats"] = {{"builds", "auto"}};
  EXPECT_EQ(parse_sweep_config(k, "test").repeats.builds, 0);
}

// "paper" resolves per format; an ablation value that equals a format's default is not
// a second run of it.
TEST(SweepConfig, LeafSizeAxisResolvesPerFormat) {
  const auto j = nlohmann::json::parse(
      R"({"datasets": ["proc:plant"], "levels": [5], "structures": ["svo", "svdag", "ssvdag"],
          "axes": {"leaf_size": ["paper", 4]}})");
  const SweepConfig c = parse_sweep_config(j, "test");
  std::map<std::string, std::set<int>> leaves;
  for (const RunSpec& r : c.runs) leaves[format_name(r.format)].insert(leaf_side(r.leaf));
  EXPECT_EQ(leaves["svdag"], (std::set<int>{2, 4}));
  EXPECT_EQ(leaves["ssvdag"], (std::set<int>{4}));
  EXPECT_EQ(c.runs.size(), 1u + 2u + 1u);
  // Only 2^3 runs name their leaf size in the run id, so 4^3 runs keep their old ids.
  for (const RunSpec& r : c.runs) EXPECT_EQ(r.config_json().contains("leaf_size"), r.format != Format::kSvo && r.leaf == LeafSize::k2);
}

TEST_F(Sweep, ResumesAndRerunsWithoutBuilding) {
  const SweepConfig c = parse_sweep_config(small_config(), "test");
  const SweepSummary first = run_sweep(c, options());
  EXPECT_EQ(first.executed, c.runs.size());
  EXPECT_EQ(first.builds, 4u);
  EXPECT_EQ(record_count(), c.runs.size());
  const SweepSummary again = run_sweep(c, options());
  EXPECT_EQ(again.executed, 0u);
  EXPECT_EQ(again.builds, 0u);
  EXPECT_EQ(again.done_before, c.runs.size());
  // An interrupted sweep: lose some records (and leave a torn temporary file behind).
  size_t removed = 0;
  for (auto& e : fs::directory_iterator(dir_ / "records"))
    if (removed < 5 && e.path().extension() == ".json") fs::remove(e.path()), ++removed;
  std::ofstream(dir_ / "records" / "deadbeef.json.tmp.1") << "{\"schema_v";
  const SweepSummary resumed = run_sweep(c, options());
  EXPECT_EQ(resumed.executed, removed);
  EXPECT_EQ(resumed.builds, 0u) << "structures come from the cache";
  EXPECT_EQ(resumed.cache_hits, removed);
  EXPECT_EQ(record_count(), c.runs.size());
  // A corrupt record is redone, not trusted.
  const fs::path some = fs::directory_iterator(dir_ / "records")->path();
  std::ofstream(some, std::ios::trunc) << "garbage";
  EXPECT_EQ(run_sweep(c, options()).executed, some.extension() == ".json" ? 1u : 0u);
}

// --force rebuilds from the mesh: neither cached structures nor the cached voxelization
// are reused; a new matching added later reuses the voxelization.
TEST_F(Sweep, ForceRevoxelizesAndNewOptionsReuseTheVoxels) {
  auto cfg_json = nlohmann::json::parse(R"({"name": "t", "datasets": ["proc:plant"], "levels": [5],
                                           "structures": ["svdag", "ussvdag"], "axes": {"matching": ["exact"]}})");
  auto from_cache = [&](const char* structure) {
    size_t n = 0, cached = 0;
    for (auto& e : fs::directory_iterator(dir_ / "records")) {
      const auto r = nlohmann::json::parse(std::ifstream(e.path()));
      if (r["config"]["structure"] != structure) continue;
      ++n;
      cached += r["build"]["voxelization_from_cache"].get<bool>();
    }
    EXPECT_GT(n, 0u);
    return cached;
  };
  run_sweep(parse_sweep_config(cfg_json, "t"), options());
  EXPECT_EQ(from_cache("svdag"), 0u);
  SweepOptions force = options();
  force.force = true;
  EXPECT_EQ(run_sweep(parse_sweep_config(cfg_json, "t"), force).builds, 1u);
  EXPECT_EQ(from_cache("svdag"), 0u) << "--force must voxelize again";
  cfg_json["axes"]["matching"] = {"exact", "symvox"};
  EXPECT_EQ(run_sweep(parse_sweep_config(cfg_json, "t"), options()).executed, 1u);
  EXPECT_EQ(from_cache("ussvdag"), 1u) << "the symvox run reuses the cached voxels";
}

TEST(SweepShards, TakeWholeGroupsBalancedByCost) {
  nlohmann::json j = small_config();
  j["datasets"] = {"proc:plant", "proc:atrium", "proc:statue"};
  j["levels"] = {5, 6, 7, 8};
  const SweepConfig c = parse_sweep_config(j, "test");
  std::map<std::pair<std::string, int>, std::vector<RunSpec>> groups;
  for (const RunSpec& r : c.runs) groups[{r.scene, r.levels}].push_back(r);
  double total = 0, biggest = 0;
  for (auto& [k, g] : groups) total += group_cost(g), biggest = std::max(biggest, group_cost(g));
  // A group of level L costs 4^L per reduction pass: exact (with the plain graph) and paper.
  EXPECT_DOUBLE_EQ(group_cost(groups[{"proc:plant", 6}]), 2.0 * 4096);
  EXPECT_DOUBLE_EQ(group_cost(groups[{"proc:plant", 7}]), 4 * group_cost(groups[{"proc:plant", 6}]));
  for (int n = 1; n <= 6; ++n) {
    std::vector<int> owner(c.runs.size(), -1);
    std::map<std::pair<std::string, int>, std::set<int>> shards_of_group;
    double max_load = 0;
    for (int i = 0; i < n; ++i) {
      const auto mine = shard_runs(c, i, n);
      EXPECT_EQ(mine, shard_runs(c, i, n)) << "deterministic";
      EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
      std::set<std::pair<std::string, int>> mine_groups;
      for (size_t r : mine) {
        EXPECT_EQ(owner[r], -1) << "run " << r << " in two shards";
        owner[r] = i;
        shards_of_group[{c.runs[r].scene, c.runs[r].levels}].insert(i);
        mine_groups.insert({c.runs[r].scene, c.runs[r].levels});
      }
      double load = 0;
      for (const auto& k : mine_groups) load += group_cost(groups[k]);
      max_load = std::max(max_load, load);
    }
    for (size_t r = 0; r < c.runs.size(); ++r) EXPECT_NE(owner[r], -1) << "run " << r << " in no shard (n=" << n << ")";
    for (const auto& [k, s] : shards_of_group) EXPECT_EQ(s.size(), 1u) << k.first << " L" << k.second << " split";
    // Greedy longest-processing-time: no shard exceeds the mean load by more than one group.
    EXPECT_LE(max_load, total / n + biggest) << "n=" << n;
  }
  // With as many shards as level-8 groups, each of those gets a shard of its own.
  for (int i = 0; i < 3; ++i) {
    std::set<int> levels;
    for (size_t r : shard_runs(c, i, 3)) levels.insert(c.runs[r].levels);
    EXPECT_EQ(levels.count(8), 1u);
    EXPECT_EQ(*levels.rbegin(), 8);
  }
  EXPECT_THROW(shard_runs(c, 2, 2), UsageError);
}

TEST_F(Sweep, ShardsPartitionTheRunsAndMergeToTheSameRecords) {
  const SweepConfig c = parse_sweep_config(small_config(), "test");
  size_t total = 0, builds = 0;
  for (int i = 0; i < 3; ++i) {
    SweepOptions o = options();
    o.shard_index = i;
    o.shard_count = 3;
    const SweepSummary s = run_sweep(c, o);
    total += s.executed;
    builds += s.builds;
  }
  EXPECT_EQ(total, c.runs.size());
  EXPECT_EQ(builds, 4u) << "each (scene, level) group is voxelized and reduced in one shard only";
  EXPECT_EQ(record_count(), c.runs.size());
  SweepOptions whole = options();
  EXPECT_EQ(run_sweep(c, whole).executed, 0u);
  // The same sweep unsharded, elsewhere: the same records but for timings and machine.
  SweepOptions one = options();
  one.out = dir_ / "unsharded";
  EXPECT_EQ(run_sweep(c, one).executed, c.runs.size());
  for (const RunSpec& r : c.runs) {
    auto a = nlohmann::json::parse(read_file(dir_ / "records" / (r.run_id() + ".json")));
    auto b = nlohmann::json::parse(read_file(one.out / "records" / (r.run_id() + ".json")));
    for (auto* j : {&a, &b}) {
      j->erase("build");
      if ((*j)["trace"].is_object())
        for (const char* k : {"frame_seconds", "frame_cpu_seconds", "warmup_frame_seconds", "median_frame_seconds",
                              "fps", "rays_per_second", "beam_setup_seconds", "splat_setup_seconds"})
          (*j)["trace"].erase(k);
      (*j)["input"].erase("path");
    }
    EXPECT_EQ(a, b) << r.run_id();
  }
  SweepOptions bad = options();
  bad.shard_index = 3;
  bad.shard_count = 3;
  EXPECT_THROW(run_sweep(c, bad), UsageError);
}

TEST_F(Sweep, RecordsCarryTheFiguresAndAgreeWithTheBuild) {
  const SweepConfig c = parse_sweep_config(small_config(), "test");
  run_sweep(c, options());
  size_t checked = 0;
  for (const RunSpec& r : c.runs) {
    const auto j = nlohmann::json::parse(read_file(dir_ / "records" / (r.run_id() + ".json")));
    EXPECT_EQ(j["schema_version"], 1);
    EXPECT_EQ(j["config"], r.config_json());
    EXPECT_TRUE(j["build"]["verified_lossless"].get<bool>());
    EXPECT_GT(j["voxels"].get<uint64_t>(), 0u);
    EXPECT_GT(j["structure"]["bytes"].get<uint64_t>(), 0u);
    EXPECT_GT(j["build"]["calibration_s"].get<double>(), 0.0);
    if (r.trace) EXPECT_GT(j["trace"]["hit_pixels"].get<uint64_t>(), 0u);
    ++checked;
  }
  EXPECT_EQ(checked, c.runs.size());
}

// Every build of a group is repeated and recorded raw, each repeat reproducing the same
// bytes; the traced structures of a view are traced in interleaved rounds.
TEST_F(Sweep, RepeatsAreRecordedRawAndTracesInterleaved) {
  for (bool warmup : {true, false}) {
    auto j = small_config();
    j["levels"] = {5};
    j["datasets"] = {"proc:plant"};
    j["trace"].erase("frames");
    j["repeats"] = {{"builds", 2}, {"frames", 3}, {"warmup", warmup}, {"calibrations", 3}};
    const SweepConfig c = parse_sweep_config(j, "test");
    SweepOptions o = options();
    o.out = dir_ / (warmup ? "warm" : "cold");
    run_sweep(c, o);
    std::map<std::string, std::vector<std::string>> rounds;  // run id -> the runs of its rounds
    std::set<size_t> positions;
    for (const RunSpec& r : c.runs) {
      const auto rec = nlohmann::json::parse(read_file(o.out / "records" / (r.run_id() + ".json")));
      const auto& b = rec["build"];
      // Two timed builds, whether or not a warm-up preceded them.
      EXPECT_EQ(b["repeats"]["timed_builds"], 2) << r.run_id();
      EXPECT_TRUE(b["repeats"]["byte_identical"].get<bool>());
      for (const char* k : {"timings_raw_s", "cpu_raw_s"})
        for (const char* stage : {"read", "voxelize", "reduce", "encode", "total"})
          EXPECT_EQ(b[k][stage].size(), 2u) << k << " " << stage;
      EXPECT_EQ(b.contains("warmup_timings_s") && b["warmup_timings_s"].is_object(), b["repeats"]["warmup"].get<bool>());
      if (!warmup) EXPECT_FALSE(b["repeats"]["warmup"].get<bool>());
      EXPECT_EQ(b["calibration_raw_s"].size(), 3u);
      EXPECT_EQ(b["calibration_cpu_raw_s"].size(), 3u);
      if (!r.trace) continue;
      const auto& t = rec["trace"];
      EXPECT_EQ(t["frame_seconds"].size(), 3u);
      EXPECT_EQ(t["frame_cpu_seconds"].size(), 3u);
      EXPECT_EQ(t["warmup_frame_seconds"].size(), warmup ? 1u : 0u);
      const auto runs = t["interleaved"]["runs"].get<std::vector<std::string>>();
      const size_t pos = t["interleaved"]["position"].get<size_t>();
      ASSERT_LT(pos, runs.size());
      EXPECT_EQ(runs[pos], r.run_id());
      positions.insert(pos);
      rounds[r.run_id()] = runs;
    }
    // svdag and ssvdag share the one view: one set of rounds, each run in its own place.
    ASSERT_EQ(rounds.size(), 2u);
    EXPECT_EQ(rounds.begin()->second, rounds.rbegin()->second);
    EXPECT_EQ(positions, (std::set<size_t>{0, 1}));
  }
}

// The root placement is an axis: each placement is its own voxelization group (its own
// cache folder), each voxelized on the grid that placement gives, and only a
// non-default placement is named in the run id.
TEST_F(Sweep, PlacementAxisVoxelizesEachPlacementOnItsOwnGrid) {
  const auto j = nlohmann::json::parse(R"({"name": "t", "datasets": ["proc:plant"], "levels": [6],
                                           "structures": ["svdag", "ssvdag"], "axes": {"placement": ["centred", "low-corner"]},
                                           "repeats": {"calibrations": 1}})");
  const SweepConfig c = parse_sweep_config(j, "test");
  ASSERT_EQ(c.runs.size(), 4u);
  for (const RunSpec& r : c.runs)
    EXPECT_EQ(r.config_json().value("placement", "centred"), placement_name(r.placement));
  EXPECT_FALSE(c.runs[0].config_json().contains("placement")) << "centred runs keep the ids they had before the axis";
  EXPECT_EQ(run_sweep(c, options()).builds, 2u);
  const TriangleSoup soup = make_procedural_scene("plant");
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  std::map<RootPlacement, uint64_t> want;
  for (RootPlacement p : {RootPlacement::kCentred, RootPlacement::kLowCorner})
    voxelize(soup, grid_for_bounds(lo, hi, 6, p), 1, [&](std::span<const Brick> b) {
      for (const Brick& x : b) want[p] += uint64_t(std::popcount(x.bits));
    });
  ASSERT_NE(want[RootPlacement::kCentred], want[RootPlacement::kLowCorner]) << "the test needs placements that differ";
  for (const RunSpec& r : c.runs) {
    const auto rec = nlohmann::json::parse(read_file(dir_ / "records" / (r.run_id() + ".json")));
    EXPECT_EQ(rec["voxels"].get<uint64_t>(), want[r.placement]) << placement_name(r.placement);
    EXPECT_TRUE(rec["build"]["verified_lossless"].get<bool>());
  }
}

TEST_F(Sweep, DryRunRunsNothing) {
  SweepOptions o = options();
  o.dry_run = true;
  const SweepSummary s = run_sweep(parse_sweep_config(small_config(), "test"), o);
  EXPECT_EQ(s.executed, 0u);
  EXPECT_FALSE(fs::exists(dir_ / "records"));
}

}  // namespace
}  // namespace ssv
