// The built-in procedural scenes (builders/mesh/procedural_scenes.cpp) and the shape kit
// behind them (builders/mesh/procedural_shapes.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <unordered_map>
#include <string>
#include <vector>

#include "builders/mesh/procedural_shapes.h"
#include "builders/mesh/scene_load.h"
#include "common/errors.h"

namespace ssv {
namespace {

constexpr double kPi = std::numbers::pi;
using proc::Mesh;
using proc::Xform;

uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xCBF29CE484222325ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001B3ull;
  }
  return h;
}

uint64_t soup_hash(const TriangleSoup& s) {
  uint64_t h = fnv1a64(s.vertices.data(), s.vertices.size() * sizeof(s.vertices[0]));
  return fnv1a64(s.triangles.data(), s.triangles.size() * sizeof(s.triangles[0]), h);
}

// Every directed edge has exactly one reversed partner: closed, consistently oriented.
bool closed_and_oriented(const std::vector<std::array<uint32_t, 3>>& tris) {
  auto key = [](uint32_t a, uint32_t b) { return uint64_t{a} << 32 | b; };
  std::unordered_map<uint64_t, int> directed;
  directed.reserve(tris.size() * 3);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++directed[key(t[k], t[(k + 1) % 3])];
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    auto it = directed.find(key(uint32_t(e & 0xFFFFFFFFu), uint32_t(e >> 32)));
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += glm::dot(m.vertices[t[0]], glm::cross(m.vertices[t[1]], m.vertices[t[2]])) / 6.0;
  return v;
}

// True when the two point sets agree within tol (each point of either has a partner in
// the other) and have the same size.
bool same_point_set(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double tol) {
  if (a.size() != b.size()) return false;
  auto covered = [tol](const std::vector<glm::dvec3>& from, const std::vector<glm::dvec3>& to) {
    const double cell = 4 * tol;
    // Cells packed into one 64-bit key (21 bits per axis; the scenes are far smaller).
    auto cell_of = [cell](double v) { return int64_t(std::floor(v / cell)); };
    auto pack = [](int64_t x, int64_t y, int64_t z) {
      const int64_t m = (int64_t{1} << 21) - 1;
      return uint64_t(x & m) | uint64_t(y & m) << 21 | uint64_t(z & m) << 42;
    };
    std::unordered_map<uint64_t, std::vector<glm::dvec3>> grid;
    grid.reserve(to.size());
    for (const auto& p : to) grid[pack(cell_of(p.x), cell_of(p.y), cell_of(p.z))].push_back(p);
    for (const auto& p : from) {
      const int64_t kx = cell_of(p.x), ky = cell_of(p.y), kz = cell_of(p.z);
      bool found = false;
      for (int dx = -1; dx <= 1 && !found; ++dx)
        for (int dy = -1; dy <= 1 && !found; ++dy)
          for (int dz = -1; dz <= 1 && !found; ++dz) {
            auto it = grid.find(pack(kx + dx, ky + dy, kz + dz));
            if (it == grid.end()) continue;
            for (const auto& q : it->second)
              if (glm::length(p - q) <= tol) {
                found = true;
                break;
              }
          }
      if (!found) return false;
    }
    return true;
  };
  return covered(a, b) && covered(b, a);
}

std::vector<glm::dvec3> range_points(const TriangleSoup& s, uint32_t begin, uint32_t end, const Xform& x = {}) {
  std::vector<glm::dvec3> out;
  for (uint32_t i = begin; i < end; ++i)
    out.push_back(x.apply({s.vertices[i][0], s.vertices[i][1], s.vertices[i][2]}));
  return out;
}

TEST(ProceduralScenes, NamesAreTheThreeScenes) {
  EXPECT_EQ(procedural_scene_names(), (std::vector<std::string>{"plant", "statue", "atrium"}));
}

TEST(ProceduralScenes, EveryNameBuildsAValidSoup) {
  for (const auto& name : procedural_scene_names()) {
    SCOPED_TRACE(name);
    const auto t0 = std::chrono::steady_clock::now();
    const TriangleSoup s = make_procedural_scene(name);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(s.triangle_count(), 20000u);
    EXPECT_LE(s.triangle_count(), 400000u);
    for (const auto& v : s.vertices)
      for (float c : v) ASSERT_TRUE(std::isfinite(c));
    for (const auto& t : s.triangles)
      for (uint32_t i : t) ASSERT_LT(i, s.vertices.size());
    EXPECT_LT(s.degenerate_count() * 100, s.triangle_count());
    std::array<double, 3> lo, hi;
    s.bounds(lo, hi);
    double ext_min = 1e300, ext_max = 0;
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(hi[a] - lo[a], 0.0) << "axis " << a;
      ext_min = std::min(ext_min, hi[a] - lo[a]);
      ext_max = std::max(ext_max, hi[a] - lo[a]);
    }
    EXPECT_GE(ext_min, 0.25 * ext_max) << "a needle, not a box";
    // Median edge a few voxels on a 1024 grid over the largest extent.
    std::vector<double> edges;
    for (size_t i = 0; i < s.triangles.size(); i += 7) {
      const auto& a = s.vertices[s.triangles[i][0]];
      const auto& b = s.vertices[s.triangles[i][1]];
      edges.push_back(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) * 1024.0 / ext_max);
    }
    std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
    EXPECT_LT(edges[edges.size() / 2], 6.0);
    std::printf("  proc:%-6s %7zu triangles %7zu vertices  %6.1f ms  bbox [%.2f %.2f %.2f]..[%.2f %.2f %.2f]\n",
                name.c_str(), s.triangle_count(), s.vertices.size(), ms, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  }
}

TEST(ProceduralScenes, BuildingTwiceIsBitIdentical) {
  for (const auto& name : procedural_scene_names()) {
    SCOPED_TRACE(name);
    const TriangleSoup a = make_procedural_scene(name);
    const TriangleSoup b = make_procedural_scene(name);
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    EXPECT_EQ(0, std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(a.vertices[0])));
    EXPECT_EQ(0, std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(a.triangles[0])));
    EXPECT_EQ(soup_hash(a), soup_hash(b));
  }
  // The scenes differ from one another.
  EXPECT_NE(soup_hash(make_procedural_scene("plant")), soup_hash(make_procedural_scene("atrium")));
}

TEST(ProceduralScenes, UnknownNameThrowsInputError) {
  EXPECT_THROW(make_procedural_scene("xyz"), InputError);
  EXPECT_THROW(make_procedural_scene(""), InputError);
  EXPECT_THROW(make_procedural_scene("proc:plant"), InputError);  // the prefix is not part of the name
  try {
    make_procedural_scene("xyz");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "unknown procedural scene 'proc:xyz'; known: proc:plant, proc:statue, proc:atrium");
  }
}

TEST(ProceduralScenes, PlantHoldsRotatedAndMirroredCopies) {
  proc::PlantLayout layout;
  const TriangleSoup s = proc::make_plant(&layout);
  EXPECT_EQ(soup_hash(s), soup_hash(make_procedural_scene("plant")));
  ASSERT_EQ(layout.copies.size(), 4u);
  const proc::PlantCopy& orig = layout.copies[0];
  ASSERT_EQ(orig.name, "identity");
  ASSERT_GT(orig.triangle_end - orig.triangle_begin, 5000u);
  EXPECT_FALSE(orig.placement.mirrors());
  // Each copy's vertex set is the original's under a world-space rotation or mirror.
  const std::map<std::string, Xform> world = {
      {"rot180", Xform::rotate_y(2)}, {"mirror_x", Xform::mirror(0)}, {"rot90", Xform::rotate_y(1)}};
  const auto original = range_points(s, orig.vertex_begin, orig.vertex_end);
  for (size_t i = 1; i < layout.copies.size(); ++i) {
    const proc::PlantCopy& c = layout.copies[i];
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(world.count(c.name));
    EXPECT_EQ(c.placement.mirrors(), c.name == "mirror_x");
    EXPECT_EQ(c.vertex_end - c.vertex_begin, orig.vertex_end - orig.vertex_begin);
    EXPECT_EQ(c.triangle_end - c.triangle_begin, orig.triangle_end - orig.triangle_begin);
    const auto expected = range_points(s, orig.vertex_begin, orig.vertex_end, world.at(c.name));
    const auto actual = range_points(s, c.vertex_begin, c.vertex_end);
    EXPECT_TRUE(same_point_set(actual, expected, 1e-4));
    // And not trivially: the copy is not where the original is.
    EXPECT_FALSE(same_point_set(actual, original, 1e-4));
  }
  // The mirror is exact in single precision too (about x = 0, the root cube's centre plane,
  // since the ground slab is centred), so the voxelization can be exactly symmetric.
  const proc::PlantCopy& mx = layout.copies[2];
  ASSERT_EQ(mx.name, "mirror_x");
  for (uint32_t i = 0; i < orig.vertex_end - orig.vertex_begin; ++i) {
    const auto& a = s.vertices[orig.vertex_begin + i];
    const auto& b = s.vertices[mx.vertex_begin + i];
    ASSERT_TRUE(b[0] == -a[0] && b[1] == a[1] && b[2] == a[2]) << i;
  }
  std::array<double, 3> lo, hi;
  s.bounds(lo, hi);
  EXPECT_EQ(lo[0], -hi[0]);
  // The mirrored copy keeps outward winding: its triangles are the original's reflected
  // with two indices swapped.
  const proc::PlantCopy& m = layout.copies[2];
  ASSERT_EQ(m.name, "mirror_x");
  for (uint32_t t = 0; t < orig.triangle_end - orig.triangle_begin; t += 97) {
    const auto& a = s.triangles[orig.triangle_begin + t];
    const auto& b = s.triangles[m.triangle_begin + t];
    EXPECT_EQ(b[0] - m.vertex_begin, a[0] - orig.vertex_begin);
    EXPECT_EQ(b[1] - m.vertex_begin, a[2] - orig.vertex_begin);
    EXPECT_EQ(b[2] - m.vertex_begin, a[1] - orig.vertex_begin);
  }
}

TEST(ProceduralScenes, StatueIsWatertightAndAsymmetric) {
  const TriangleSoup s = make_procedural_scene("statue");
  EXPECT_TRUE(closed_and_oriented(s.triangles));
  const auto pts = range_points(s, 0, static_cast<uint32_t>(s.vertices.size()));
  for (int axis = 0; axis < 3; ++axis) {
    const auto mirrored = range_points(s, 0, static_cast<uint32_t>(pts.size()), Xform::mirror(axis));
    EXPECT_FALSE(same_point_set(pts, mirrored, 1e-3)) << "mirror-symmetric in axis " << axis;
  }
}

TEST(ProceduralShapes, SplitMixIsTheReferenceStream) {
  // splitmix64 seeded with 1234567: the published reference outputs.
  proc::SplitMix64 r(1234567);
  EXPECT_EQ(r.next(), 6457827717110365317ull);
  EXPECT_EQ(r.next(), 3203168211198807973ull);
  EXPECT_EQ(r.next(), 9817491932198370423ull);
  proc::SplitMix64 u(7);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.uniform();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
  }
}

TEST(ProceduralShapes, TransformsAreExactAxisMaps) {
  const glm::dvec3 p(1.25, -2.5, 3.75);
  EXPECT_EQ(Xform::rotate_y(1).apply({1, 0, 0}), glm::dvec3(0, 0, -1));
  EXPECT_EQ(Xform::rotate_y(2).apply(p), glm::dvec3(-1.25, -2.5, -3.75));
  EXPECT_EQ((Xform::rotate_y(1) * Xform::rotate_y(3)).apply(p), p);
  EXPECT_EQ(Xform::mirror(0).apply(p), glm::dvec3(-1.25, -2.5, 3.75));
  EXPECT_TRUE(Xform::mirror(2).mirrors());
  EXPECT_FALSE(Xform::rotate_y(1).mirrors());
  EXPECT_EQ((Xform::translate({1, 2, 3}) * Xform::mirror(1)).apply(p), glm::dvec3(2.25, 4.5, 6.75));
  const Xform f = Xform::frame({0, 0, 0}, {1, 0, 0});
  EXPECT_EQ(f.apply({0, 2, 0}), glm::dvec3(2, 0, 0));
  EXPECT_NEAR(glm::determinant(f.m), 1.0, 1e-15);
}

TEST(ProceduralShapes, SolidsAreClosedAndOutward) {
  const double e = 0.1;
  Mesh box;
  proc::add_box(box, {0, 0, 0}, {1, 2, 3});
  const std::vector<glm::dvec3> run = {{0, 0, 0}, {0, 2, 0}, {3, 2, 0}, {3, 2, 2}, {1, 1, 3}};
  const std::vector<glm::dvec2> ring = {{1.0, 0.0}, {1.5, 0.0}, {1.5, 0.5}, {1.0, 0.5}};
  const struct {
    const char* name;
    Mesh mesh;
    double volume;  // expected, or 0 to check the sign only
  } cases[] = {
      {"box", box, 6.0},
      {"cylinder", proc::cylinder(0.5, 2.0, e), kPi * 0.25 * 2.0},
      {"sphere", proc::sphere(1.0, e), 4.0 / 3.0 * kPi},
      {"torus", proc::torus(2.0, 0.3, e), 2 * kPi * kPi * 2.0 * 0.09},
      {"vessel", proc::vessel(1.0, 3.0, e), kPi * 3.0 + 2.0 / 3.0 * kPi * 0.5},
      {"drum", proc::drum(1.0, 3.0, e), kPi * 3.0 + 4.0 / 3.0 * kPi * 0.5},
      {"ring", proc::revolve(ring, 64, true), kPi * (1.5 * 1.5 - 1.0) * 0.5},
      {"pipe", proc::pipe_run(run, 0.2, 0.5, e), 0.0},
      {"arch", proc::arch_block(4.0, 1.5, 2.0, 0.5, e), (4.0 * 2.0 - kPi * 1.5 * 1.5 / 2) * 0.5},
      {"arch_no_sides", proc::arch_block(2.0, 1.0, 1.5, 0.5, e), (2.0 * 1.5 - kPi / 2) * 0.5},
      {"geodesic", proc::geodesic_sphere(16), 4.0 / 3.0 * kPi},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(closed_and_oriented(c.mesh.triangles));
    const double v = signed_volume(c.mesh);
    EXPECT_GT(v, 0.0);
    if (c.volume > 0) EXPECT_NEAR(v, c.volume, 0.03 * c.volume);
    EXPECT_EQ(c.mesh.to_soup().degenerate_count(), 0u);
  }
  // A mirrored append keeps the outward winding.
  Mesh mirrored;
  mirrored.append(proc::vessel(1.0, 3.0, e), Xform::mirror(1));
  EXPECT_GT(signed_volume(mirrored), 0.0);
}

TEST(ProceduralShapes, GeodesicSphereCounts) {
  for (int n : {1, 2, 5, 8}) {
    const Mesh m = proc::geodesic_sphere(n);
    EXPECT_EQ(m.triangles.size(), size_t(20 * n * n));
    EXPECT_EQ(m.vertices.size(), size_t(10 * n * n + 2));
    for (const auto& v : m.vertices) EXPECT_NEAR(glm::length(v), 1.0, 1e-12);
    EXPECT_TRUE(closed_and_oriented(m.triangles));
  }
}

TEST(ProceduralShapes, PolySinMatchesSin) {
  for (double x = -40.0; x <= 40.0; x += 0.0137) EXPECT_NEAR(proc::poly_sin(x), std::sin(x), 2e-7) << x;
}

}  // namespace
}  // namespace ssv
