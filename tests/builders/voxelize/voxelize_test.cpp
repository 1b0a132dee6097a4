#include "builders/voxelize/voxelize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "common/errors.h"
#include "common/morton.h"

namespace ssv {
namespace {

using Tri = std::array<std::array<float, 3>, 3>;

TriangleSoup soup_of(const std::vector<Tri>& tris) {
  TriangleSoup s;
  for (const Tri& t : tris) {
    const uint32_t b = static_cast<uint32_t>(s.vertices.size());
    for (const auto& p : t) s.vertices.push_back(p);
    s.triangles.push_back({b, b + 1, b + 2});
  }
  return s;
}

// Grid whose grid space equals the soup's coordinates (scale 1, origin 0).
GridSpec identity_grid(int levels) {
  GridSpec g;
  g.levels = levels;
  g.origin = {0, 0, 0};
  g.size = static_cast<double>(uint64_t{1} << levels);
  return g;
}

std::vector<Brick> to_bricks(std::vector<uint64_t> codes) {
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  std::vector<Brick> out;
  for (uint64_t c : codes) {
    if (out.empty() || out.back().code != (c >> 6)) out.push_back({c >> 6, 0});
    out.back().bits |= uint64_t{1} << (c & 63);
  }
  return out;
}

// Brute force: every voxel of each triangle's bounding box (one voxel of slack on each
// side, clipped to the grid) tested with triangle_overlaps_voxel.
std::vector<Brick> reference(const TriangleSoup& soup, const GridSpec& grid) {
  const int64_t N = static_cast<int64_t>(grid.resolution());
  std::vector<uint64_t> codes;
  for (size_t t = 0; t < soup.triangle_count(); ++t) {
    const GridTriangle g = to_grid_space(soup, t, grid);
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double mn = std::min({g.v[0][a], g.v[1][a], g.v[2][a]});
      const double mx = std::max({g.v[0][a], g.v[1][a], g.v[2][a]});
      lo[a] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(std::max(mn, -2.0))) - 1);
      hi[a] = std::min<int64_t>(N - 1, static_cast<int64_t>(std::floor(std::min(mx, N + 2.0))) + 1);
    }
    for (int64_t z = lo[2]; z <= hi[2]; ++z)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t x = lo[0]; x <= hi[0]; ++x)
          if (triangle_overlaps_voxel(g, x, y, z))
            codes.push_back(morton_encode(static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                          static_cast<uint32_t>(z)));
  }
  return to_bricks(std::move(codes));
}

struct VoxRun {
  std::vector<Brick> bricks;
  VoxelizeStats stats;
  bool ordered = true, nonzero = true;
};

VoxRun run_voxelize(const TriangleSoup& soup, const GridSpec& grid, int threads) {
  VoxRun r;
  r.stats = voxelize(soup, grid, threads, [&](std::span<const Brick> bs) {
    for (const Brick& b : bs) {
      if (!r.bricks.empty() && !(b.code > r.bricks.back().code)) r.ordered = false;
      if (b.bits == 0) r.nonzero = false;
      r.bricks.push_back(b);
    }
  });
  return r;
}

uint64_t voxel_count(const std::vector<Brick>& bs) {
  uint64_t n = 0;
  for (const Brick& b : bs) n += static_cast<uint64_t>(__builtin_popcountll(b.bits));
  return n;
}

void expect_matches_reference(const TriangleSoup& soup, const GridSpec& grid, int threads = 1) {
  const std::vector<Brick> ref = reference(soup, grid);
  const VoxRun r = run_voxelize(soup, grid, threads);
  EXPECT_TRUE(r.ordered);
  EXPECT_TRUE(r.nonzero);
  EXPECT_EQ(r.stats.bricks, r.bricks.size());
  EXPECT_EQ(r.stats.voxels, voxel_count(r.bricks));
  ASSERT_EQ(r.bricks.size(), ref.size()) << "voxels " << voxel_count(r.bricks) << " vs " << voxel_count(ref);
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(r.bricks[i].code, ref[i].code) << "brick " << i;
    ASSERT_EQ(r.bricks[i].bits, ref[i].bits) << "brick " << i << " code " << ref[i].code;
  }
}

GridTriangle gt(std::array<double, 3> a, std::array<double, 3> b, std::array<double, 3> c) {
  GridTriangle t;
  for (int k = 0; k < 3; ++k) t.v[0][k] = a[k], t.v[1][k] = b[k], t.v[2][k] = c[k];
  return t;
}

// ---- triangle_overlaps_voxel, hand-checked ----

TEST(TriangleOverlapsVoxel, KnownOverlaps) {
  // Through the middle.
  EXPECT_TRUE(triangle_overlaps_voxel(gt({-1, 0.5, -1}, {3, 0.5, -1}, {0.5, 0.5, 3}), 0, 0, 0));
  // Lying in the face z = 1 of voxel (0,0,0): both it and (0,0,1).
  const GridTriangle f = gt({-2, -2, 1}, {4, -2, 1}, {-2, 4, 1});
  EXPECT_TRUE(triangle_overlaps_voxel(f, 0, 0, 0));
  EXPECT_TRUE(triangle_overlaps_voxel(f, 0, 0, 1));
  EXPECT_FALSE(triangle_overlaps_voxel(f, 0, 0, 2));
  // Plane x+y+z = 3 touches the corner (1,1,1) only.
  const GridTriangle p = gt({3, 0, 0}, {0, 3, 0}, {0, 0, 3});
  EXPECT_TRUE(triangle_overlaps_voxel(p, 0, 0, 0));
  EXPECT_TRUE(triangle_overlaps_voxel(p, 1, 1, 1 - 1));
  // Edge x+y = 2 through the square's corner (1,1) in plane z = 0.5.
  EXPECT_TRUE(triangle_overlaps_voxel(gt({1.25, 0.75, 0.5}, {0.75, 1.25, 0.5}, {2, 2, 0.5}), 0, 0, 0));
  // Whole voxel inside a big triangle's neighbourhood: triangle containing the cube's centre.
  EXPECT_TRUE(triangle_overlaps_voxel(gt({-100, -100, 7.5}, {100, -100, 7.5}, {0, 100, 7.5}), 3, -4, 7));
  // Degenerate: point inside, point on a corner (all eight voxels around it), segment.
  EXPECT_TRUE(triangle_overlaps_voxel(gt({0.3, 0.4, 0.5}, {0.3, 0.4, 0.5}, {0.3, 0.4, 0.5}), 0, 0, 0));
  const GridTriangle corner = gt({2, 2, 2}, {2, 2, 2}, {2, 2, 2});
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) EXPECT_TRUE(triangle_overlaps_voxel(corner, 1 + dx, 1 + dy, 1 + dz));
  EXPECT_TRUE(triangle_overlaps_voxel(gt({-1, 0.5, 0.5}, {2, 0.5, 0.5}, {2, 0.5, 0.5}), 0, 0, 0));
  // Segment touching the voxel's edge x = 1, y = 1.
  EXPECT_TRUE(triangle_overlaps_voxel(gt({0, 2, 0.5}, {2, 0, 0.5}, {2, 0, 0.5}), 0, 0, 0));
}

TEST(TriangleOverlapsVoxel, KnownSeparations) {
  // Far away.
  EXPECT_FALSE(triangle_overlaps_voxel(gt({5, 5, 5}, {6, 5, 5}, {5, 6, 5}), 0, 0, 0));
  // Box-axis separation just outside the face x = 1.
  EXPECT_FALSE(triangle_overlaps_voxel(gt({1.000001, -3, -3}, {1.000001, 3, -3}, {1.000001, 0, 3}), 0, 0, 0));
  // Normal-axis separation: plane x+y+z = 3.6 misses the cube although the bounding boxes overlap.
  EXPECT_FALSE(triangle_overlaps_voxel(gt({3.6, 0, 0}, {0, 3.6, 0}, {0, 0, 3.6}), 0, 0, 0));
  // Edge-axis separation: edge x+y = 2.1 in plane z = 0.5 passes outside the corner (1,1).
  EXPECT_FALSE(triangle_overlaps_voxel(gt({1.2, 0.9, 0.5}, {0.9, 1.2, 0.5}, {2, 2, 0.5}), 0, 0, 0));
  // Degenerate: a point and a segment just outside.
  EXPECT_FALSE(triangle_overlaps_voxel(gt({1.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, {1.5, 0.5, 0.5}), 0, 0, 0));
  EXPECT_FALSE(triangle_overlaps_voxel(gt({0, 2.01, 0.5}, {2.01, 0, 0.5}, {2.01, 0, 0.5}), 0, 0, 0));
  // Edge-axis separation in 3D: a triangle in the plane x + y = 2.2 + z... tilted so its
  // plane cuts the cube; the edge from (1.1,1.1,-1) to (1.1,1.1,3) is parallel to z and passes
  // outside the cube's edge x = y = 1 (separated by that edge x Z).
  EXPECT_FALSE(triangle_overlaps_voxel(gt({1.1, 1.1, -1}, {1.1, 1.1, 3}, {4, -2, 1}), 0, 0, 0));
}

// ---- the voxelizer against the brute-force reference ----

float rnd(std::mt19937& rng, double lo, double hi) {
  return static_cast<float>(std::uniform_real_distribution<double>(lo, hi)(rng));
}

std::vector<Tri> random_triangles(std::mt19937& rng, int count, double N, double max_size) {
  std::vector<Tri> tris;
  for (int i = 0; i < count; ++i) {
    const double size = std::uniform_real_distribution<double>(0.05, max_size)(rng);
    std::array<float, 3> c;
    for (auto& x : c) x = rnd(rng, 0, N);
    Tri t;
    for (auto& p : t)
      for (int a = 0; a < 3; ++a)
        p[a] = std::clamp(static_cast<float>(c[a] + rnd(rng, -size, size)), 0.0f, static_cast<float>(N));
    tris.push_back(t);
  }
  return tris;
}

TEST(Voxelize, RandomTriangles) {
  for (int levels = 5; levels <= 7; ++levels) {
    const double N = static_cast<double>(1 << levels);
    for (uint32_t seed = 1; seed <= 16; ++seed) {
      std::mt19937 rng(seed * 7919 + levels);
      const auto tris = random_triangles(rng, 80, N, levels == 7 ? 12.0 : 20.0);
      SCOPED_TRACE(testing::Message() << "levels " << levels << " seed " << seed);
      expect_matches_reference(soup_of(tris), identity_grid(levels), 1 + static_cast<int>(seed % 3));
    }
  }
}

TEST(Voxelize, RandomMeshThroughGridForBounds) {
  // A non-trivial world-to-grid transform: bounds-derived grid, the mesh max lands on N.
  for (uint32_t seed = 11; seed <= 14; ++seed) {
    std::mt19937 rng(seed);
    std::vector<Tri> tris;
    for (int i = 0; i < 80; ++i) {
      Tri t;
      const float cx = rnd(rng, -3, 5), cy = rnd(rng, 10, 12), cz = rnd(rng, -1, 0);
      for (auto& p : t) p = {cx + rnd(rng, -0.3, 0.3), cy + rnd(rng, -0.3, 0.3), cz + rnd(rng, -0.2, 0.2)};
      tris.push_back(t);
    }
    const TriangleSoup soup = soup_of(tris);
    std::array<double, 3> lo, hi;
    soup.bounds(lo, hi);
    expect_matches_reference(soup, grid_for_bounds(lo, hi, 6), 2);
  }
}

TEST(Voxelize, AxisAlignedOnFacesAndEdges) {
  std::vector<Tri> tris;
  // Triangles in the planes z = 5, x = 9, y = 0 (the grid's min face), with lattice vertices:
  // edges run along voxel edges and faces.
  tris.push_back({{{2, 3, 5}, {10, 3, 5}, {2, 12, 5}}});
  tris.push_back({{{9, 1, 1}, {9, 20, 1}, {9, 1, 20}}});
  tris.push_back({{{0, 0, 0}, {31, 0, 0}, {0, 0, 31}}});
  // Half-integer and mixed coordinates in a lattice plane.
  tris.push_back({{{4.5, 20, 7}, {15, 25.5, 7}, {6, 30, 7}}});
  // A right triangle whose hypotenuse runs through lattice points (x + y = 20).
  tris.push_back({{{10, 10, 15}, {10, 20, 15}, {20, 10, 15}}});
  tris.push_back({{{0, 10, 25}, {20, 30, 25}, {0, 30, 25}}});
  // A square split along its diagonal, on voxel faces.
  tris.push_back({{{16, 16, 16}, {24, 16, 16}, {24, 24, 16}}});
  tris.push_back({{{16, 16, 16}, {24, 24, 16}, {16, 24, 16}}});
  expect_matches_reference(soup_of(tris), identity_grid(5), 1);
  expect_matches_reference(soup_of(tris), identity_grid(5), 3);
  // Closed cubes: the face z = 5 sets both z = 4 and z = 5 under the first triangle.
  const VoxRun r = run_voxelize(soup_of({tris[0]}), identity_grid(5), 1);
  bool z4 = false, z5 = false;
  for (const Brick& b : r.bricks)
    for (int i = 0; i < 64; ++i)
      if (b.bits >> i & 1) {
        const Coord3 c = morton_decode(b.code << 6 | static_cast<uint64_t>(i));
        if (c.x == 5 && c.y == 6) (c.z == 4 ? z4 : z5) |= (c.z == 4 || c.z == 5);
      }
  EXPECT_TRUE(z4);
  EXPECT_TRUE(z5);
}

TEST(Voxelize, NearLatticeRounding) {
  // Lattice-vertex triangles moved off the lattice planes by a few units in the last place
  // (through the grid origin): the voxels within rounding distance of a face are the ones
  // the fast path must leave to the SAT, which accepts some and rejects others.
  std::vector<Tri> tris;
  tris.push_back({{{2, 3, 5}, {10, 3, 5}, {2, 12, 5}}});
  tris.push_back({{{9, 1, 1}, {9, 20, 1}, {9, 1, 20}}});
  tris.push_back({{{12, 0, 0}, {0, 12, 0}, {0, 0, 12}}});
  tris.push_back({{{10, 10, 15}, {10, 20, 15}, {20, 10, 15}}});
  tris.push_back({{{3, 3, 3}, {17, 5, 9}, {8, 21, 14}}});
  tris.push_back({{{8, 8, 8}, {8, 8, 8}, {8, 8, 8}}});
  tris.push_back({{{1, 25, 25}, {30, 25, 25}, {30, 25, 25}}});
  tris.push_back({{{16, 16, 16}, {24, 16, 16}, {24, 24, 16}}});
  const TriangleSoup soup = soup_of(tris);
  for (double d : {1e-13, -1e-13, 4e-15, -4e-15, 3e-12, -3e-12, 1e-11}) {
    GridSpec g = identity_grid(5);
    g.origin = {d, -d, 0.5 * d};
    SCOPED_TRACE(testing::Message() << "offset " << d);
    expect_matches_reference(soup, g, 2);
  }
}

TEST(Voxelize, RandomNearLattice) {
  // Random triangles with vertices on the quarter lattice, pushed off it by tiny origin
  // offsets: many voxels sit within rounding distance of a triangle's face, edge or plane.
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed + 500);
    std::vector<Tri> tris;
    for (int i = 0; i < 60; ++i) {
      Tri t;
      const int kind = i % 3;
      const float z = std::round(rnd(rng, 2, 30));
      for (auto& p : t)
        for (int a = 0; a < 3; ++a) p[a] = std::round(rnd(rng, 1, 31) * 4) / 4;
      if (kind == 1)  // in a lattice plane
        for (auto& p : t) p[i % 3 == 1 ? (seed % 3) : 2] = z;
      if (kind == 2)  // a plane x + y + z = k through lattice corners
        for (auto& p : t) p[2] = z + 10 - p[0] * 0.5f - p[1] * 0.25f;
      tris.push_back(t);
    }
    const TriangleSoup soup = soup_of(tris);
    const double d = std::pow(10.0, -std::uniform_real_distribution<double>(11, 16)(rng));
    GridSpec g = identity_grid(5);
    g.origin = {seed % 2 ? d : -d, seed % 3 ? -d : d, 0.5 * d};
    SCOPED_TRACE(testing::Message() << "seed " << seed << " offset " << d);
    expect_matches_reference(soup, g, 1 + static_cast<int>(seed % 2));
  }
}

TEST(Voxelize, LargeLatticePlanes) {
  // Big triangles exactly on lattice planes (the faces of a grid-aligned box): every voxel
  // of such a triangle touches it with zero margin on both sides.
  const float N = 128;
  std::vector<Tri> tris;
  tris.push_back({{{0, 0, 64}, {N, 0, 64}, {N, N, 64}}});
  tris.push_back({{{0, 0, 64}, {N, N, 64}, {0, N, 64}}});
  tris.push_back({{{0, 3, 0}, {N, 5, 0}, {7, N, 0}}});          // on the grid's min face
  tris.push_back({{{N, 0, 0}, {N, N, 9}, {N, 11, N}}});         // on the grid's max face
  tris.push_back({{{1.5f, 32, 2}, {100.25f, 32, 17}, {40, 32, 120.75f}}});
  tris.push_back({{{20, 20, 96.5f}, {90, 30, 96.5f}, {50, 110, 96.5f}}});  // on voxel centres
  std::mt19937 rng(77);
  for (int i = 0; i < 20; ++i) {
    Tri t;
    const int a = i % 3;
    const float c = std::round(rnd(rng, 0, N));
    for (auto& p : t) {
      for (int b = 0; b < 3; ++b) p[b] = rnd(rng, 0, N);
      p[a] = c;
    }
    tris.push_back(t);
  }
  expect_matches_reference(soup_of(tris), identity_grid(7), 2);
  GridSpec g = identity_grid(7);
  g.origin = {1e-13, -2e-14, 5e-15};
  expect_matches_reference(soup_of(tris), g, 1);
}

TEST(Voxelize, ThroughVoxelCorners) {
  std::vector<Tri> tris;
  // Planes x + y + z = k through lattice corners, and vertices on lattice points.
  tris.push_back({{{12, 0, 0}, {0, 12, 0}, {0, 0, 12}}});
  tris.push_back({{{30, 10, 10}, {10, 30, 10}, {10, 10, 30}}});
  tris.push_back({{{3, 3, 3}, {17, 5, 9}, {8, 21, 14}}});
  tris.push_back({{{20, 20, 2}, {28, 24, 6}, {24, 28, 10}}});
  // 2:1 slopes through edges.
  tris.push_back({{{0, 0, 20}, {20, 10, 20}, {0, 10, 30}}});
  expect_matches_reference(soup_of(tris), identity_grid(5), 1);
  expect_matches_reference(soup_of(tris), identity_grid(5), 2);
}

TEST(Voxelize, Slivers) {
  std::mt19937 rng(99);
  std::vector<Tri> tris;
  for (int i = 0; i < 60; ++i) {
    Tri t;
    for (int a = 0; a < 3; ++a) {
      t[0][a] = rnd(rng, 1, 62);
      t[1][a] = rnd(rng, 1, 62);
    }
    const double f = std::uniform_real_distribution<double>(0, 1)(rng);
    const double eps = std::pow(10.0, -std::uniform_real_distribution<double>(1, 7)(rng));
    for (int a = 0; a < 3; ++a)
      t[2][a] = static_cast<float>(t[0][a] + f * (t[1][a] - t[0][a]) + eps * rnd(rng, -1, 1));
    tris.push_back(t);
  }
  // Thin slivers in lattice planes and along lattice lines.
  tris.push_back({{{5, 5, 5}, {50, 5, 5}, {50, 5.0001f, 5}}});
  tris.push_back({{{5, 8, 8}, {50, 8, 8}, {27, 8, 8.00001f}}});
  tris.push_back({{{7, 7, 7}, {40, 40, 40}, {40, 40, 40.0001f}}});
  expect_matches_reference(soup_of(tris), identity_grid(6), 1);
  expect_matches_reference(soup_of(tris), identity_grid(6), 3);
}

TEST(Voxelize, ExactlyDegenerate) {
  std::vector<Tri> tris;
  tris.push_back({{{3.3f, 4.4f, 5.5f}, {20.7f, 9.1f, 2.2f}, {20.7f, 9.1f, 2.2f}}});   // repeated vertex
  tris.push_back({{{2, 2, 2}, {30, 16, 9}, {16, 9, 5.5f}}});                           // collinear
  tris.push_back({{{10.5f, 11.5f, 12.5f}, {10.5f, 11.5f, 12.5f}, {10.5f, 11.5f, 12.5f}}});  // point
  tris.push_back({{{8, 8, 8}, {8, 8, 8}, {8, 8, 8}}});                                 // lattice point
  tris.push_back({{{4, 20, 3.5f}, {4, 20, 3.5f}, {4, 20, 3.5f}}});                     // on a lattice edge
  tris.push_back({{{1, 25, 25}, {30, 25, 25}, {30, 25, 25}}});                         // along a lattice line
  tris.push_back({{{6, 27, 1}, {6, 27, 30}, {6, 27, 12}}});                            // along z, collinear
  tris.push_back({{{0, 0, 0}, {32, 32, 32}, {16, 16, 16}}});                           // main diagonal
  expect_matches_reference(soup_of(tris), identity_grid(5), 1);
  expect_matches_reference(soup_of(tris), identity_grid(5), 2);
  const VoxRun point = run_voxelize(soup_of({tris[3]}), identity_grid(5), 1);
  EXPECT_EQ(voxel_count(point.bricks), 8u);
}

TEST(Voxelize, SpansManyChunks) {
  for (int levels = 7; levels <= 8; ++levels) {
    const float N = static_cast<float>(1 << levels);
    std::vector<Tri> tris;
    tris.push_back({{{0, 0, N}, {N, 0, 0}, {0, N, 0}}});  // the big diagonal, corner to corner
    tris.push_back({{{N * 0.1f, N * 0.9f, N * 0.3f}, {N * 0.8f, N * 0.05f, N * 0.95f}, {N * 0.6f, N * 0.7f, N * 0.1f}}});
    tris.push_back({{{64, 0, 3}, {64, N, 3}, {64, 0, N}}});  // on a chunk boundary plane
    SCOPED_TRACE(testing::Message() << "levels " << levels);
    expect_matches_reference(soup_of(tris), identity_grid(levels), levels == 7 ? 2 : 3);
  }
}

TEST(Voxelize, TouchingGridMaxFace) {
  const float N = 32;
  std::vector<Tri> tris;
  tris.push_back({{{N, 2, 2}, {N, 30, 2}, {N, 2, 30}}});  // on x = N: only x = N-1 exists
  tris.push_back({{{3, N, 3}, {28, N, 9}, {5, 20, 30}}});
  tris.push_back({{{N, N, N}, {N, N, N}, {N, N, N}}});    // the grid's max corner
  tris.push_back({{{0, 0, 0}, {N, 0, 0}, {N, N, N}}});
  expect_matches_reference(soup_of(tris), identity_grid(5), 1);
  const VoxRun corner = run_voxelize(soup_of({tris[2]}), identity_grid(5), 1);
  ASSERT_EQ(corner.bricks.size(), 1u);
  EXPECT_EQ(voxel_count(corner.bricks), 1u);
  EXPECT_EQ(corner.bricks[0].code, morton_encode(31, 31, 31) >> 6);
}

TEST(Voxelize, OutsideAndTinyGrids) {
  std::vector<Tri> tris;
  tris.push_back({{{-5, -5, -5}, {-1, -2, -3}, {-4, -1, -2}}});  // fully outside
  tris.push_back({{{-3, 1, 1}, {3, 2, 1}, {1, 3, 2}}});           // partly outside
  tris.push_back({{{0.5f, 0.5f, 0.5f}, {3.5f, 1, 2}, {2, 3.9f, 3.9f}}});
  for (int levels = 2; levels <= 4; ++levels) expect_matches_reference(soup_of(tris), identity_grid(levels), 2);
}

TEST(Voxelize, IdenticalForThreadCounts) {
  // Level 9: 8^3 chunks, several hundred of them non-empty, more than the pipeline's window.
  std::mt19937 rng(2024);
  auto tris = random_triangles(rng, 1500, 512, 30);
  tris.push_back({{{0, 0, 512}, {512, 0, 0}, {0, 512, 0}}});
  tris.push_back({{{0, 0, 0}, {512, 512, 0}, {512, 0, 512}}});
  tris.push_back({{{0, 0, 0}, {0, 512, 512}, {512, 512, 512}}});
  const TriangleSoup soup = soup_of(tris);
  const GridSpec grid = identity_grid(9);
  const VoxRun base = run_voxelize(soup, grid, 1);
  EXPECT_TRUE(base.ordered);
  EXPECT_TRUE(base.nonzero);
  EXPECT_GT(base.stats.chunks, 200u);
  for (int threads : {2, 3, 7}) {
    const VoxRun r = run_voxelize(soup, grid, threads);
    EXPECT_TRUE(r.ordered);
    EXPECT_TRUE(r.nonzero);
    EXPECT_EQ(r.bricks, base.bricks) << threads << " threads";
    EXPECT_EQ(r.stats.voxels, base.stats.voxels);
    EXPECT_EQ(r.stats.bricks, base.stats.bricks);
    EXPECT_EQ(r.stats.chunks, base.stats.chunks);
    EXPECT_EQ(r.stats.bin_entries, base.stats.bin_entries);
  }
  // A slow, irregular sink: the workers run ahead until the window is full and wait.
  std::vector<Brick> slow;
  uint64_t spin = 0;
  voxelize(soup, grid, 3, [&](std::span<const Brick> bs) {
    for (uint64_t i = 0; i < (bs.size() % 7) * 20000; ++i) spin = spin * 31 + i;
    slow.insert(slow.end(), bs.begin(), bs.end());
  });
  EXPECT_EQ(slow, base.bricks) << spin;
}

TEST(Voxelize, IdenticalForChunkSizes) {
  // The chunk side is a cost choice only: every side from 4 to 128 gives the same stream.
  std::mt19937 rng(77);
  auto tris = random_triangles(rng, 800, 512, 60);
  tris.push_back({{{0, 0, 512}, {512, 0, 0}, {0, 512, 0}}});
  tris.push_back({{{128, 0, 3}, {128, 512, 3}, {128, 0, 512}}});  // on a 128 boundary plane
  const TriangleSoup soup = soup_of(tris);
  const GridSpec grid = identity_grid(9);
  std::vector<Brick> base;
  voxelize_with_chunk_bits(soup, grid, 1, 6, [&](std::span<const Brick> b) { base.insert(base.end(), b.begin(), b.end()); });
  ASSERT_FALSE(base.empty());
  uint64_t prev_chunks = 0;
  for (int cb : {7, 5, 4, 3, 2}) {
    for (int threads : {1, 3}) {
      std::vector<Brick> got;
      const VoxelizeStats st = voxelize_with_chunk_bits(
          soup, grid, threads, cb, [&](std::span<const Brick> b) { got.insert(got.end(), b.begin(), b.end()); });
      EXPECT_EQ(got, base) << "chunk bits " << cb << ", " << threads << " threads";
      if (threads == 1) {
        EXPECT_GT(st.chunks, prev_chunks) << cb;  // smaller chunks: more of them
        prev_chunks = st.chunks;
      }
    }
  }
  EXPECT_THROW(voxelize_with_chunk_bits(soup, grid, 1, 8, [](std::span<const Brick>) {}), UsageError);
  EXPECT_EQ(voxelize_chunk_bits(9), 6);
  EXPECT_EQ(voxelize_chunk_bits(kLargeChunkLevels), 7);
  EXPECT_EQ(voxelize_chunk_bits(19), 7);
}

TEST(Voxelize, SinkExceptionPropagates) {
  std::mt19937 rng(5);
  const TriangleSoup soup = soup_of(random_triangles(rng, 1000, 512, 40));
  for (int threads : {1, 2, 3, 7}) {
    int calls = 0;
    EXPECT_THROW(voxelize(soup, identity_grid(9), threads,
                          [&](std::span<const Brick>) {
                            if (++calls == 3) throw std::runtime_error("stop");
                          }),
                 std::runtime_error);
  }
}

TEST(Voxelize, EmptySoup) {
  const VoxRun r = run_voxelize(TriangleSoup{}, identity_grid(6), 2);
  EXPECT_TRUE(r.bricks.empty());
  EXPECT_EQ(r.stats.voxels, 0u);
}

}  // namespace
}  // namespace ssv
