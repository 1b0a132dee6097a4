// Relative cube48pt buffers (cube48pt_layout.h): past 2^32 bits, positions count from each
// level's first word. Real ones need 64K^3 scanned meshes, so the encoder is asked for a
// relative layout of small scenes: the same voxels, and the same hit, t and face per pixel
// on both backends, as the absolute one.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/errors.h"
#include "raytrace/gl/gl_context.h"
#include "raytrace/render/camera.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "structures/cube48/cube48_reduce.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/decode.h"
#include "structures/registry.h"
#include "structures/structure_file.h"
#include "tests/test_build.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

struct Encodings {
  Structure absolute, relative;
};

Encodings encodings(const std::string& scene, int levels) {
  StructureRequest req;
  req.formats = {cube48pt::kFormat};
  test::Reduced x = test::reduce_scene(scene, levels, req);
  const cube48::Dag dag = cube48::reduce(plain_graph(x.r));
  return {cube48pt::encode(dag, x.in), cube48pt::encode(dag, x.in, true, true)};
}

TEST(Cube48ptRelative, DecodesToTheSameVoxels) {
  for (const char* scene : {"plant", "atrium"}) {
    const Encodings e = encodings(scene, 8);
    const ssv_buf_t ab{e.absolute.words().data()}, rb{e.relative.words().data()};
    EXPECT_EQ(cube48pt_relative(ab), 0u);
    ASSERT_EQ(cube48pt_relative(rb), 1u);
    for (ssv_uint l = 0; l < cube48pt_level_count(rb); ++l) {
      EXPECT_EQ(cube48pt_base(rb, l) % 2, 0u) << "level " << l << " starts on a 64-bit boundary";
      EXPECT_EQ(cube48pt_level_start(rb, l), 0u);
      EXPECT_EQ(cube48pt_widths(rb, l), cube48pt_widths(ab, l)) << "the same pointer code";
    }
    EXPECT_EQ(e.relative.info().nodes_per_level, e.absolute.info().nodes_per_level);
    EXPECT_EQ(e.relative.info().data_bytes, e.absolute.info().data_bytes);
    EXPECT_EQ(decoded(e.relative), decoded(e.absolute)) << scene;
  }
}

TEST(Cube48ptRelative, TracesTheSameOnBothBackends) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  const Encodings e = encodings("atrium", 8);
  size_t hits = 0;
  ASSERT_NO_FATAL_FAILURE(test::expect_same_frames(e.absolute, e.relative, "atrium", hits));
  EXPECT_GT(hits, 2u * 64u * 48u / 10) << "too few hits to compare";
}

TEST(Cube48ptRelative, MisreadFlagsAreFormatErrors) {
  const Encodings e = encodings("plant", 7);
  EXPECT_NO_THROW(validate_structure(e.relative));
  // The flag cleared: the descriptors read as absolute positions no longer follow on.
  std::vector<uint32_t> words(e.relative.words().begin(), e.relative.words().end());
  words[1] &= ~CUBE48PT_FLAG_RELATIVE;
  EXPECT_THROW(validate_structure(StructureFactory::make(e.relative.info(), words)), FormatError);
  // The flag set on an absolute buffer.
  std::vector<uint32_t> abs(e.absolute.words().begin(), e.absolute.words().end());
  abs[1] |= CUBE48PT_FLAG_RELATIVE;
  EXPECT_THROW(validate_structure(StructureFactory::make(e.absolute.info(), abs)), FormatError);
  // An unknown flag.
  std::vector<uint32_t> other(e.absolute.words().begin(), e.absolute.words().end());
  other[1] |= 128u;
  EXPECT_THROW(validate_structure(StructureFactory::make(e.absolute.info(), other)), FormatError);
}

}  // namespace
}  // namespace ssv
