#include "experiments/reference_storage.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

#include "builders/mesh/scene_load.h"
#include "common/errors.h"
#include "structures/encode_all.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

std::filesystem::path test_tmpdir() {
  return std::filesystem::temp_directory_path() / ("ssvdag_reference_test_" + std::to_string(::getpid()));
}

struct Scene {
  int levels = 0;
  std::vector<Brick> bricks;
  uint64_t voxels = 0;
  std::vector<Structure> structures;  // svo, svdag, ssvdag
};

Scene build_scene(const TriangleSoup& soup, int levels, int threads = 2) {
  Scene s;
  s.levels = levels;
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  const GridSpec grid = grid_for_bounds(lo, hi, levels);
  const VoxelizeStats vs =
      voxelize(soup, grid, threads, [&](std::span<const Brick> b) { s.bricks.insert(s.bricks.end(), b.begin(), b.end()); });
  s.voxels = vs.voxels;
  StructureRequest req;
  req.formats = {Format::kSvo, Format::kSvdag, Format::kSsvdag};
  Reducer red(reduce_options_for(req, levels));
  red.consume(s.bricks);
  const Reducer::Result r = red.finish();
  EncodeInput in;
  in.grid = grid;
  in.voxels = r.svo.voxels;
  s.structures = encode_all(r, in, req);
  return s;
}

BrickProducer producer_of(const std::vector<Brick>& bricks) {
  return [&bricks](const BrickSink& sink) {
    // In a few runs, as the voxelizer delivers them.
    const size_t step = bricks.size() / 3 + 1;
    for (size_t i = 0; i < bricks.size(); i += step)
      sink(std::span<const Brick>(bricks).subspan(i, std::min(step, bricks.size() - i)));
  };
}

class PlantReference : public ::testing::TestWithParam<int> {};

TEST_P(PlantReference, CountsMatchAndFiguresArePlausible) {
  const int levels = GetParam();
  const Scene s = build_scene(make_procedural_scene("plant"), levels);
  ASSERT_GT(s.voxels, 0u);
  const auto tmp = test_tmpdir();
  const ReferenceStorage r = measure_reference_storage(producer_of(s.bricks), s.voxels, levels, tmp);

  EXPECT_EQ(r.voxels, s.voxels);
  EXPECT_EQ(r.levels, levels);
  EXPECT_GT(r.openvdb_leaf_nodes, 0u);
  EXPECT_GT(r.openvdb_file_bytes, 0u);
  EXPECT_GT(r.openvdb_memory_bytes, 0u);
  EXPECT_GT(r.openvdb_file_bits_per_voxel, 0.1);
  EXPECT_LT(r.openvdb_file_bits_per_voxel, 64.0);
  EXPECT_GT(r.openvdb_memory_bits_per_voxel, 0.1);
  EXPECT_LT(r.openvdb_memory_bits_per_voxel, 256.0);
  EXPECT_GT(r.openvdb_file_uncompressed_bytes, 0u);
  EXPECT_NEAR(r.openvdb_file_bits_per_voxel, 8.0 * double(r.openvdb_file_bytes) / double(s.voxels), 1e-9);

  // zstd over the very SVO node data the encoder produced; the round trip is checked inside.
  const Structure& svo = s.structures[0];
  EXPECT_EQ(r.svo_bytes, svo.info().data_bytes);
  EXPECT_EQ(r.svo_zstd_level, kDefaultSvoZstdLevel);
  EXPECT_GT(r.svo_zstd_bytes, 0u);
  EXPECT_LT(r.svo_zstd_bytes, r.svo_bytes);
  EXPECT_GT(r.svo_zstd_bits_per_voxel, 0.01);
  EXPECT_LT(r.svo_zstd_bits_per_voxel, svo.info().bits_per_voxel());
  EXPECT_FALSE(r.zstd_version.empty());
  EXPECT_FALSE(r.openvdb_version.empty());

  // No temporary file is left behind.
  EXPECT_TRUE(std::filesystem::is_empty(tmp));
  std::filesystem::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(Levels, PlantReference, ::testing::Values(7, 8));

TEST(ReferenceStorage, SameFiguresFromAnyStructure) {
  const Scene s = build_scene(make_procedural_scene("plant"), 7);
  const auto tmp = test_tmpdir();
  const ReferenceStorage ref = measure_reference_storage(producer_of(s.bricks), s.voxels, 7, tmp);
  for (const Structure& st : s.structures) {
    const ReferenceStorage r = reference_storage(st, tmp);
    EXPECT_EQ(r.voxels, ref.voxels) << format_name(st.info().format);
    EXPECT_EQ(r.openvdb_file_bytes, ref.openvdb_file_bytes) << format_name(st.info().format);
    EXPECT_EQ(r.openvdb_memory_bytes, ref.openvdb_memory_bytes) << format_name(st.info().format);
    EXPECT_EQ(r.svo_bytes, ref.svo_bytes) << format_name(st.info().format);
    EXPECT_EQ(r.svo_zstd_bytes, ref.svo_zstd_bytes) << format_name(st.info().format);
  }
  std::filesystem::remove_all(tmp);
}

TEST(ReferenceStorage, WrongVoxelCountThrows) {
  const Scene s = build_scene(make_procedural_scene("plant"), 7);
  const auto tmp = test_tmpdir();
  EXPECT_THROW(measure_reference_storage(producer_of(s.bricks), s.voxels + 1, 7, tmp), VerifyError);
  EXPECT_THROW(measure_reference_storage(producer_of(s.bricks), s.voxels - 1, 7, tmp), VerifyError);
  std::filesystem::remove_all(tmp);
}

TEST(ReferenceStorage, ExactVoxelSetAndPrunedTiles) {
  // A full 16^3 block (whole 8^3 leaves collapse to tiles when pruned) plus a sparse shell:
  // the counts and the set hash must hold with and without pruning.
  std::vector<uint64_t> codes = test::make_grid(test::GridKind::kSphereShell, 6, 0);
  for (uint32_t z = 0; z < 16; ++z)
    for (uint32_t y = 0; y < 16; ++y)
      for (uint32_t x = 0; x < 16; ++x) codes.push_back(morton_encode(x, y, z));
  const std::vector<Brick> bricks = test::to_bricks(codes);
  uint64_t voxels = 0;
  for (const Brick& b : bricks) voxels += uint64_t(std::popcount(b.bits));
  const auto tmp = test_tmpdir();
  for (bool prune : {true, false}) {
    ReferenceOptions opt;
    opt.openvdb_prune = prune;
    opt.zstd_level = 3;
    const ReferenceStorage r = measure_reference_storage(producer_of(bricks), voxels, 6, tmp, opt);
    EXPECT_EQ(r.voxels, voxels);
    EXPECT_EQ(r.svo_zstd_level, 3);
    if (prune) EXPECT_GE(r.openvdb_active_tiles, 8u);  // the 2x2x2 full leaves of the block
    else EXPECT_EQ(r.openvdb_active_tiles, 0u);
  }
  std::filesystem::remove_all(tmp);
}

TEST(ReferenceStorage, JsonHasTheRecordFields) {
  const Scene s = build_scene(make_procedural_scene("plant"), 7);
  const auto tmp = test_tmpdir();
  const nlohmann::json j = measure_reference_storage(producer_of(s.bricks), s.voxels, 7, tmp).to_json();
  for (const char* k : {"openvdb_file_bits_per_voxel", "openvdb_memory_bits_per_voxel", "svo_zstd_bits_per_voxel",
                        "svo_zstd_level", "openvdb_file_bytes", "openvdb_memory_bytes", "svo_zstd_bytes"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["svo_zstd_level"].is_number_integer());
  EXPECT_EQ(j["svo_zstd_level"].get<int>(), kDefaultSvoZstdLevel);
  std::filesystem::remove_all(tmp);
}

TEST(ReferenceStorage, MaxZstdLevelOnRequest) {
  const Scene s = build_scene(make_procedural_scene("plant"), 7);
  ReferenceStorage dflt, max;
  measure_svo_zstd(s.structures[0], 0, dflt);
  measure_svo_zstd(s.structures[0], -1, max);
  EXPECT_EQ(dflt.svo_zstd_level, kDefaultSvoZstdLevel);
  EXPECT_GE(max.svo_zstd_level, 20);  // ZSTD_maxCLevel(): 22 in every zstd since 0.8
  EXPECT_EQ(max.svo_bytes, s.structures[0].info().data_bytes);
  EXPECT_GT(max.svo_zstd_bytes, 0u);
}

TEST(ReferenceStorage, BadOptionsThrow) {
  const Scene s = build_scene(make_procedural_scene("plant"), 7);
  const auto tmp = test_tmpdir();
  ReferenceOptions opt;
  opt.zstd_level = 99;
  EXPECT_THROW(measure_reference_storage(producer_of(s.bricks), s.voxels, 7, tmp, opt), UsageError);
  ReferenceStorage out;
  EXPECT_THROW(measure_svo_zstd(s.structures[1], 3, out), UsageError);  // an svdag, not an svo
  // Bricks outside the stated grid.
  EXPECT_THROW(measure_reference_storage(producer_of(s.bricks), s.voxels, 3, tmp), InputError);
  std::filesystem::remove_all(tmp);
}

// The figures of the report on a real mesh, run on request only:
//   SSVDAG_REFERENCE_SCENE=conference/conference.obj.gz SSVDAG_REFERENCE_LEVELS=11,12 \
//   [SSVDAG_REFERENCE_ZSTD_LEVELS=19,22] ssvdag_tests --gtest_filter='*MeshFiguresOnRequest*'
// Prints one JSON line per level (and zstd level) on stdout.
std::vector<int> int_list(const char* s) {
  std::vector<int> v;
  std::stringstream ss(s ? s : "");
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) v.push_back(std::stoi(item));
  return v;
}

TEST(ReferenceStorage, MeshFiguresOnRequest) {
  const char* spec = std::getenv("SSVDAG_REFERENCE_SCENE");
  if (!spec) GTEST_SKIP() << "set SSVDAG_REFERENCE_SCENE to measure a mesh";
  std::vector<int> levels = int_list(std::getenv("SSVDAG_REFERENCE_LEVELS"));
  if (levels.empty()) levels = {11};
  std::vector<int> zstd_levels = int_list(std::getenv("SSVDAG_REFERENCE_ZSTD_LEVELS"));
  if (zstd_levels.empty()) zstd_levels = {0};
  const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  SceneInfo info;
  const TriangleSoup soup = load_scene(spec, default_data_root(), &info);
  const auto tmp = test_tmpdir();
  for (int L : levels) {
    std::array<double, 3> lo, hi;
    soup.bounds(lo, hi);
    const GridSpec grid = grid_for_bounds(lo, hi, L);
    uint64_t voxels = 0;
    voxelize(soup, grid, threads, [&](std::span<const Brick> b) {
      for (const Brick& x : b) voxels += uint64_t(std::popcount(x.bits));
    });
    for (int zl : zstd_levels) {
      ReferenceOptions opt;
      opt.zstd_level = zl;
      const auto t0 = std::chrono::steady_clock::now();
      // Voxelized again inside, streamed straight into the grid and the SVO reducer.
      const ReferenceStorage r = measure_reference_storage(
          [&](const BrickSink& sink) { voxelize(soup, grid, threads, sink); }, voxels, L, tmp, opt);
      const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::json j = r.to_json();
      j["scene"] = spec;
      j["total_s"] = total;
      std::cout << j.dump() << std::endl;
      EXPECT_EQ(r.voxels, voxels);
    }
  }
  std::filesystem::remove_all(tmp);
}

}  // namespace
}  // namespace ssv
