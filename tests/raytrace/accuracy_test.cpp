// The voxel tracer against the exact mesh (Embree): on a smooth closed surface the depth
// error in scene-diagonal units halves with each level, and hit/miss agree almost
// everywhere; plus the Embree scene's own geometry and the comparison's bookkeeping.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/test_exe.h"
#include "builders/mesh/scene_load.h"
#include "raytrace/accuracy/accuracy.h"
#include "raytrace/accuracy/embree_scene.h"
#include "common/errors.h"

namespace ssv {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

SsvRay grid_ray(float ox, float oy, float oz, float dx, float dy, float dz) {
  SsvRay r;
  r.ox = ox, r.oy = oy, r.oz = oz, r.dx = dx, r.dy = dy, r.dz = dz;
  r.ix = 1.0f / dx, r.iy = 1.0f / dy, r.iz = 1.0f / dz;
  r.tmax = kInf;
  return r;
}

// One square in world space [0,2]^2 at z = 1, with a point at z = 0 and z = 2 so the
// root cube is [0,2]^3 (centred on the bounds, side = largest extent).
TriangleSoup square_soup() {
  TriangleSoup s;
  s.vertices = {{0, 0, 1}, {2, 0, 1}, {2, 2, 1}, {0, 2, 1}, {1, 1, 0}, {1, 1, 2}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 4, 5}};  // the last one is degenerate (keeps the bounds)
  return s;
}

TEST(EmbreeScene, HitsTheMeshInGridSpaceWithTheRaysParameter) {
  const TriangleSoup soup = square_soup();
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  const GridSpec g = grid_for_bounds(lo, hi, 4);  // 16 voxels over 2 world units: z = 1 is grid z = 8
  const EmbreeScene scene(soup, g, 1);
  EXPECT_EQ(scene.triangles(), 3u);
  const std::vector<SsvRay> rays = {grid_ray(4, 5, -2, 0, 0, 1),     // hits at z = 8: t = 10
                                    grid_ray(4, 5, -2, 0, 0, 0.5f),  // half speed: t = 20
                                    grid_ray(4, 5, 20, 0, 0, -3),    // from above: t = 4
                                    grid_ray(20, 5, -2, 0, 0, 1),    // beside the square
                                    grid_ray(4, 5, -2, 0, 0, -1)};   // away from it
  for (EmbreeMode mode : {EmbreeMode::kSingle, EmbreeMode::kPacket16}) {
    const auto t = scene.intersect(rays, 2, 2, mode);
    ASSERT_EQ(t.size(), rays.size());
    EXPECT_NEAR(t[0], 10.0f, 1e-4f) << embree_mode_name(mode);
    EXPECT_NEAR(t[1], 20.0f, 1e-4f);
    EXPECT_NEAR(t[2], 4.0f, 1e-4f);
    EXPECT_EQ(t[3], kInf);
    EXPECT_EQ(t[4], kInf);
  }
}

TEST(Accuracy, CompareHitsCountsAndMeasuresAlongTheRay) {
  std::vector<SsvRay> rays(5, grid_ray(0, 0, 0, 3, 0, 4));  // |d| = 5
  std::vector<SsvHit> v(5);
  for (auto& h : v) h = SsvHit{};
  std::vector<float> m = {2.0f, 1.0f, kInf, 3.0f, kInf};
  v[0].hit = 1, v[0].t = 1.9f;  // 0.1 early: -0.5 voxels
  v[1].hit = 1, v[1].t = 1.1f;  // 0.1 late: +0.5 voxels
  v[2].hit = 1, v[2].t = 4.0f;  // voxel only
  // v[3]: mesh only, v[4]: both miss
  const HitComparison c = compare_hits(rays, v, m, 10.0);
  EXPECT_EQ(c.pixels, 5u);
  EXPECT_EQ(c.both_hit, 2u);
  EXPECT_EQ(c.voxel_only, 1u);
  EXPECT_EQ(c.mesh_only, 1u);
  EXPECT_EQ(c.both_miss, 1u);
  EXPECT_DOUBLE_EQ(c.agreement(), 0.6);
  EXPECT_NEAR(c.voxels.mean, 0.5, 1e-5);
  EXPECT_NEAR(c.voxels.signed_mean, 0.0, 1e-5);
  EXPECT_NEAR(c.voxels.max, 0.5, 1e-5);
  EXPECT_NEAR(c.voxels.p99, 0.5, 1e-5);
  EXPECT_NEAR(c.diagonal.mean, 0.05, 1e-6);
}

// The planar bound split: a ray along -z (|d| = 2) onto a floor with normal +z has the
// bound |n|_1 / |n.d| = 1 voxel; onto a 45-degree surface (n = (0, s, s), s = 1/sqrt 2)
// the bound is sqrt 2 / s = 2 voxels. Errors up to the bound are quantisation of the
// surface hit; one past it was set by other geometry.
TEST(Accuracy, CompareHitsSplitsErrorsAtThePlanarBound) {
  const float s = float(1.0 / std::sqrt(2.0));
  std::vector<SsvRay> rays(5, grid_ray(0, 0, 10, 0, 0, -2));
  std::vector<SsvHit> v(5);
  for (auto& h : v) h = SsvHit{};
  std::vector<float> m = {4.0f, 4.0f, 4.0f, 4.0f, 4.0f};
  std::vector<std::array<float, 3>> n = {{0, 0, 1}, {0, 0, 1}, {0, s, s}, {0, s, s}, {0, 0, 0}};
  v[0].hit = 1, v[0].t = 3.75f;  // 0.5 voxels before the floor: within its bound of 1
  v[1].hit = 1, v[1].t = 2.5f;   // 3 voxels before: other geometry
  v[2].hit = 1, v[2].t = 3.25f;  // 1.5 voxels before the slope: within its bound of 2
  v[3].hit = 1, v[3].t = 2.75f;  // 2.5 voxels: past it
  v[4].hit = 1, v[4].t = 3.0f;   // no normal (a degenerate triangle): in neither share
  const HitComparison c = compare_hits(rays, v, m, 100.0, n);
  EXPECT_EQ(c.both_hit, 5u);
  EXPECT_EQ(c.bound.within, 2u);
  EXPECT_EQ(c.bound.beyond, 2u);
  EXPECT_DOUBLE_EQ(c.bound.beyond_share(), 0.5);
  EXPECT_NEAR(c.bound.within_voxels.mean, 1.0, 1e-5);   // (0.5 + 1.5) / 2
  EXPECT_NEAR(c.bound.beyond_voxels.mean, 2.75, 1e-5);  // (3 + 2.5) / 2
  EXPECT_NEAR(c.bound.beyond_voxels.max, 3.0, 1e-5);
  EXPECT_NEAR(c.bound.bound_voxels.mean, 1.5, 1e-5);    // bounds 1, 1, 2, 2
  EXPECT_NEAR(c.bound.beyond_diagonal.mean, 0.0275, 1e-6);
  EXPECT_NEAR(c.bound.beyond_error_share, 5.5 / 7.5, 1e-6);
  // Without normals there is no split.
  const HitComparison none = compare_hits(rays, v, m, 100.0);
  EXPECT_EQ(none.bound.within + none.bound.beyond, 0u);
  EXPECT_THROW(compare_hits(rays, v, m, 100.0, std::span(n).first(3)), UsageError);
}

// proc:statue at levels 6..9: the voxel surface is within about a voxel of the mesh, so
// the error in scene-diagonal units halves per level.
TEST(Accuracy, StatueDepthErrorHalvesPerLevel) {
  const TriangleSoup soup = make_procedural_scene("statue");
  AccuracyRequest req;
  req.view = named_view("proc:statue", "closeup");  // the statue fills about 2/3 of the image
  req.width = 96;
  req.height = 64;
  req.frames = 1;
  req.threads = 2;
  std::vector<AccuracyLevel> runs;
  for (int l = 6; l <= 9; ++l) {
    runs.push_back(run_accuracy_level(soup, l, Format::kSsvdag, req, 2));
    const HitComparison& c = runs.back().result.cmp;
    std::printf("level %d: agreement %.4f (voxel-only %llu, mesh-only %llu of %llu), error %.4f voxels "
                "(signed %.4f, p99 %.3f, max %.3f), %.3e diagonals\n",
                l, c.agreement(), (unsigned long long)c.voxel_only, (unsigned long long)c.mesh_only,
                (unsigned long long)c.pixels, c.voxels.mean, c.voxels.signed_mean, c.voxels.p99, c.voxels.max,
                c.diagonal.mean);
    EXPECT_FALSE(runs.back().result.bound_reached);
    EXPECT_GT(c.both_hit, c.pixels / 2) << "the statue should fill most of the image";
    // The voxel surface contains the mesh surface, so the voxel hit comes first.
    EXPECT_LT(c.voxels.signed_mean, 0.0);
    // About a voxel of error at every level (1.18 to 1.30 observed), and rays that hit the
    // mesh always hit its conservative voxelization (none missed observed).
    EXPECT_GT(c.voxels.mean, 0.5);
    EXPECT_LT(c.voxels.mean, 2.0);
    EXPECT_LE(c.mesh_only, c.pixels / 1000);
  }
  for (size_t i = 0; i + 1 < runs.size(); ++i) {
    const double ratio = runs[i].result.cmp.diagonal.mean / runs[i + 1].result.cmp.diagonal.mean;
    std::printf("error ratio level %d / level %d: %.3f\n", runs[i].levels, runs[i + 1].levels, ratio);
    // 1.90, 1.93, 1.98 observed.
    EXPECT_GE(ratio, 1.6) << "levels " << runs[i].levels << "/" << runs[i + 1].levels;
    EXPECT_LE(ratio, 2.4) << "levels " << runs[i].levels << "/" << runs[i + 1].levels;
  }
  EXPECT_GT(runs.back().result.cmp.agreement(), 0.95);  // 0.9915 observed
}

// The command: one JSON record per level with the figures; usage errors exit 2.
std::pair<int, std::string> run_exe(const std::string& args) {
  const auto r = ssv::test::run_ssvdag(args);
  return {r.code, r.out};
}

TEST(AccuracyCli, OneJsonRecordPerLevel) {
  const auto [code, out] = run_exe("accuracy proc:statue --levels 5,6 --width 40 --height 30 --frames 2 --threads 2 "
                                   "--camera closeup --json");
  ASSERT_EQ(code, 0) << out;
  std::istringstream lines(out);
  std::vector<nlohmann::json> recs;
  for (std::string line; std::getline(lines, line);) recs.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(recs.size(), 2u) << out;
  for (int i = 0; i < 2; ++i) {
    const auto& j = recs[size_t(i)];
    EXPECT_EQ(j["scene"], "proc:statue");
    EXPECT_EQ(j["level"], 5 + i);
    EXPECT_EQ(j["resolution"], 32 << i);
    EXPECT_EQ(j["structure"], "ssvdag");
    EXPECT_EQ(j["camera"], "closeup");
    EXPECT_EQ(j["pixels"], 1200);
    EXPECT_EQ(j["both_hit"].get<int>() + j["both_miss"].get<int>() + j["voxel_only"].get<int>() +
                  j["mesh_only"].get<int>(),
              1200);
    EXPECT_EQ(j["voxel_frame_seconds"].size(), 2u);
    EXPECT_GT(j["voxels"].get<uint64_t>(), 0u);
    for (const char* k : {"mean", "signed_mean", "median", "p99", "max"}) {
      EXPECT_TRUE(j["depth_error_voxels"].contains(k)) << k;
      EXPECT_TRUE(j["depth_error_diagonal"].contains(k)) << k;
    }
    EXPECT_GT(j["voxel_rays_per_second"].get<double>(), 0);
    EXPECT_GT(j["mesh_rays_per_second"].get<double>(), 0);
    EXPECT_GT(j["voxel_over_mesh_time"].get<double>(), 0);
    EXPECT_FALSE(j["tool"]["git_revision"].get<std::string>().empty());
    EXPECT_GT(j["machine"]["hardware_threads"].get<unsigned>(), 0u);
  }
  // Every record says how its errors split at the planar bound.
  for (const auto& j : recs) {
    const auto& b = j["planar_bound"];
    EXPECT_LE(b["within"].get<uint64_t>() + b["beyond"].get<uint64_t>(), j["both_hit"].get<uint64_t>());
    EXPECT_GT(b["within"].get<uint64_t>(), 0u);
    EXPECT_GE(b["beyond_share"].get<double>(), 0.0);
    EXPECT_LE(b["beyond_share"].get<double>(), 1.0);
  }
  EXPECT_EQ(run_exe("accuracy proc:statue --levels 5 --structure svo").first, 2);
  EXPECT_EQ(run_exe("accuracy proc:statue --levels 5,x").first, 2);
  EXPECT_EQ(run_exe("accuracy proc:statue --levels 5 --camera nowhere").first, 2);
  EXPECT_EQ(run_exe("accuracy proc:nothing --levels 5").first, 3);
}

// --hits-csv: one row per pixel per level, with the header accuracy_hits.py reads, and the
// rows' hits agreeing with the record's counts.
TEST(AccuracyCli, HitsCsvHasOneRowPerPixelPerLevel) {
  const std::string prefix = (std::filesystem::temp_directory_path() /
                              ("ssvdag-hits-" + std::to_string(::getpid()))).string();
  const auto [code, out] = run_exe("accuracy proc:statue --levels 5,6 --width 20 --height 10 --frames 1 --threads 2 "
                                   "--camera closeup --json --hits-csv " + prefix);
  ASSERT_EQ(code, 0) << out;
  std::istringstream lines(out);
  for (int l = 5; l <= 6; ++l) {
    std::string rec_line;
    ASSERT_TRUE(std::getline(lines, rec_line));
    const auto rec = nlohmann::json::parse(rec_line);
    const std::string path = prefix + "-L" + std::to_string(l) + ".csv";
    std::ifstream f(path);
    ASSERT_TRUE(f) << path;
    std::string header;
    std::getline(f, header);
    EXPECT_EQ(header, "x,y,t_voxel,t_mesh,dir_length,dir_x,dir_y,dir_z,mesh_nx,mesh_ny,mesh_nz,mesh_hit_x,mesh_hit_y,mesh_hit_z");
    uint64_t rows = 0, both = 0;
    for (std::string row; std::getline(f, row); ++rows) {
      std::istringstream cells(row);
      std::vector<double> v;
      for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_EQ(v.size(), 14u) << row;
      EXPECT_EQ(v[0], double(rows % 20));
      EXPECT_EQ(v[1], double(rows / 20));
      if (v[2] >= 0 && v[3] >= 0) ++both;
    }
    EXPECT_EQ(rows, 200u);
    EXPECT_EQ(both, rec["both_hit"].get<uint64_t>());
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace ssv
