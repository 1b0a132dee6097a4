// cube48tr: cube48pt with the 8^3 nodes that are shifts of others stored as aliases.
// Exact decode; its real 8^3 nodes are the classes of a brute-force count under the 48
// symmetries and every lossless shift; the same hits as cube48pt on both tracers; the
// relative layout; corrupt aliases as FormatErrors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/morton.h"
#include "raytrace/gl/gl_context.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48/cube48_reduce.h"
#include "structures/cube48pt/cube48pt_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/cube48tr/cube48tr_encode.h"
#include "structures/cube48tr/cube48tr_translate.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/registry.h"
#include "structures/structure_file.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

using test::GridKind;

struct Built {
  Structure tr, pt;
  std::vector<uint64_t> codes;
  test::Reduced x;
};

Built build(const std::vector<uint64_t>& codes, int levels) {
  StructureRequest req;
  req.formats = {cube48tr::kFormat, cube48pt::kFormat};
  test::Reduced x = test::reduce_codes(codes, levels, req);
  auto all = encode_all(x.r, x.in, req);
  return {std::move(all[0]), std::move(all[1]), test::to_codes(test::to_bricks(codes)), std::move(x)};
}

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

// The aliases a cube48tr buffer holds (its brick level's d2).
uint64_t aliases(const Structure& s) {
  const auto w = s.words();
  return (w[1] & CUBE48PT_FLAG_ALIASES) ? w[4 + 4 * (size_t(w[0]) - 1)] : 0;
}

// One small motif in most 8^3 blocks, each at a random shift and one of the 48 symmetries,
// with a voxel sometimes added: many blocks are shifts of others, some not.
std::vector<uint64_t> shifted_motifs(int levels, uint64_t seed) {
  test::SplitMix rng{seed};
  const uint32_t n = 1u << levels;
  std::vector<std::array<uint32_t, 3>> motif;
  for (int i = 0; i < 12; ++i) motif.push_back({rng.below(4), rng.below(3), rng.below(5)});
  std::vector<uint64_t> v;
  for (uint32_t bz = 0; bz < n; bz += 8)
    for (uint32_t by = 0; by < n; by += 8)
      for (uint32_t bx = 0; bx < n; bx += 8) {
        if (rng.below(4) == 0) continue;
        const unsigned t = unsigned(rng.below(48));
        const uint32_t s[3] = {rng.below(4), rng.below(4), rng.below(4)};
        for (const auto& m : motif) {
          uint32_t y[3];
          const uint32_t x[3] = {m[0] + s[0], m[1] + s[1], m[2] + s[2]};
          cube48::apply_point(t, x, 8, y);
          v.push_back(morton_encode(bx + y[0], by + y[1], bz + y[2]));
        }
        if (rng.below(5) == 0) v.push_back(morton_encode(bx + rng.below(8), by + rng.below(8), bz + rng.below(8)));
      }
  if (v.empty()) v.push_back(0);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

// The classes of the distinct non-empty aligned 8^3 blocks of `codes`: two blocks are one
// class when some symmetry and some shift keeping every voxel inside take one to the
// other. Each block's key is the least voxel set over all 48 symmetries and all such
// shifts, found by trying every shift (not by moving to the bounding box's corner, as
// the structure does).
size_t brute_force_classes(const std::vector<uint64_t>& codes) {
  using Set = std::vector<uint32_t>;  // sorted x | y << 3 | z << 6
  std::map<std::array<uint32_t, 3>, Set> blocks;
  for (uint64_t c : codes) {
    const Coord3 p = morton_decode(c);
    blocks[{p.x / 8, p.y / 8, p.z / 8}].push_back((p.x % 8) | (p.y % 8) << 3 | (p.z % 8) << 6);
  }
  std::set<Set> distinct;
  for (auto& [at, s] : blocks) {
    std::sort(s.begin(), s.end());
    distinct.insert(s);
  }
  std::set<Set> keys;
  for (const Set& s : distinct) {
    Set best;
    for (unsigned t = 0; t < cube48::kCount; ++t) {
      std::vector<std::array<uint32_t, 3>> pts;
      for (uint32_t v : s) {
        const uint32_t x[3] = {v & 7u, v >> 3 & 7u, v >> 6};
        uint32_t y[3];
        cube48::apply_point(t, x, 8, y);
        pts.push_back({y[0], y[1], y[2]});
      }
      for (int dz = -7; dz <= 7; ++dz)
        for (int dy = -7; dy <= 7; ++dy)
          for (int dx = -7; dx <= 7; ++dx) {
            Set m;
            bool inside = true;
            for (const auto& p : pts) {
              const int q[3] = {int(p[0]) + dx, int(p[1]) + dy, int(p[2]) + dz};
              if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] > 7 || q[1] > 7 || q[2] > 7) {
                inside = false;
                break;
              }
              m.push_back(uint32_t(q[0] | q[1] << 3 | q[2] << 6));
            }
            if (!inside) continue;
            std::sort(m.begin(), m.end());
            if (best.empty() || m < best) best = m;
          }
    }
    keys.insert(best);
  }
  return keys.size();
}

TEST(Cube48tr, DecodesToExactlyItsVoxels) {
  for (int levels : {2, 3, 4, 6})
    for (GridKind k : {GridKind::kRandomSparse, GridKind::kRandomDense, GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
      const Built b = build(test::make_grid(k, levels, 17 + levels), levels);
      ASSERT_NO_THROW(validate_structure(b.tr));
      EXPECT_EQ(decoded(b.tr), b.codes) << "L" << levels << " kind " << int(k);
    }
  uint64_t made = 0;
  for (int levels : {4, 5, 6, 7}) {
    const Built b = build(shifted_motifs(levels, 3 + uint64_t(levels)), levels);
    ASSERT_NO_THROW(validate_structure(b.tr));
    EXPECT_EQ(decoded(b.tr), b.codes) << "motifs L" << levels;
    made += aliases(b.tr);
  }
  EXPECT_GT(made, 100u) << "the motifs must make aliases for the decode to test them";
}

TEST(Cube48tr, RealNodesAreTheBruteForceClassCount) {
  for (int levels : {4, 5, 6}) {
    for (uint64_t seed : {1u, 2u}) {
      const std::vector<uint64_t> codes = shifted_motifs(levels, seed);
      const Built b = build(codes, levels);
      const size_t A = size_t(levels) - 3;
      const uint64_t na = aliases(b.tr);
      EXPECT_GT(na, 0u) << "L" << levels;
      EXPECT_EQ(b.tr.info().nodes_per_level[A] - na, brute_force_classes(codes)) << "L" << levels << " seed " << seed;
      // Every 48-symmetry node of that level is a real node or an alias.
      EXPECT_EQ(b.tr.info().nodes_per_level[A], b.pt.info().nodes_per_level[A]);
      // The translation pass reports the same count.
      EXPECT_EQ(cube48tr::translate(cube48::reduce(plain_graph(b.x.r))).classes, b.tr.info().nodes_per_level[A] - na);
    }
  }
}

TEST(Cube48tr, FewerBytesThanCube48ptWhereShiftsAbound) {
  for (int levels : {6, 7}) {
    const Built b = build(shifted_motifs(levels, 11), levels);
    EXPECT_LT(b.tr.info().data_bytes, b.pt.info().data_bytes) << "L" << levels;
  }
}

TEST(Cube48tr, SameBytesWithTwoThreads) {
  StructureRequest req;
  req.formats = {cube48tr::kFormat};
  test::Reduced x = test::reduce_codes(shifted_motifs(7, 5), 7, req);
  const Structure one = cube48tr::encode(cube48::reduce(plain_graph(x.r), 1), x.in);
  EncodeInput in2 = x.in;
  in2.threads = 2;
  const Structure two = cube48tr::encode(cube48::reduce(plain_graph(x.r), 2), in2);
  ASSERT_GT(aliases(one), 0u);
  EXPECT_TRUE(std::equal(one.words().begin(), one.words().end(), two.words().begin(), two.words().end()));
}

TEST(Cube48tr, RelativeLayoutDecodesTheSame) {
  StructureRequest req;
  req.formats = {cube48tr::kFormat};
  test::Reduced x = test::reduce_codes(shifted_motifs(6, 8), 6, req);
  const cube48::Dag dag = cube48::reduce(plain_graph(x.r));
  const Structure abs = cube48tr::encode(dag, x.in), rel = cube48tr::encode(dag, x.in, true);
  ASSERT_GT(aliases(rel), 0u);
  ASSERT_EQ(cube48pt_relative(ssv_buf_t{rel.words().data()}), 1u);
  ASSERT_NO_THROW(validate_structure(rel));
  EXPECT_EQ(rel.info().nodes_per_level, abs.info().nodes_per_level);
  EXPECT_EQ(decoded(rel), decoded(abs));
}

TEST(Cube48tr, TracesAsCube48ptOnBothBackends) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  StructureRequest req;
  req.formats = {cube48tr::kFormat, cube48pt::kFormat};
  for (const char* scene : {"atrium", "plant"}) {
    test::Reduced x = test::reduce_scene(scene, 8, req);
    auto all = encode_all(x.r, x.in, req);
    ASSERT_GT(aliases(all[0]), 0u) << scene << " has no alias to trace";
    size_t hits = 0;
    ASSERT_NO_FATAL_FAILURE(test::expect_same_frames(all[1], all[0], scene, hits));
    EXPECT_GT(hits, 2u * 64u * 48u / 10) << "too few hits to compare";
  }
}

// Bits [pos, pos + width) of the buffer set to v.
Structure with_bits(const Structure& s, uint64_t pos, unsigned width, uint32_t v) {
  std::vector<uint32_t> w(s.words().begin(), s.words().end());
  for (unsigned i = 0; i < width; ++i, ++pos) {
    const uint32_t bit = 1u << (pos % 32);
    w[size_t(pos / 32)] = (v >> i & 1u) ? w[size_t(pos / 32)] | bit : w[size_t(pos / 32)] & ~bit;
  }
  return StructureFactory::make(s.info(), std::move(w));
}

TEST(Cube48tr, CorruptAliasesAreFormatErrors) {
  const Built b = build(shifted_motifs(6, 4), 6);
  const Structure& s = b.tr;
  ASSERT_NO_THROW(validate_structure(s));
  const auto w = s.words();
  const ssv_buf_t buf{w.data()};
  const ssv_uint n = w[0], A = n - 2;
  const uint64_t na = aliases(s);
  ASSERT_GT(na, 2u);
  const ssv_uint a = cube48pt_alias_bits(cube48pt_widths(buf, A));
  const uint64_t first = cube48pt_alias_start(buf, A);  // absolute: the buffer is small
  for (uint64_t j : {uint64_t(0), na / 2, na - 1}) {
    const uint64_t p = first + j * (20 + a);
    EXPECT_THROW(validate_structure(with_bits(s, p, 8, 0)), FormatError) << "empty alias " << j;
    const uint32_t mask = cube48pt_bits(buf, 0, ssv_uint(p), 8u);
    EXPECT_THROW(validate_structure(with_bits(s, p, 8, mask ^ 0xFFu)), FormatError) << "mask of another node " << j;
    EXPECT_THROW(validate_structure(with_bits(s, p + 8 + a, 4, 15)), FormatError) << "shift 8 " << j;
    EXPECT_THROW(validate_structure(with_bits(s, p + 8, a, (1u << a) - 1)), FormatError) << "alias of no node " << j;
  }
  const size_t bricks_d2 = 4 + 4 * (size_t(n) - 1);
  EXPECT_THROW(validate_structure(test::with_word(s, bricks_d2, uint32_t(na + 1))), FormatError);
  EXPECT_THROW(validate_structure(test::with_word(s, bricks_d2, uint32_t(na - 1))), FormatError);
  EXPECT_THROW(validate_structure(test::with_word(s, 4 + 4 * size_t(A), w[4 + 4 * size_t(A)] & ~(63u << 23))), FormatError) << "no alias width";
  EXPECT_THROW(validate_structure(test::with_word(s, 1, w[1] & ~CUBE48PT_FLAG_ALIASES)), FormatError) << "flag cleared";
}

}  // namespace
}  // namespace ssv
