// The GL compute tracer (on Mesa llvmpipe here) and the C++ reference tracer find the
// same voxel, at the same t, through the same face, for every pixel, every format and
// several cameras; shading differs by float rounding only.
#include <gtest/gtest.h>

#include <cstdlib>

#include "raytrace/gl/gl_context.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "tests/test_build.h"
#include "tests/test_formats.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

// Every traversable format with both leaf sizes.
std::vector<Structure> scene_structures(const std::string& name, int levels) {
  StructureRequest req;
  req.formats = test::traversable_formats();
  return test::encode_both_leaves(test::reduce_scene(name, levels, req), req);
}

TEST(RenderBackends, GlAndCpuHitTheSameVoxelForEveryPixel) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  int compared = 0;
  for (const char* scene : {"plant", "atrium"}) {
    const auto structures = scene_structures(scene, 8);
    for (const Structure& s : structures)
      for (const std::string cam : {"overview", "top", "inside"}) {
        RenderRequest req;
        req.width = 96;
        req.height = 64;
        req.threads = 2;
        req.view = named_view(std::string("proc:") + scene, cam);
        // Both with the beam pass, so that they take the same steps; the CPU's splat pass
        // (the default there) must find the same voxels too.
        req.splat = false;
        const RenderOutput c = render_cpu(s, req);
        const RenderOutput g = render_gl(s, req);
        req.splat = true;
        const RenderOutput cs = render_cpu(s, req);
        ASSERT_TRUE(cs.splat);
        ASSERT_FALSE(c.splat);
        ASSERT_EQ(cs.hits.size(), g.hits.size());
        for (size_t i = 0; i < cs.hits.size(); ++i)
          ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(cs.hits[i], g.hits[i], std::string(format_name(s.info().format)) +
                                                                                 " splat " + scene + "/" + cam + " pixel " +
                                                                                 std::to_string(i)));
        EXPECT_EQ(cs.lit, g.lit) << scene << "/" << cam;
        ASSERT_EQ(c.cpu_seconds.size(), c.frame_seconds.size()) << "each CPU frame records its CPU time";
        ASSERT_EQ(c.hits.size(), g.hits.size());
        size_t hits = 0, colour_off = 0;
        for (size_t i = 0; i < c.hits.size(); ++i) {
          ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(c.hits[i], g.hits[i], std::string(format_name(s.info().format)) + " leaf " +
                                                      std::to_string(leaf_side(s.info().leaf)) + " " + scene + "/" + cam +
                                                      " pixel " + std::to_string(i)));
          if (!c.hits[i].hit) continue;
          ++hits;
          int worst = 0;
          for (int k = 0; k < 3; ++k)
            worst = std::max(worst, std::abs(int(c.rgba[i] >> (8 * k) & 0xFF) - int(g.rgba[i] >> (8 * k) & 0xFF)));
          colour_off += worst > 3;
        }
        EXPECT_EQ(hit_voxel_hash(c.hits), hit_voxel_hash(g.hits));
        EXPECT_GT(hits, c.hits.size() / 10) << scene << "/" << cam << ": too few hits to compare";
        EXPECT_LE(colour_off, c.hits.size() / 100) << scene << "/" << cam;
        EXPECT_FALSE(g.bound_reached);
        // The same walk, step for step: the loop counts agree too.
        EXPECT_EQ(c.primary_iterations, g.primary_iterations) << scene << "/" << cam;
        EXPECT_GT(c.primary_iterations, c.primary_rays);
        EXPECT_EQ(c.shadow_rays, g.shadow_rays);
        // The same shadow rays: the light reaches the same pixels.
        EXPECT_EQ(c.lit, g.lit) << scene << "/" << cam;
        EXPECT_EQ(c.lit_pixels, g.lit_pixels);
        EXPECT_GT(c.lit_pixels, 0u) << scene << "/" << cam;
        ++compared;
      }
  }
  EXPECT_EQ(compared, 2 * 3 * int(test::both_leaves_count(test::traversable_formats())));
}

// A structure over the driver's storage block limit is split over several buffers; force
// tiny buffers so the split path is exercised on a small scene.
TEST(RenderBackends, SplitStructureBuffersTraceTheSame) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  const auto structures = scene_structures("plant", 8);
  for (const Structure& s : structures) {
    RenderRequest req;
    req.width = 64;
    req.height = 40;
    req.view = named_view("proc:plant", "overview");
    const uint64_t words = s.words().size();
    // 4 chunks at most: pick a power of two that needs 2..4 of them.
    uint64_t chunk = 1;
    while (chunk * 4 < words) chunk <<= 1;
    ASSERT_GT(words, chunk) << "structure too small to split";
    ::setenv("SSVDAG_GL_MAX_BUFFER_WORDS", std::to_string(chunk).c_str(), 1);
    const RenderOutput g = render_gl(s, req);
    ::setenv("SSVDAG_GL_MAX_BUFFER_WORDS", std::to_string(chunk / 4).c_str(), 1);
    EXPECT_THROW(render_gl(s, req), gl::GpuError) << "more than 4 chunks must be a clear error";
    ::unsetenv("SSVDAG_GL_MAX_BUFFER_WORDS");
    const RenderOutput c = render_cpu(s, req);
    EXPECT_EQ(hit_voxel_hash(c.hits), hit_voxel_hash(g.hits)) << format_name(s.info().format);
    EXPECT_GT(g.hit_pixels, 100u);
  }
}

}  // namespace
}  // namespace ssv
