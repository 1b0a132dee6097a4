// Named views: every shipped mesh has its own (overview, closeup, and center inside the
// architectural scenes), interior views keep their light inside the scene, and the light
// of an interior view reaches the surfaces around it (shadow rays stop at the light).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "raytrace/render/render.h"
#include "structures/encode_all.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

struct ShippedScene {
  const char* spec;  // as the sweep configs name it, relative to the data root
  bool architectural;
};

const ShippedScene kShipped[] = {
    {"conference/conference.obj.gz", true},       {"crytek-sponza/crytek-sponza.obj.gz", true},
    {"sibenik/sibenik.obj", true},                {"sponza-dabrovic/sponza.obj.zip", true},
    {"openfoam-motorbike/motorBike.obj.gz", false}, {"stanford-bunny/stanford-bunny.obj", false},
    {"stanford-dragon/dragon_vrip_res3.ply", false}, {"stanford-armadillo/armadillo.obj", false},
};

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST(NamedViews, EveryShippedMeshHasItsOwnViews) {
  for (const ShippedScene& s : kShipped) {
    const auto own = own_view_names(s.spec);
    EXPECT_TRUE(has(own, "overview")) << s.spec;
    EXPECT_TRUE(has(own, "closeup")) << s.spec;
    EXPECT_EQ(has(own, "center"), s.architectural) << s.spec;
    // Found the same way by an absolute path and by another compression of the mesh.
    EXPECT_EQ(own_view_names("/data/meshes/" + std::string(s.spec) + ".gz"), own) << s.spec;
    for (const auto& n : own) {
      const View v = named_view(s.spec, n);
      EXPECT_EQ(v.name, n);
      EXPECT_NE(v.eye, v.target) << s.spec << " " << n;
      EXPECT_EQ(v.interior, s.architectural) << s.spec << " " << n << ": interior views are the buildings'";
    }
  }
  // A mesh that ships nowhere gets the generic views only.
  EXPECT_TRUE(own_view_names("elsewhere/mine.obj").empty());
  EXPECT_EQ(named_view("elsewhere/mine.obj", "overview").eye, named_view("", "overview").eye);
}

// Each file of raytrace/views is one scene, valid, and compiled into the binary (a file
// added without re-running CMake would be missing here).
TEST(NamedViews, EveryViewsFileParsesAndIsEmbedded) {
  const fs::path dir = fs::path(SSVDAG_SOURCE_DIR) / "raytrace" / "views";
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    ++files;
    const auto doc = nlohmann::json::parse(read_file(e.path()));
    ASSERT_EQ(doc.size(), 1u) << e.path() << ": one scene per file";
    const std::string scene = doc.begin().key();
    EXPECT_EQ(scene, e.path().stem().string()) << "the file is named after its scene";
    std::vector<std::string> names;
    for (auto& [n, v] : doc.begin().value().items()) names.push_back(n);
    auto own = own_view_names(scene + "/mesh.obj");
    std::sort(names.begin(), names.end());
    std::sort(own.begin(), own.end());
    EXPECT_EQ(own, names) << e.path() << " is not the embedded version: re-run CMake";
  }
  EXPECT_EQ(files, std::size(kShipped));
}

TEST(NamedViews, MisspeltFieldsAndBadDocumentsAreUsageErrors) {
  EXPECT_THROW(named_view("s", "v", R"({"s": {"v": {"eye": [0, 0, 0], "target": [1, 1, 1], "fv": 30}}})"), UsageError);
  EXPECT_THROW(named_view("s", "v", R"({"s": {"v": {"eye": [0, 0], "target": [1, 1, 1]}}})"), UsageError);
  EXPECT_THROW(named_view("s", "v", R"({"s": [1]})"), UsageError);
  EXPECT_THROW(named_view("s", "v", "{"), UsageError);
  EXPECT_THROW(named_view("conference/conference.obj.gz", "center-of-nothing"), UsageError);
}

fs::path shipped_data_root() {
  if (const char* env = std::getenv("SSVDAG_DATA"); env && *env) return env;
  return fs::path(SSVDAG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes";
}

// Root-cube bounds of a scene: where grid_for_bounds puts its mesh.
void cube_bounds(const TriangleSoup& soup, std::array<double, 3>& lo, std::array<double, 3>& hi) {
  soup.bounds(lo, hi);
  const GridSpec g = grid_for_bounds(lo, hi, 8);
  for (int a = 0; a < 3; ++a) lo[a] = (lo[a] - g.origin[a]) / g.size, hi[a] = (hi[a] - g.origin[a]) / g.size;
}

bool inside(const std::array<double, 3>& p, const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] > lo[a] && p[a] < hi[a])) return false;
  return true;
}

TEST(NamedViews, InteriorViewsHaveTheirEyeAndLightInsideTheScene) {
  const fs::path root = shipped_data_root();
  if (!fs::exists(root)) GTEST_SKIP() << "no mesh data at " << root;
  for (const ShippedScene& s : kShipped) {
    if (!s.architectural) continue;
    const TriangleSoup soup = load_scene(s.spec, root, nullptr);
    std::array<double, 3> lo, hi;
    cube_bounds(soup, lo, hi);
    for (const auto& n : own_view_names(s.spec)) {
      const View v = named_view(s.spec, n);
      if (!v.interior) continue;
      EXPECT_TRUE(inside(v.light, lo, hi)) << s.spec << " " << n << ": light outside the building";
      EXPECT_TRUE(inside(v.eye, lo, hi)) << s.spec << " " << n << ": eye outside the building";
    }
  }
}

Structure svdag_of(const TriangleSoup& soup, GridSpec g) {
  StructureRequest req;
  req.formats = {Format::kSvdag};
  Reducer red(reduce_options_for(req, g.levels));
  voxelize(soup, g, 2, [&](std::span<const Brick> b) { red.consume(b); });
  const auto r = red.finish();
  return std::move(encode_all(r, EncodeInput{g, r.svo.voxels}, req)[0]);
}

TEST(InteriorLight, ReachesTheAtriumFromInside) {
  const TriangleSoup soup = make_procedural_scene("atrium");
  std::array<double, 3> lo0, hi0;
  soup.bounds(lo0, hi0);
  const View v = named_view("proc:atrium", "inside");
  ASSERT_TRUE(v.interior);
  std::array<double, 3> lo, hi;
  cube_bounds(soup, lo, hi);
  ASSERT_TRUE(inside(v.light, lo, hi));
  RenderRequest req;
  req.width = 96;
  req.height = 54;
  req.threads = 2;
  req.view = v;
  const RenderOutput o = render_cpu(svdag_of(soup, grid_for_bounds(lo0, hi0, 7)), req);
  EXPECT_GT(hit_fraction(o), 0.3);
  EXPECT_GT(o.lit_pixels, 0u);
  EXPECT_GT(lit_fraction(o), 0.05);
  EXPECT_LT(lit_fraction(o), 1.0) << "the fountain and the arcades cast shadows";
}

// A closed box seen from inside with the light inside: every shadow ray ends at the light
// (t = 1) before the wall behind it, so every wall pixel is lit. A shadow ray that ran on
// past the light would hit the far wall and leave the room dark.
TEST(InteriorLight, ShadowRaysStopAtTheLight) {
  TriangleSoup box;
  for (int i = 0; i < 8; ++i) box.vertices.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  const uint32_t quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& q : quads) box.triangles.push_back({q[0], q[1], q[2]}), box.triangles.push_back({q[0], q[2], q[3]});
  RenderRequest req;
  req.width = 64;
  req.height = 36;
  req.threads = 2;
  // The unit box in a grid of side 1.5: its walls lie in [1/6, 5/6] of the root cube.
  GridSpec g;
  g.levels = 6;
  g.origin = {-0.25, -0.25, -0.25};
  g.size = 1.5;
  req.view.eye = {0.35, 0.45, 0.47};
  req.view.target = {0.8, 0.5, 0.55};
  req.view.fov_y_deg = 80;
  req.view.light = {0.5, 0.55, 0.5};
  const RenderOutput o = render_cpu(svdag_of(box, g), req);
  EXPECT_EQ(o.hit_pixels, o.primary_rays) << "closed box: every primary ray hits a wall";
  EXPECT_EQ(o.lit_pixels, o.shadow_rays);
  EXPECT_EQ(o.shadow_rays, o.hit_pixels);
}

}  // namespace
}  // namespace ssv
