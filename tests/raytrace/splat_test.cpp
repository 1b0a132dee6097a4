// The CPU tracer's splat pass for primary rays (raytrace/cpu/splat.h): started where it
// says, every pixel's walk finds the voxel, time and face of the walk from the grid
// entry, on every traversable format, from eyes outside, on and inside the cube and
// next to a voxel, in one band of rows or several; and it saves steps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/errors.h"
#include "common/morton.h"
#include "raytrace/render/render.h"
#include "tests/test_build.h"
#include "tests/test_formats.h"
#include "tests/test_grids.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

using test::GridKind;

void expect_same_walk(const SsvHit& cold, const SsvHit& splat, const std::string& what) {
  ASSERT_EQ(splat.bound_reached, 0u) << what;
  // A start rounded into the voxel hit costs one iteration, then walks from the entry.
  ASSERT_LE(splat.iterations, cold.iterations + 1) << what;
  ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(cold, splat, what));
}

// Renders with no start pass and with the splat, and compares every pixel.
void compare(const Structure& s, RenderRequest req, const std::string& what, uint64_t& steps_cold, uint64_t& steps_splat) {
  req.shadows = false;
  req.beam = false;
  const RenderOutput a = render_cpu(s, req);
  req.beam = true;
  req.splat = true;
  const RenderOutput b = render_cpu(s, req);
  ASSERT_FALSE(a.splat);
  ASSERT_TRUE(b.splat);
  ASSERT_STREQ(start_pass_name(b), "splat");
  ASSERT_EQ(a.hits.size(), b.hits.size());
  for (size_t i = 0; i < a.hits.size(); ++i) {
    ASSERT_NO_FATAL_FAILURE(expect_same_walk(a.hits[i], b.hits[i], what + " pixel " + std::to_string(i)));
    steps_cold += a.hits[i].iterations;
    steps_splat += b.hits[i].iterations;
  }
}

TEST(Splat, NeverChangesAPixelOnAnyFormat) {
  uint64_t cold = 0, splat = 0;
  int compared = 0;
  for (const char* scene : {"plant", "atrium"})
    for (int levels : {8, 10}) {
      StructureRequest sreq;
      sreq.formats = test::traversable_formats();
      const test::Reduced x = test::reduce_scene(scene, levels, sreq);
      for (const Structure& s : encode_all(x.r, x.in, sreq))
        for (const char* cam : {"overview", "top", "inside", "closeup"}) {
          const std::string spec = std::string("proc:") + scene;
          const auto names = view_names(spec);
          if (std::find(names.begin(), names.end(), cam) == names.end()) continue;
          RenderRequest req;
          req.width = 83;  // odd sizes: bands of unequal rows, partial tiles
          req.height = 61;
          req.threads = 1 + compared % 3;
          req.view = named_view(spec, cam);
          ASSERT_NO_FATAL_FAILURE(compare(s, req,
                                          std::string(format_name(s.info().format)) + " " + scene + " L" +
                                              std::to_string(levels) + " " + cam + " j" + std::to_string(req.threads),
                                          cold, splat));
          ++compared;
        }
    }
  EXPECT_GE(compared, 16);
  // The splat must save steps, or it is not running.
  EXPECT_LT(splat, cold);
}

// Random eyes (outside, at the cube's faces, inside, and within a voxel or two of a set
// voxel, where the near-eye boxes are projected as the whole image), targets, fields of
// view, image sizes and bands over isolated voxels and thin shells, where rays pass next
// to nodes they miss and graze the ones they enter.
TEST(Splat, RandomViewsOverThinGeometryKeepEveryHit) {
  test::SplitMix rng{41};
  uint64_t cold = 0, splat = 0;
  for (int levels : {7, 9}) {
    for (GridKind kind : {GridKind::kRandomSparse, GridKind::kSphereShell}) {
      const std::vector<uint64_t> codes = test::make_grid(kind, levels, uint64_t(levels) * 11 + uint64_t(kind));
      StructureRequest sreq;
      sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
      const test::Reduced x = test::reduce_codes(codes, levels, sreq);
      const std::vector<Structure> structures = encode_all(x.r, x.in, sreq);
      const double n = double(1u << levels);
      for (int v = 0; v < 16; ++v) {
        RenderRequest req;
        req.width = 40 + int(rng.below(60));
        req.height = 30 + int(rng.below(50));
        req.threads = 1 + int(rng.below(3));
        req.view.fov_y_deg = 10 + rng.unit() * 100;
        const double r = v % 4 == 0 ? 0.2 + rng.unit() * 0.6 : v % 4 == 1 ? 1.0 : 1.5 + rng.unit() * 2;
        for (int a = 0; a < 3; ++a) {
          req.view.eye[a] = 0.5 + r * (rng.unit() * 2 - 1);
          req.view.target[a] = rng.unit();
        }
        if (v % 4 == 3) {  // next to a set voxel (root-cube units), looking anywhere
          const Coord3 p = morton_decode(codes[rng.below(uint32_t(codes.size()))]);
          const double c[3] = {double(p.x), double(p.y), double(p.z)};
          for (int a = 0; a < 3; ++a) req.view.eye[a] = (c[a] + rng.unit() * 3 - 1) / n;
        }
        for (const Structure& s : structures)
          ASSERT_NO_FATAL_FAILURE(compare(s, req,
                                          std::string(format_name(s.info().format)) + " L" + std::to_string(levels) +
                                              " grid " + std::to_string(int(kind)) + " view " + std::to_string(v),
                                          cold, splat));
      }
    }
  }
  EXPECT_LT(splat, cold);
}

TEST(Splat, RaysFromTwoEyesAreAnError) {
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag};
  const test::Reduced x = test::reduce_scene("plant", 6, sreq);
  const Structure s = std::move(encode_all(x.r, x.in, sreq).at(0));
  View v = named_view("proc:plant", "overview");
  std::vector<SsvRay> rays = primary_rays(v, s.info().grid, 8, 4);
  std::vector<float> out(rays.size());
  SplatPass pass(splat_camera(v, s.info().grid, 8, 4), 1);
  pass.starts_into(s, rays, out);
  rays[5].ox += 1;
  EXPECT_THROW(pass.starts_into(s, rays, out), UsageError);
  std::vector<float> short_out(rays.size() - 1);
  EXPECT_THROW(pass.starts_into(s, rays, short_out), UsageError);
}

}  // namespace
}  // namespace ssv
