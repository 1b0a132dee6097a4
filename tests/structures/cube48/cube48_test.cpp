// The 48-symmetry DAG: its node counts against an independent brute-force orbit count,
// its group tables, and the lossless round trip of its encoding.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "common/errors.h"
#include "common/morton.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48/cube48_layout.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure_file.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using test::GridKind;

// The 48 symmetries written out directly (not through cube48_group.h): every permutation
// of the axes, then every set of mirrored axes.
std::array<uint32_t, 3> brute_transform(int perm, int mirror, std::array<uint32_t, 3> p, uint32_t n) {
  static const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  std::array<uint32_t, 3> q{p[perms[perm][0]], p[perms[perm][1]], p[perms[perm][2]]};
  for (int a = 0; a < 3; ++a)
    if (mirror >> a & 1) q[a] = n - 1 - q[a];
  return q;
}

// Per level, the number of orbits of the non-empty subtrees of the full octree under the
// 48 symmetries: each subtree's voxels (local coordinates) transformed 48 ways, the
// smallest sorted code list its canonical form.
std::vector<uint64_t> brute_orbit_counts(const std::vector<uint64_t>& codes, int levels) {
  std::vector<uint64_t> out;
  for (int l = 0; l < levels; ++l) {
    const int shift = 3 * (levels - l);
    const uint32_t n = 1u << (levels - l);
    std::map<uint64_t, std::vector<std::array<uint32_t, 3>>> nodes;
    for (uint64_t c : codes) {
      const Coord3 p = morton_decode(c & ((uint64_t(1) << shift) - 1));
      nodes[c >> shift].push_back({p.x, p.y, p.z});
    }
    std::set<std::vector<uint64_t>> canon;
    for (const auto& [key, vox] : nodes) {
      std::vector<uint64_t> best;
      for (int perm = 0; perm < 6; ++perm)
        for (int mirror = 0; mirror < 8; ++mirror) {
          std::vector<uint64_t> t;
          for (const auto& v : vox) {
            const auto q = brute_transform(perm, mirror, v, n);
            t.push_back(morton_encode(q[0], q[1], q[2]));
          }
          std::sort(t.begin(), t.end());
          if (best.empty() || t < best) best = t;
        }
      canon.insert(best);
    }
    out.push_back(canon.size());
  }
  return out;
}

// A motif placed in every 8^3 block under a random one of the 48 symmetries, so that
// axis permutations (not only reflections) repeat.
std::vector<uint64_t> permuted_motifs(int levels, uint64_t seed) {
  test::SplitMix rng{seed};
  const uint32_t n = 1u << levels, b = std::min(8u, n);
  std::vector<std::array<uint32_t, 3>> motif;
  for (int i = 0; i < 30; ++i) motif.push_back({rng.below(b), rng.below(b), rng.below(b)});
  std::vector<uint64_t> v;
  for (uint32_t bz = 0; bz < n; bz += b)
    for (uint32_t by = 0; by < n; by += b)
      for (uint32_t bx = 0; bx < n; bx += b) {
        const int perm = int(rng.below(6)), mirror = int(rng.below(8));
        if (rng.below(4) == 0) continue;  // some empty blocks
        for (const auto& m : motif) {
          const auto q = brute_transform(perm, mirror, m, b);
          v.push_back(morton_encode(bx + q[0], by + q[1], bz + q[2]));
        }
      }
  if (v.empty()) v.push_back(0);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

struct Built {
  Reducer::Result r;
  Structure s;
  std::vector<uint64_t> codes;
};

Built build(const std::vector<uint64_t>& codes, int levels) {
  StructureRequest req;
  req.formats = {cube48::kFormat, Format::kUssvdag};
  test::Reduced x = test::reduce_codes(codes, levels, req);
  auto all = encode_all(x.r, x.in, req);
  return {std::move(x.r), std::move(all[0]), test::to_codes(test::to_bricks(codes))};
}

std::vector<uint64_t> decoded(const Structure& s) { return test::decoded_codes(s); }

TEST(Cube48Group, IsAGroupOf48DistinctTransforms) {
  std::set<std::vector<unsigned>> maps;
  for (unsigned t = 0; t < cube48::kCount; ++t) {
    std::vector<unsigned> m;
    for (unsigned s = 0; s < 8; ++s) m.push_back(cube48::apply_slot(t, s));
    maps.insert(m);
    EXPECT_EQ(cube48::compose(t, cube48::inverse(t)), 0u);
    EXPECT_EQ(cube48::compose(cube48::inverse(t), t), 0u);
  }
  EXPECT_EQ(maps.size(), 48u);
  // Composition agrees with applying one transform after the other to points of a cube.
  for (unsigned a = 0; a < cube48::kCount; ++a)
    for (unsigned b = 0; b < cube48::kCount; ++b) {
      const uint32_t x[3] = {1, 2, 3};
      uint32_t y[3], z[3], w[3];
      cube48::apply_point(b, x, 8, y);
      cube48::apply_point(a, y, 8, z);
      cube48::apply_point(cube48::compose(a, b), x, 8, w);
      ASSERT_TRUE(z[0] == w[0] && z[1] == w[1] && z[2] == w[2]) << a << " " << b;
    }
}

// The layout's arithmetic (what both tracers run) against the tables the encoder uses.
TEST(Cube48Group, LayoutTransformFunctionsMatchTheTables) {
  for (unsigned t = 0; t < cube48::kCount; ++t) {
    for (unsigned s = 0; s < 8; ++s) {
      EXPECT_EQ(cube48_apply_slot(t, s), cube48::apply_slot(t, s)) << t << " " << s;
      EXPECT_EQ(cube48_slot(t, s), cube48::apply_slot(cube48::inverse(t), s)) << t << " " << s;
    }
    for (unsigned b = 0; b < cube48::kCount; ++b) EXPECT_EQ(cube48_compose(t, b), cube48::compose(t, b)) << t << " " << b;
    for (unsigned g = 0; g < 256; ++g) EXPECT_EQ(cube48_apply8(t, g), cube48::apply8(t, uint8_t(g))) << t << " " << g;
  }
  // The ray's mirror is composed onto the root's tag: a reflection after t is t ^ mirror.
  for (unsigned m = 0; m < 8; ++m)
    for (unsigned t = 0; t < cube48::kCount; ++t) EXPECT_EQ(cube48_compose(m, t), t ^ m);
}

// A 4^3 brick's transform (bit planes mapped as child slots) against moving each voxel
// of the 4^3 cube as a point.
TEST(Cube48Group, BrickTransformMovesEveryVoxelAsAPoint) {
  for (unsigned t = 0; t < cube48::kCount; ++t)
    for (unsigned i = 0; i < 64; ++i) {
      const uint32_t x[3] = {(i & 1u) | (i >> 3 & 1u) << 1, (i >> 1 & 1u) | (i >> 4 & 1u) << 1, (i >> 2 & 1u) | (i >> 5 & 1u) << 1};
      uint32_t y[3];
      cube48::apply_point(t, x, 4, y);
      const unsigned j = (y[0] & 1u) | (y[1] & 1u) << 1 | (y[2] & 1u) << 2 | (y[0] >> 1) << 3 | (y[1] >> 1) << 4 | (y[2] >> 1) << 5;
      ASSERT_EQ(cube48::transform_brick(t, uint64_t(1) << i), uint64_t(1) << j) << t << " " << i;
    }
}

TEST(Cube48, NodeCountsEqualTheBruteForceOrbitCount) {
  int cases = 0;
  for (int levels : {2, 3, 4, 5}) {
    std::vector<std::vector<uint64_t>> grids = {permuted_motifs(levels, 7 + levels),
                                                test::make_grid(GridKind::kRepeatedMirrored, levels, 3),
                                                test::make_grid(GridKind::kRandomDense, levels, 5),
                                                test::make_grid(GridKind::kSphereShell, levels, 0)};
    for (const auto& g : grids) {
      const Built b = build(g, levels);
      EXPECT_EQ(b.s.info().nodes_per_level, brute_orbit_counts(b.codes, levels)) << "L" << levels << " case " << cases;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 16);
}

// The 8 reflections are a subgroup: never more nodes than exact reflective matching,
// and strictly fewer where the motifs are permuted.
TEST(Cube48, NeverMoreNodesThanTheReflectiveDag) {
  for (int levels : {4, 5, 6}) {
    const Built b = build(permuted_motifs(levels, 11), levels);
    const auto sym = b.r.sym->nodes_per_level();
    const auto cube = b.s.info().nodes_per_level;
    uint64_t ns = 0, nc = 0;
    for (size_t l = 0; l < sym.size(); ++l) {
      EXPECT_LE(cube[l], sym[l]) << "level " << l;
      ns += sym[l];
      nc += cube[l];
    }
    EXPECT_LT(nc, ns) << "L" << levels;
  }
}

TEST(Cube48, DecodesToExactlyTheVoxelsItWasBuiltFrom) {
  for (int levels : {2, 3, 5, 6})
    for (GridKind k : {GridKind::kRandomSparse, GridKind::kRandomDense, GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
      const Built b = build(test::make_grid(k, levels, 21 + levels), levels);
      EXPECT_EQ(decoded(b.s), b.codes) << "L" << levels << " kind " << int(k);
    }
  for (int levels : {3, 5, 6}) {
    const Built b = build(permuted_motifs(levels, 3), levels);
    EXPECT_EQ(decoded(b.s), b.codes) << "permuted L" << levels;
  }
}

TEST(Cube48, FileRoundTripAndCorruptionIsAFormatError) {
  const Built b = build(permuted_motifs(5, 9), 5);
  const auto dir = std::filesystem::temp_directory_path() / ("ssvdag_cube48_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / "cube48.ssv";
  write_structure(p, b.s);
  const Structure loaded = load_structure(p);
  EXPECT_EQ(loaded.info().nodes_per_level, b.s.info().nodes_per_level);
  EXPECT_EQ(decoded(loaded), b.codes);
  std::vector<uint32_t> words(b.s.words().begin(), b.s.words().end());
  words[1] = 48;  // no such transform
  StructureInfo info = b.s.info();
  EXPECT_THROW(validate_structure(StructureFactory::make(info, words)), FormatError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ssv
