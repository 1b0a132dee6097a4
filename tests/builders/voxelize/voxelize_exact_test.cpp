// The voxelizer against an exact predicate that shares no code or method with its
// separating-axis test. Vertices lie on a 2^-k lattice, so in units of 2^-30 every
// coordinate is an integer below 2^38. The triangle meets the closed cube B iff the
// barycentric feasibility problem
//     lambda1, lambda2 >= 0, lambda1 + lambda2 <= 1,  V0 + lambda1 E1 + lambda2 E2 in B
// has a solution. Its solution set is a bounded polygon in (lambda1, lambda2); it is
// non-empty iff one of its vertices exists, i.e. iff two of the nine constraint lines
// meet (Cramer, exact in __int128: 39-bit coefficients, 79-bit determinants, 120-bit
// checks) in a point that satisfies all nine. Segments and points need no special case.
//
// Coarse lattice (k = 2): the voxelizer's double SAT is exact there (every product fits
// 53 bits), so its voxels must be exactly the predicate's, touching cubes included.
// Fine lattice (k = 16, the most a float holds in a 2^6 grid): the SAT's axes are still
// exact but the normal's projection n.q rounds (72-bit products), so within ~2^-40 of
// touching it may decide either way. Every voxel whose cube shrunk by 2^-30 meets a
// triangle must be set, and none whose cube grown by 2^-30 meets none.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <random>
#include <set>
#include <vector>

#include "builders/voxelize/voxelize.h"
#include "common/morton.h"

namespace ssv {
namespace {

using i128 = __int128;
constexpr int kScaleBits = 30;  // integer unit: 2^-30 voxel
constexpr int64_t kOne = int64_t(1) << kScaleBits;

using Tri = std::array<std::array<float, 3>, 3>;
using IV = std::array<int64_t, 3>;  // a vertex in units of 2^-30

IV scaled(const std::array<float, 3>& p) {
  IV v;
  for (int a = 0; a < 3; ++a) {
    const double s = std::ldexp(double(p[a]), kScaleBits);
    EXPECT_EQ(s, std::floor(s)) << "vertex not on the 2^-30 lattice";
    v[a] = int64_t(s);
  }
  return v;
}

// Does the closed triangle (V0, V1, V2) meet the closed box [lo, hi] (per axis, 2^-30 units)?
bool meets(const std::array<IV, 3>& V, const IV& lo, const IV& hi) {
  // Constraints alpha * l1 + beta * l2 <= gamma.
  i128 al[9], be[9], ga[9];
  int m = 0;
  al[m] = -1, be[m] = 0, ga[m++] = 0;
  al[m] = 0, be[m] = -1, ga[m++] = 0;
  al[m] = 1, be[m] = 1, ga[m++] = 1;
  for (int a = 0; a < 3; ++a) {
    const i128 e1 = V[1][a] - V[0][a], e2 = V[2][a] - V[0][a];
    al[m] = -e1, be[m] = -e2, ga[m++] = i128(V[0][a]) - lo[a];  // P_a >= lo_a
    al[m] = e1, be[m] = e2, ga[m++] = i128(hi[a]) - V[0][a];    // P_a <= hi_a
  }
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j) {
      i128 d = al[i] * be[j] - al[j] * be[i];
      if (d == 0) continue;
      i128 n1 = ga[i] * be[j] - ga[j] * be[i], n2 = al[i] * ga[j] - al[j] * ga[i];
      if (d < 0) d = -d, n1 = -n1, n2 = -n2;
      bool ok = true;
      for (int k = 0; k < m && ok; ++k) ok = al[k] * n1 + be[k] * n2 <= ga[k] * d;
      if (ok) return true;
    }
  return false;
}

// The cube of voxel (x, y, z) widened by `grow` units of 2^-30 on every side (negative: shrunk).
bool meets_voxel(const std::array<IV, 3>& V, const IV& c, int64_t grow) {
  IV lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = c[a] * kOne - grow, hi[a] = (c[a] + 1) * kOne + grow;
  return meets(V, lo, hi);
}

TriangleSoup soup_of(const std::vector<Tri>& tris) {
  TriangleSoup s;
  for (const Tri& t : tris) {
    const uint32_t b = uint32_t(s.vertices.size());
    for (const auto& p : t) s.vertices.push_back(p);
    s.triangles.push_back({b, b + 1, b + 2});
  }
  return s;
}

GridSpec identity_grid(int levels) {
  GridSpec g;
  g.levels = levels;
  g.size = double(uint64_t{1} << levels);
  return g;
}

std::set<uint64_t> voxelized(const std::vector<Tri>& tris, int levels) {
  std::set<uint64_t> out;
  voxelize(soup_of(tris), identity_grid(levels), 2, [&](std::span<const Brick> bs) {
    for (const Brick& b : bs)
      for (unsigned i = 0; i < 64; ++i)
        if (b.bits >> i & 1) out.insert(b.code << 6 | i);
  });
  return out;
}

struct Expected {
  std::set<uint64_t> exact, must, may;
};

Expected expected(const std::vector<Tri>& tris, int levels, bool with_bounds) {
  const int64_t n = int64_t(1) << levels;
  Expected e;
  for (const Tri& t : tris) {
    const std::array<IV, 3> V = {scaled(t[0]), scaled(t[1]), scaled(t[2])};
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double mn = std::min({t[0][a], t[1][a], t[2][a]}), mx = std::max({t[0][a], t[1][a], t[2][a]});
      lo[a] = std::max<int64_t>(0, int64_t(std::floor(mn)) - 1);
      hi[a] = std::min<int64_t>(n - 1, int64_t(std::floor(mx)) + 1);
    }
    for (int64_t z = lo[2]; z <= hi[2]; ++z)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t x = lo[0]; x <= hi[0]; ++x) {
          const IV c = {x, y, z};
          const uint64_t code = morton_encode(uint32_t(x), uint32_t(y), uint32_t(z));
          const bool hit = meets_voxel(V, c, 0);
          if (hit) e.exact.insert(code);
          if (!with_bounds) continue;
          if (hit ? meets_voxel(V, c, -1) : false) e.must.insert(code);
          if (hit || meets_voxel(V, c, 1)) e.may.insert(code);
        }
  }
  return e;
}

float on_lattice(std::mt19937_64& rng, double lo, double hi, int k) {
  const double x = std::uniform_real_distribution<double>(lo, hi)(rng);
  return float(std::ldexp(std::round(std::ldexp(x, k)), -k));
}

// Random, axis-aligned, sliver, segment and point triangles with vertices on a 2^-k lattice,
// in a 2^levels grid, some reaching outside it.
std::vector<Tri> triangles(uint64_t seed, int k, int levels, int count) {
  std::mt19937_64 rng(seed);
  const double n = double(1 << levels);
  auto pick = [&](unsigned m) { return unsigned(rng() % m); };
  std::vector<Tri> tris;
  for (int i = 0; i < count; ++i) {
    Tri t;
    const double size = pick(4) == 0 ? 12 : 4;  // mostly small: the brute force is per bbox voxel
    std::array<double, 3> base;
    for (int a = 0; a < 3; ++a) base[a] = std::uniform_real_distribution<double>(-2, n + 2 - size)(rng);
    for (auto& p : t)
      for (int a = 0; a < 3; ++a) p[a] = on_lattice(rng, base[a], base[a] + size, k);
    switch (i % 8) {
      case 0:
      case 1: break;  // random
      case 2: {       // axis-aligned: in a plane x_a = c, often a lattice plane
        const unsigned a = pick(3);
        const float c = pick(2) ? std::round(t[0][a]) : t[0][a];
        for (auto& p : t) p[a] = c;
        if (pick(2)) {  // and one edge along a lattice line
          const unsigned b = (a + 1) % 3;
          t[1][b] = t[0][b] = std::round(t[0][b]);
        }
        break;
      }
      case 3: {  // sliver: the third vertex near the first edge, on it or a lattice step off
        const double f = double(pick(9)) / 8;
        for (int a = 0; a < 3; ++a) t[2][a] = float(t[0][a] + f * (t[1][a] - t[0][a]));
        t[2][pick(3)] += float(std::ldexp(double(pick(3)) - 1, -k));
        break;
      }
      case 4: t[2] = t[1]; break;  // segment: repeated vertex
      case 5:                      // segment: collinear, the third vertex on the line
        for (int a = 0; a < 3; ++a) t[2][a] = float(t[0][a] + 2 * (t[1][a] - t[0][a]));
        break;
      case 6: t[1] = t[2] = t[0]; break;  // point
      case 7:                             // vertices on lattice points: touches edges and corners
        for (auto& p : t)
          for (int a = 0; a < 3; ++a) p[a] = std::round(p[a]);
        break;
    }
    tris.push_back(t);
  }
  return tris;
}

TEST(VoxelizeExact, ExactPredicateSelfCheck) {
  // A point on a cube corner meets the 8 cubes around it; a segment along an edge meets 4.
  const std::array<IV, 3> corner = {IV{3 * kOne, 3 * kOne, 3 * kOne}, IV{3 * kOne, 3 * kOne, 3 * kOne},
                                    IV{3 * kOne, 3 * kOne, 3 * kOne}};
  int hits = 0;
  for (int64_t x = 1; x <= 3; ++x)
    for (int64_t y = 1; y <= 3; ++y)
      for (int64_t z = 1; z <= 3; ++z) hits += meets_voxel(corner, {x, y, z}, 0);
  EXPECT_EQ(hits, 8);
  EXPECT_FALSE(meets_voxel(corner, {3, 3, 3}, -1));  // shrunk: the corner is outside
  const std::array<IV, 3> edge = {IV{0, 2 * kOne, 2 * kOne}, IV{5 * kOne, 2 * kOne, 2 * kOne},
                                  IV{5 * kOne, 2 * kOne, 2 * kOne}};
  hits = 0;
  for (int64_t y = 0; y <= 3; ++y)
    for (int64_t z = 0; z <= 3; ++z) hits += meets_voxel(edge, {2, y, z}, 0);
  EXPECT_EQ(hits, 4);
  // A triangle passing a cube corner at distance 2^-30 along (1,1,1): misses, meets grown.
  const int64_t s = 3 * kOne + 1;  // plane x + y + z = s
  const std::array<IV, 3> tri = {IV{s, 0, 0}, IV{0, s, 0}, IV{0, 0, s}};
  EXPECT_FALSE(meets_voxel(tri, {0, 0, 0}, 0));
  EXPECT_TRUE(meets_voxel(tri, {0, 0, 0}, 1));
  EXPECT_TRUE(meets_voxel(tri, {1, 0, 0}, 0));
}

TEST(VoxelizeExact, CoarseLatticeExactlyTheExactPredicate) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const auto tris = triangles(seed, 2, 6, 120);
    const Expected e = expected(tris, 6, false);
    const std::set<uint64_t> got = voxelized(tris, 6);
    ASSERT_FALSE(e.exact.empty());
    std::vector<uint64_t> extra, missing;
    std::set_difference(got.begin(), got.end(), e.exact.begin(), e.exact.end(), std::back_inserter(extra));
    std::set_difference(e.exact.begin(), e.exact.end(), got.begin(), got.end(), std::back_inserter(missing));
    ASSERT_TRUE(extra.empty() && missing.empty())
        << "seed " << seed << ": " << extra.size() << " voxels the exact predicate rejects, " << missing.size()
        << " it accepts are missing";
  }
}

TEST(VoxelizeExact, FineLatticeWithinRoundingOfTheExactPredicate) {
  size_t differ = 0, total = 0;
  for (uint64_t seed = 11; seed <= 16; ++seed) {
    const auto tris = triangles(seed, 16, 6, 120);
    const Expected e = expected(tris, 6, true);
    const std::set<uint64_t> got = voxelized(tris, 6);
    for (uint64_t c : e.must) ASSERT_TRUE(got.count(c)) << "seed " << seed << ": a voxel the triangle crosses is missing";
    for (uint64_t c : got) ASSERT_TRUE(e.may.count(c)) << "seed " << seed << ": a voxel no triangle comes near is set";
    for (uint64_t c : got) differ += !e.exact.count(c);
    for (uint64_t c : e.exact) differ += !got.count(c);
    total += e.exact.size();
  }
  EXPECT_GT(total, 1000u);
  RecordProperty("voxels", int(total));
  RecordProperty("rounding_differences", int(differ));
}

}  // namespace
}  // namespace ssv
