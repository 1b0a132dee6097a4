// Wide levels of cube48 (cube48_layout.h): a level past 2^27 level-words takes
// three-half-word long pointers. Real ones need 64K^3 scanned meshes, so the encoder's
// threshold is lowered here: every level (or every level past a size) is made wide, and
// the structure must decode to the same voxels and trace the same on both backends.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/errors.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/gl/gl_context.h"
#include "raytrace/render/camera.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_layout.h"
#include "structures/decode.h"
#include "structures/structure_file.h"
#include "structures/registry.h"
#include "tests/test_build.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

struct Encodings {
  std::vector<uint64_t> codes;
  Structure narrow, wide, some;
};

Encodings encodings(const std::string& scene, int levels) {
  StructureRequest req;
  req.formats = {cube48::kFormat};
  test::Reduced x = test::reduce_scene(scene, levels, req);
  const cube48::Dag dag = cube48::reduce(plain_graph(x.r));
  Structure narrow = cube48::encode(dag, x.in);
  // Every level wide, and only the levels of more than 200 level-words.
  Structure wide = cube48::encode(dag, x.in, 0);
  Structure some = cube48::encode(dag, x.in, 200);
  return {decoded(narrow), std::move(narrow), std::move(wide), std::move(some)};
}

TEST(Cube48Wide, DecodesToTheSameVoxels) {
  for (const char* scene : {"plant", "atrium"}) {
    const Encodings e = encodings(scene, 8);
    const ssv_buf_t nb{e.narrow.words().data()}, wb{e.wide.words().data()}, sb{e.some.words().data()};
    uint32_t wide_levels = 0, some_levels = 0;
    for (ssv_uint l = 0; l < cube48_level_count(nb); ++l) {
      EXPECT_EQ(cube48_wide(nb, l), 0u) << scene << " level " << l;
      wide_levels += cube48_wide(wb, l);
      some_levels += cube48_wide(sb, l);
    }
    EXPECT_EQ(wide_levels, cube48_level_count(wb) - 1) << "every level but the root's is wide";
    EXPECT_GT(some_levels, 0u);
    EXPECT_LT(some_levels, wide_levels) << "a threshold between the levels' sizes makes only some wide";
    EXPECT_GT(e.wide.words().size(), e.narrow.words().size());
    EXPECT_EQ(e.wide.info().nodes_per_level, e.narrow.info().nodes_per_level);
    EXPECT_EQ(decoded(e.wide), e.codes) << scene;
    EXPECT_EQ(decoded(e.some), e.codes) << scene;
  }
}

TEST(Cube48Wide, TracesTheSameOnBothBackends) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  const Encodings e = encodings("atrium", 8);
  for (const Structure* s : {&e.wide, &e.some}) {
    size_t hits = 0;
    ASSERT_NO_FATAL_FAILURE(test::expect_same_frames(e.narrow, *s, "atrium", hits));
    EXPECT_GT(hits, 2u * 64u * 48u / 10) << "too few hits to compare";
  }
}

TEST(Cube48Wide, LongCode11IntoAWideLevelIsAFormatError) {
  const Encodings e = encodings("plant", 8);
  std::vector<uint32_t> words(e.wide.words().begin(), e.wide.words().end());
  // The first long pointer found (offsets past the short range), its code 10 made 11.
  const ssv_buf_t b{words.data()};
  const ssv_uint leaf = cube48_level_count(b) - 1u;
  ssv_uint node = 0, slot = 8;
  std::vector<std::pair<ssv_uint, ssv_uint>> todo{{cube48_root(b), 0u}};
  while (!todo.empty() && slot == 8) {
    const auto [at, l] = todo.back();
    todo.pop_back();
    if (l == leaf) continue;
    const ssv_uint h = ssv_read16(b, at);
    for (ssv_uint s = 0; s < 8; ++s) {
      if ((h >> (2 * s) & 3u) == 0u) continue;
      if ((h >> (2 * s) & 3u) == 2u) node = at, slot = s;
      ssv_uint t;
      todo.push_back({cube48_child(b, l, at, s, t), l + 1});
    }
  }
  ASSERT_LT(slot, 8u) << "a wide encoding of this scene has long pointers";
  words[node >> 1] |= (1u << (2 * slot)) << ((node & 1u) * 16);
  EXPECT_THROW(validate_structure(StructureFactory::make(e.wide.info(), words)), FormatError);
  // A wide flag on level 0, which no pointer enters.
  std::vector<uint32_t> w0(e.wide.words().begin(), e.wide.words().end());
  w0[1] |= cube48_pack_wide(0);
  EXPECT_THROW(validate_structure(StructureFactory::make(e.wide.info(), w0)), FormatError);
}

}  // namespace
}  // namespace ssv
