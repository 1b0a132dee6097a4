// The float traversal (raytrace/shaders/traverse.h, as the CPU tracer runs it) against an
// exact reference that shares no arithmetic with it. The reference reads each float of the
// ray as the exact dyadic rational it is (m * 2^e), writes every plane crossing time as a
// rational num / den * 2^exp and compares times with 128-bit integer cross products; it
// never forms (p - o) * inv_d. It walks no grid either: for every set voxel it intersects
// the ray's slab intervals, so the first hit is the voxel with the earliest non-empty
// interval. The rules it encodes are the ones raytrace/README.md documents ("Exact ties").
//
// Two classes of rays:
//  - exact rays: directions whose components are 0, -0, +-2^j, denormals, or one 1e-30
//    component, origins on a dyadic grid coarse enough that every float operation of the
//    traversal on them is exact (also from 1e6 scene sizes away). On these, and on their
//    many exact ties (they are aimed at voxel corners, edges and faces, and graze faces and
//    edges), the float traversal must find exactly the reference's voxel, entry axis and t.
//  - general rays: any float direction. inv_d = 1/d is rounded, so the float traversal
//    walks a ray whose plane times are perturbed by a bounded amount (derived below), and
//    exact ties are decided by the rounded times. Every voxel the exact ray crosses by more
//    than that bound must be found, and the voxel reported must be one the exact ray passes
//    within that bound of.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_set>
#include <vector>

#include "raytrace/cpu/cpu_tracer.h"
#include "tests/test_build.h"
#include "tests/test_formats.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

using i128 = __int128;
using u128 = unsigned __int128;
constexpr long double kU = 0x1p-24L;  // float unit roundoff
const float kInf = std::numeric_limits<float>::infinity();

// A float as the exact dyadic m * 2^e (m odd unless 0).
struct Dyadic {
  int64_t m = 0;
  int e = 0;
};

Dyadic dyadic_of(float x) {
  if (x == 0) return {};
  int e = 0;
  const double f = std::frexp(double(x), &e);  // |f| in [0.5, 1), exact
  Dyadic d{int64_t(std::ldexp(f, 30)), e - 30};
  while ((d.m & 1) == 0) d.m /= 2, ++d.e;
  return d;
}

int bit_length(u128 x) {
  const uint64_t hi = uint64_t(x >> 64), lo = uint64_t(x);
  return hi ? 128 - __builtin_clzll(hi) : (lo ? 64 - __builtin_clzll(lo) : 0);
}

// A ray parameter: -inf, +inf, or num / den * 2^exp exactly (den > 0).
struct Time {
  int inf = 0;  // -1, 0 (finite), +1
  i128 num = 0;
  int64_t den = 1;
  int exp = 0;
};
const Time kZero{};
const Time kMinusInf{-1};
const Time kPlusInf{1};

// |x| * 2^ex vs |y| * 2^ey for x, y != 0.
int compare_magnitudes(u128 x, int ex, u128 y, int ey) {
  const int lx = bit_length(x) + ex, ly = bit_length(y) + ey;
  if (lx != ly) return lx < ly ? -1 : 1;
  if (ex > ey) x <<= (ex - ey);  // the shifted value has bit_length(y) bits: no overflow
  else y <<= (ey - ex);
  return x == y ? 0 : (x < y ? -1 : 1);
}

int compare(const Time& a, const Time& b) {
  if (a.inf || b.inf) return a.inf == b.inf ? 0 : (a.inf < b.inf ? -1 : 1);
  const i128 x = a.num * b.den, y = b.num * a.den;  // |num| < 2^87, den < 2^31
  const int sx = (x > 0) - (x < 0), sy = (y > 0) - (y < 0);
  if (sx != sy) return sx < sy ? -1 : 1;
  if (sx == 0) return 0;
  const int m = compare_magnitudes(u128(x < 0 ? -x : x), a.exp, u128(y < 0 ? -y : y), b.exp);
  return sx > 0 ? m : -m;
}

long double to_ld(const Time& t) {
  if (t.inf) return t.inf * std::numeric_limits<long double>::infinity();
  return std::ldexp((long double)t.num / (long double)t.den, t.exp);
}

// How one axis of the ray moves. kStill: d = +0 or -0. kCreepUp/kCreepDown: d != 0 but 1/d
// overflows to +-inf (|d| < 2^-128, the denormals): never crosses a plane, but its sign
// decides the side of a plane the origin lies in (see raytrace/README.md).
enum class Motion { kStill, kCreepUp, kCreepDown, kUp, kDown };

struct ExactAxis {
  Dyadic o, d;
  Motion motion = Motion::kStill;
  // Sign of p - o, exactly.
  int side(int64_t p) const {
    const int e0 = std::min(o.e, 0);
    const i128 num = (i128(p) << (-e0)) - (i128(o.m) << (o.e - e0));
    return (num > 0) - (num < 0);
  }
  // (p - o) / d exactly.
  Time time(int64_t p) const {
    const int e0 = std::min(o.e, 0);
    const i128 num = (i128(p) << (-e0)) - (i128(o.m) << (o.e - e0));
    return Time{0, d.m < 0 ? -num : num, d.m < 0 ? -d.m : d.m, e0 - d.e};
  }
};

struct ExactRay {
  ExactAxis ax[3];
};

ExactRay exact_of(const SsvRay& r) {
  const float o[3] = {r.ox, r.oy, r.oz}, d[3] = {r.dx, r.dy, r.dz}, inv[3] = {r.ix, r.iy, r.iz};
  ExactRay e;
  for (int a = 0; a < 3; ++a) {
    e.ax[a].o = dyadic_of(o[a]);
    e.ax[a].d = dyadic_of(d[a]);
    if (d[a] == 0) e.ax[a].motion = Motion::kStill;
    else if (std::isinf(inv[a])) e.ax[a].motion = d[a] > 0 ? Motion::kCreepUp : Motion::kCreepDown;
    else e.ax[a].motion = d[a] > 0 ? Motion::kUp : Motion::kDown;
  }
  return e;
}

// The parameters s >= 0 at which the ray is in slab [v, v+1) of an axis, as [lo, hi): the
// point at s belongs to the cell the ray occupies just after s (cells are [v, v+1) along a
// rising axis, (v, v+1] along a falling one, [v, v+1) on a still one).
struct Slab {
  bool empty = false;
  Time lo = kMinusInf, hi = kPlusInf;
};

Slab slab(const ExactAxis& a, int64_t v) {
  Slab s;
  switch (a.motion) {
    case Motion::kStill:
    case Motion::kCreepUp: s.empty = !(a.side(v) <= 0 && a.side(v + 1) > 0); break;
    case Motion::kCreepDown: s.empty = !(a.side(v) < 0 && a.side(v + 1) >= 0); break;
    case Motion::kUp: s.lo = a.time(v), s.hi = a.time(v + 1); break;
    case Motion::kDown: s.lo = a.time(v + 1), s.hi = a.time(v); break;
  }
  return s;
}

// The voxel set, with each axis's distinct coordinates, so a ray computes each slab once.
struct VoxelSet {
  int levels = 0;
  std::vector<uint64_t> codes;
  std::unordered_set<uint64_t> set;
  std::vector<int64_t> coords[3];      // distinct coordinates per axis
  std::vector<std::array<int, 3>> idx;  // per voxel: index into coords[a]
  explicit VoxelSet(std::vector<uint64_t> c, int l) : levels(l), codes(std::move(c)) {
    std::sort(codes.begin(), codes.end());
    codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
    set.insert(codes.begin(), codes.end());
    for (uint64_t code : codes) {
      const Coord3 p = morton_decode(code);
      coords[0].push_back(p.x), coords[1].push_back(p.y), coords[2].push_back(p.z);
    }
    for (auto& v : coords) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    }
    for (uint64_t code : codes) {
      const Coord3 p = morton_decode(code);
      const int64_t q[3] = {p.x, p.y, p.z};
      std::array<int, 3> k;
      for (int a = 0; a < 3; ++a) k[a] = int(std::lower_bound(coords[a].begin(), coords[a].end(), q[a]) - coords[a].begin());
      idx.push_back(k);
    }
  }
};

struct ExactHit {
  bool hit = false;
  uint32_t x = 0, y = 0, z = 0;
  Time t;
  unsigned axis = 3;
  bool unique = true;  // no second voxel entered at the same time (the reference's own check)
};

struct RaySlabs {
  std::vector<Slab> s[3];
};

RaySlabs slabs_of(const ExactRay& r, const VoxelSet& g) {
  RaySlabs out;
  for (int a = 0; a < 3; ++a)
    for (int64_t v : g.coords[a]) out.s[a].push_back(slab(r.ax[a], v));
  return out;
}

// The voxel interval [max(0, lo), min(hi)); false when empty.
bool interval(const RaySlabs& rs, const std::array<int, 3>& k, Time& lo, Time& hi) {
  lo = kZero, hi = kPlusInf;
  for (int a = 0; a < 3; ++a) {
    const Slab& s = rs.s[a][k[a]];
    if (s.empty) return false;
    if (compare(s.lo, lo) > 0) lo = s.lo;
    if (compare(s.hi, hi) < 0) hi = s.hi;
  }
  return compare(lo, hi) < 0;
}

// The exact first hit, with the entry axis by the documented rule: 3 when the origin lies
// in the voxel; at the grid entry the lowest of the axes entering the grid cube then;
// elsewhere the highest axis whose plane the ray crosses as it enters the voxel.
ExactHit exact_first_hit(const ExactRay& r, const VoxelSet& g) {
  const RaySlabs rs = slabs_of(r, g);
  ExactHit h;
  size_t best = 0;
  for (size_t i = 0; i < g.codes.size(); ++i) {
    Time lo, hi;
    if (!interval(rs, g.idx[i], lo, hi)) continue;
    const int c = h.hit ? compare(lo, h.t) : -1;
    if (c == 0) h.unique = false;
    if (c < 0) h.hit = true, h.t = lo, best = i, h.unique = true;
  }
  if (!h.hit) return h;
  const Coord3 p = morton_decode(g.codes[best]);
  h.x = p.x, h.y = p.y, h.z = p.z;
  if (compare(h.t, kZero) == 0) return h;
  const int64_t n = int64_t(1) << g.levels;
  Time tin = kZero;
  int entry = 3;
  for (int a = 0; a < 3; ++a) {
    const ExactAxis& ax = r.ax[a];
    Time t = kZero;
    if (ax.motion == Motion::kUp && ax.side(0) > 0) t = ax.time(0);
    else if (ax.motion == Motion::kDown && ax.side(n) < 0) t = ax.time(n);
    if (compare(t, tin) > 0) tin = t, entry = a;
  }
  if (entry < 3 && compare(h.t, tin) == 0) {
    h.axis = unsigned(entry);
    return h;
  }
  const std::array<int, 3>& k = g.idx[best];
  for (int a = 0; a < 3; ++a)
    if ((r.ax[a].motion == Motion::kUp || r.ax[a].motion == Motion::kDown) && compare(rs.s[a][k[a]].lo, h.t) == 0)
      h.axis = unsigned(a);
  return h;
}

SsvRay ray_of(const float o[3], const float d[3]) {
  SsvRay r;
  r.ox = o[0], r.oy = o[1], r.oz = o[2], r.dx = d[0], r.dy = d[1], r.dz = d[2];
  r.ix = 1.0f / d[0], r.iy = 1.0f / d[1], r.iz = 1.0f / d[2];
  r.tmax = kInf;
  return r;
}

// ---- the bound for general rays ----
// The traversal mirrors negative axes (o' = n - o, one rounding), enters the cube at
// tin = (0 - o') * inv (2 roundings) and re-origins there (o' + tin * d, 2 roundings, then a
// clamp to 0), then crosses plane p at local time (p - o') * inv (3 roundings). So the
// re-origined ray is the exact ray shifted by delta_a on each axis, and the float crossing
// time of a plane at exact time tau is within eps_a(tau) = 3.1 u |tau - tin| + |delta_a / d_a|
// (+ a 1.01 safety) of tau. A voxel interval [max lo, min hi) therefore moves by at most the
// eps of the axes involved: "may visit" if max(lo - eps) < min(hi + eps), "must visit" if
// max(lo + eps) < min(hi - eps).
struct Bound {
  long double tin = 0, delta_over_d[3] = {0, 0, 0};
  long double eps(int a, long double tau) const {
    return 1.01L * (3.1L * kU * std::fabs(tau - tin) + delta_over_d[a]) + 1e-15L * std::fabs(tau);
  }
};

Bound bound_of(const SsvRay& r, int levels) {
  const long double n = std::ldexp(1.0L, levels);
  const long double o[3] = {r.ox, r.oy, r.oz}, d[3] = {r.dx, r.dy, r.dz};
  Bound b;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0 && o[a] < 0) b.tin = std::max(b.tin, -o[a] / d[a]);
    if (d[a] < 0 && o[a] > n) b.tin = std::max(b.tin, (o[a] - n) / -d[a]);
  }
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;  // still axes are not moved: o' = o + tin * 0 = o exactly
    const long double om = d[a] < 0 ? n - o[a] : o[a];
    const long double delta = kU * (std::fabs(n) + std::fabs(o[a]))  // mirror
                              + 2 * kU * std::fabs(om)                // entry-axis tin
                              + 3 * kU * b.tin * std::fabs(d[a])      // tin * d, clamp
                              + kU * n;                               // o' + tin * d
    b.delta_over_d[a] = delta / std::fabs(d[a]);
  }
  return b;
}

// Checks a float hit against the exact ray under the bound; "" when consistent.
std::string check_general(const SsvRay& ray, const SsvHit& got, const VoxelSet& g) {
  const ExactRay er = exact_of(ray);
  const RaySlabs rs = slabs_of(er, g);
  const Bound b = bound_of(ray, g.levels);
  const long double inf = std::numeric_limits<long double>::infinity();
  struct Loose {
    bool empty, still;
    long double lo_minus, lo_plus, hi_minus, hi_plus;
  };
  std::vector<Loose> ls[3];
  for (int a = 0; a < 3; ++a)
    for (const Slab& s : rs.s[a]) {
      // A still or creeping axis is decided exactly by the float too (o' = o there).
      if (s.empty || s.lo.inf || s.hi.inf) {
        ls[a].push_back({s.empty, true, 0, 0, 0, 0});
        continue;
      }
      const long double lo = to_ld(s.lo), hi = to_ld(s.hi);
      ls[a].push_back({false, false, lo - b.eps(a, lo), lo + b.eps(a, lo), hi - b.eps(a, hi), hi + b.eps(a, hi)});
    }
  auto loose = [&](const std::array<int, 3>& k, long double& amin, long double& amax, long double& bmin,
                   long double& bmax) {
    amin = amax = 0, bmin = bmax = inf;
    for (int a = 0; a < 3; ++a) {
      const Loose& s = ls[a][k[a]];
      if (s.empty) return false;
      if (s.still) continue;
      amin = std::max(amin, s.lo_minus), amax = std::max(amax, s.lo_plus);
      bmin = std::min(bmin, s.hi_minus), bmax = std::min(bmax, s.hi_plus);
    }
    return true;
  };
  long double must = inf;  // earliest entry bound of a voxel the float walk cannot miss
  for (size_t i = 0; i < g.codes.size(); ++i) {
    long double amin, amax, bmin, bmax;
    if (loose(g.idx[i], amin, amax, bmin, bmax) && amax < bmin) must = std::min(must, amax);
  }
  const long double tslack = 2 * kU * std::fabs((long double)got.t) + 1e-30L;
  if (!got.hit) return must < inf ? "missed a voxel the exact ray crosses robustly" : "";
  const uint64_t code = morton_encode(got.x, got.y, got.z);
  if (!g.set.count(code)) return "hit an empty voxel";
  const auto k = g.idx[size_t(std::lower_bound(g.codes.begin(), g.codes.end(), code) - g.codes.begin())];
  long double amin, amax, bmin, bmax;
  if (!loose(k, amin, amax, bmin, bmax) || !(amin < bmax)) return "hit a voxel the exact ray misses by more than the bound";
  if (got.t < amin - tslack || got.t > amax + tslack) return "t outside the voxel's entry bound";
  if (got.t > must + tslack) return "passed a voxel the exact ray crosses robustly";
  return "";
}

// ---- structures and rays ----

// Every traversable registered structure, with both leaf sizes where it has the option.
std::vector<Structure> all_structures(const VoxelSet& g) {
  StructureRequest req;
  req.formats = test::traversable_formats();
  return test::encode_both_leaves(test::reduce_codes(g.codes, g.levels, req), req);
}

// Sparse grids for deep levels: random clusters, plus voxels around the points of the
// quarter lattice (where the far exact rays are aimed).
std::vector<uint64_t> sparse_grid(int levels, uint64_t seed) {
  test::SplitMix rng{seed};
  const uint32_t n = 1u << levels, q = std::max(1u, n / 4);
  std::vector<uint64_t> codes;
  for (int c = 0; c < 10; ++c) {
    const uint32_t m = std::min(8u, n);
    const uint32_t x = rng.below(n - m + 1), y = rng.below(n - m + 1), z = rng.below(n - m + 1);
    for (int i = 0; i < 30; ++i) codes.push_back(morton_encode(x + rng.below(m), y + rng.below(m), z + rng.below(m)));
  }
  for (uint32_t px = 0; px <= n; px += q)
    for (uint32_t py = 0; py <= n; py += q)
      for (uint32_t pz = 0; pz <= n; pz += q)
        for (unsigned c = 0; c < 8; ++c) {
          const int64_t x = int64_t(px) - (c & 1), y = int64_t(py) - (c >> 1 & 1), z = int64_t(pz) - (c >> 2 & 1);
          if (x < 0 || y < 0 || z < 0 || x >= n || y >= n || z >= n || rng.below(3) == 0) continue;
          codes.push_back(morton_encode(uint32_t(x), uint32_t(y), uint32_t(z)));
        }
  return codes;
}

// A coordinate in [lo, hi] on the 2^-frac_bits grid; `exact`: it must be a float exactly
// (the exact rays), else it is rounded to one (the general rays).
float dyadic_float(test::SplitMix& rng, double lo, double hi, int frac_bits, bool exact = true) {
  const double x = std::ldexp(std::floor(std::ldexp(lo + rng.unit() * (hi - lo), frac_bits)), -frac_bits);
  if (exact) EXPECT_EQ(double(float(x)), x) << "exact-ray origin not representable";
  return float(x);
}

// Exact rays: every float operation of the traversal on them is exact. With |o| <= 9n and
// origins on a 2^-f grid, f = 20 - L, p - o, n - o and the re-origined entry point (whose
// fraction bits grow by at most 2 through a direction ratio in [1/4, 4]) fit 24 bits.
std::vector<SsvRay> exact_rays(const VoxelSet& g, uint64_t seed, int count) {
  test::SplitMix rng{seed};
  const int L = g.levels;
  const double n = std::ldexp(1.0, L);
  const int f = std::min(8, 20 - L);
  const float moving[] = {0.5f, 1.0f, 2.0f, -0.5f, -1.0f, -2.0f};
  const float still[] = {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                         1e-40f, -1e-40f};
  std::vector<SsvRay> rays;
  for (int i = 0; i < count; ++i) {
    float o[3], d[3];
    const int kind = i % 5;
    bool tiny_used = false;
    for (int a = 0; a < 3; ++a) {
      const unsigned r = rng.below(10);
      if (r < 6) d[a] = moving[r];
      else if (r < 9 || tiny_used) d[a] = still[rng.below(6)];
      else d[a] = rng.below(2) ? 1e-30f : -1e-30f, tiny_used = true;
    }
    if (kind == 4) {
      // From 2^20 to 2^21 (1e6 to 2e6) scene sizes away, aimed at a quarter-lattice point:
      // |o| < 2^(L+22), so its ulp is at most n/4 and the origin, n - o, and the entry point
      // (a lattice point) are all exact floats.
      const double q = std::max(1.0, n / 4);
      for (int a = 0; a < 3; ++a)
        if (std::fabs(d[a]) != 0.5f && std::fabs(d[a]) != 1.0f) d[a] = rng.below(2) ? 1.0f : -1.0f;
      for (int a = 0; a < 3; ++a) {
        const double target = q * rng.below(5);
        o[a] = float(target - std::ldexp(1.0, L + 21) * d[a]);
        EXPECT_EQ(double(o[a]), target - std::ldexp(1.0, L + 21) * d[a]);
      }
      if (rng.below(2)) {  // one still axis in a voxel plane or inside: grazing from afar
        const int a = int(rng.below(3));
        d[a] = still[rng.below(6)];
        o[a] = dyadic_float(rng, 0, n, std::max(0, f));
      }
    } else if (kind <= 2) {
      // Aimed at a corner, edge, face or centre of a set voxel, from s0 steps back.
      const Coord3 c = morton_decode(g.codes[rng.below(uint32_t(g.codes.size()))]);
      const double base[3] = {double(c.x), double(c.y), double(c.z)};
      const double s0 = 2.0 * (1 + rng.below(uint32_t(n)));
      bool any_moving = false;
      for (int a = 0; a < 3; ++a) {
        const double off = f >= 1 ? 0.5 * rng.below(3) : double(rng.below(2));
        const bool is_moving = std::fabs(d[a]) >= 0.5f;
        any_moving |= is_moving;
        o[a] = float(base[a] + off - (is_moving ? s0 * d[a] : 0.0));
      }
      if (!any_moving) d[0] = 1.0f, o[0] = float(base[0] - s0);
    } else {
      for (int a = 0; a < 3; ++a) o[a] = dyadic_float(rng, -n, 2 * n, std::max(0, f));
      if (kind == 3) o[rng.below(3)] = float(rng.below(uint32_t(n) + 1));  // on a voxel plane
    }
    rays.push_back(ray_of(o, d));
  }
  return rays;
}

// General rays: random float directions, and rays aimed exactly at voxel corners and
// edges (exact ties for the rational ray, near-ties once 1/d is rounded).
std::vector<SsvRay> general_rays(const VoxelSet& g, uint64_t seed, int count) {
  test::SplitMix rng{seed};
  const double n = std::ldexp(1.0, g.levels);
  std::vector<SsvRay> rays;
  for (int i = 0; i < count; ++i) {
    float o[3], d[3];
    const int kind = i % 4;
    if (kind == 0) {
      for (int a = 0; a < 3; ++a) o[a] = dyadic_float(rng, -n, 2 * n, 20, false), d[a] = float(rng.unit() * 2 - 1);
      if (rng.below(3) == 0) d[rng.below(3)] = rng.below(2) ? 0.0f : -0.0f;
    } else if (kind <= 2) {
      const Coord3 c = morton_decode(g.codes[rng.below(uint32_t(g.codes.size()))]);
      const double t[3] = {double(c.x + rng.below(2)), double(c.y + rng.below(2)), double(c.z + rng.below(2))};
      for (int a = 0; a < 3; ++a) {
        o[a] = float(std::floor(-n + rng.unit() * 3 * n));
        d[a] = float(t[a] - o[a]);
      }
      if (kind == 2) d[rng.below(3)] = 0.0f;  // in a voxel plane (o is an integer): grazing
    } else {  // far away, aimed at the cube
      const Coord3 c = morton_decode(g.codes[rng.below(uint32_t(g.codes.size()))]);
      const double t[3] = {c.x + 0.5, c.y + 0.5, c.z + 0.5};
      for (int a = 0; a < 3; ++a) o[a] = dyadic_float(rng, -1e6 * n, 1e6 * n, 0, false), d[a] = float(t[a] - o[a]);
    }
    rays.push_back(ray_of(o, d));
  }
  return rays;
}

std::string describe(const SsvRay& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "o=(%a,%a,%a) d=(%a,%a,%a)", r.ox, r.oy, r.oz, r.dx, r.dy, r.dz);
  return buf;
}

struct Tally {
  int exact_rays = 0, exact_hits = 0, near_rays = 0, near_agree = 0;
};

void check_level(const VoxelSet& g, int exact_count, int general_count, Tally& tally) {
  const auto structures = all_structures(g);
  ASSERT_EQ(structures.size(), test::both_leaves_count(test::traversable_formats()));
  for (const SsvRay& ray : exact_rays(g, 1000 + g.levels, exact_count)) {
    const ExactHit want = exact_first_hit(exact_of(ray), g);
    ASSERT_TRUE(want.unique) << describe(ray);
    ++tally.exact_rays;
    tally.exact_hits += want.hit;
    for (const Structure& s : structures) {
      const SsvHit got = trace_ray(s, ray);
      const std::string where = std::string(format_name(s.info().format)) + " leaf " +
                                std::to_string(leaf_side(s.info().leaf)) + " L" + std::to_string(g.levels) + " " + describe(ray);
      ASSERT_EQ(got.bound_reached, 0u) << where;
      ASSERT_EQ(got.hit, unsigned(want.hit)) << where;
      if (!want.hit) continue;
      ASSERT_EQ(got.x, want.x) << where;
      ASSERT_EQ(got.y, want.y) << where;
      ASSERT_EQ(got.z, want.z) << where;
      ASSERT_EQ(got.axis, want.axis) << where;
      const long double t = to_ld(want.t);
      // t is exact but for the final tin + t and the 1/1e-30 of a 1e-30 axis (3 roundings).
      ASSERT_LE(std::fabs((long double)got.t - t), 4 * kU * t) << where << " t=" << got.t << " exact " << double(t);
    }
  }
  const auto rays = general_rays(g, 2000 + g.levels, general_count);
  for (size_t i = 0; i < rays.size(); ++i) {
    const SsvRay& ray = rays[i];
    const ExactHit want = exact_first_hit(exact_of(ray), g);
    const SsvHit first = trace_ray(structures[0], ray);
    ASSERT_EQ(check_general(ray, first, g), "") << "L" << g.levels << " " << describe(ray);
    if (i % 4 != 3) {  // near origins (far ones are checked by the bound only)
      ++tally.near_rays;
      tally.near_agree += first.hit == unsigned(want.hit) &&
                          (!want.hit || (first.x == want.x && first.y == want.y && first.z == want.z));
    }
    for (const Structure& s : structures) {
      const SsvHit got = trace_ray(s, ray);
      const std::string where = std::string(format_name(s.info().format)) + " leaf " +
                                std::to_string(leaf_side(s.info().leaf)) + " L" + std::to_string(g.levels) + " " + describe(ray);
      ASSERT_EQ(got.bound_reached, 0u) << where;
      // Every format walks the same float ray: same voxel, t and axis as the first.
      ASSERT_EQ(got.hit, first.hit) << where;
      ASSERT_EQ(got.x, first.x) << where;
      ASSERT_EQ(got.y, first.y) << where;
      ASSERT_EQ(got.z, first.z) << where;
      ASSERT_EQ(got.t, first.t) << where;
      ASSERT_EQ(got.axis, first.axis) << where;
    }
  }
}

TEST(TraverseExact, EveryFormatEveryLevelMatchesExactReference) {
  Tally tally;
  for (int levels = 2; levels <= 20; ++levels) {
    SCOPED_TRACE("levels " + std::to_string(levels));
    if (levels <= 6) {
      for (test::GridKind k : {test::GridKind::kRandomSparse, test::GridKind::kSphereShell, test::GridKind::kRepeatedMirrored,
                               test::GridKind::kRandomDense})
        check_level(VoxelSet(test::make_grid(k, levels, 31 + levels), levels), 150, 100, tally);
    } else {
      check_level(VoxelSet(sparse_grid(levels, 77 + levels), levels), 150, 100, tally);
    }
  }
  // Not vacuous: the exact rays hit often, and most near general rays agree exactly.
  EXPECT_GT(tally.exact_hits, tally.exact_rays / 4);
  EXPECT_GT(tally.near_agree, tally.near_rays * 9 / 10);
  RecordProperty("exact_rays", tally.exact_rays);
  RecordProperty("exact_hits", tally.exact_hits);
  RecordProperty("near_general_rays", tally.near_rays);
  RecordProperty("near_general_agree", tally.near_agree);
  std::printf("exact rays %d (hits %d); near general rays %d, same voxel as exact %d\n", tally.exact_rays,
              tally.exact_hits, tally.near_rays, tally.near_agree);
}

// The tie rules of raytrace/README.md, each on a ray built to hit the tie exactly.
VoxelSet small_set(std::initializer_list<std::array<uint32_t, 3>> v) {
  std::vector<uint64_t> codes;
  for (auto p : v) codes.push_back(morton_encode(p[0], p[1], p[2]));
  return VoxelSet(codes, 3);
}

SsvHit trace_all_same(const VoxelSet& g, const SsvRay& ray) {
  const auto structures = all_structures(g);
  const SsvHit first = trace_ray(structures[0], ray);
  for (const Structure& s : structures) {
    const SsvHit h = trace_ray(s, ray);
    EXPECT_EQ(h.hit, first.hit);
    EXPECT_EQ(morton_encode(h.x, h.y, h.z), morton_encode(first.x, first.y, first.z));
    EXPECT_EQ(h.axis, first.axis);
  }
  const ExactHit e = exact_first_hit(exact_of(ray), g);
  EXPECT_EQ(first.hit, unsigned(e.hit));
  if (e.hit) {
    EXPECT_EQ(morton_encode(first.x, first.y, first.z), morton_encode(e.x, e.y, e.z));
    EXPECT_EQ(first.axis, e.axis);
  }
  return first;
}

TEST(TraverseExact, EdgeAndCornerCrossingsSkipTheSideVoxels) {
  // Through the edge x = y = 2 diagonally: the side voxels (2,1) and (1,2) are not touched.
  const float o[3] = {1.5f, 1.5f, 0.5f}, d[3] = {1, 1, 0}, dn[3] = {-1, -1, 0}, on[3] = {2.5f, 2.5f, 0.5f};
  SsvHit h = trace_all_same(small_set({{2, 1, 0}, {1, 2, 0}, {3, 3, 0}}), ray_of(o, d));
  EXPECT_EQ(h.hit, 1u);
  EXPECT_EQ(h.x, 3u);
  EXPECT_EQ(h.axis, 1u);  // the highest tied axis
  h = trace_all_same(small_set({{2, 1, 0}, {1, 2, 0}, {0, 0, 0}}), ray_of(on, dn));
  EXPECT_EQ(h.hit, 1u);
  EXPECT_EQ(h.x, 0u);
  // Through a corner: the six voxels sharing only a face or edge with the path stay untouched.
  const float oc[3] = {0.5f, 0.5f, 0.5f}, dc[3] = {1, 1, 1};
  h = trace_all_same(small_set({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}}), ray_of(oc, dc));
  EXPECT_EQ(h.hit, 1u);
  EXPECT_EQ(morton_encode(h.x, h.y, h.z), morton_encode(1, 1, 1));
  EXPECT_EQ(h.axis, 2u);
}

TEST(TraverseExact, GridEntryTieReportsLowestEnteringAxis) {
  // Enters the cube through its edge x = y = 0: both axes enter together, axis 0 is reported.
  const float o[3] = {-1, -1, 0.5f}, d[3] = {1, 1, 0};
  const SsvHit h = trace_all_same(small_set({{0, 0, 0}}), ray_of(o, d));
  EXPECT_EQ(h.hit, 1u);
  EXPECT_EQ(h.axis, 0u);
  EXPECT_EQ(h.t, 1.0f);
}

TEST(TraverseExact, RayInAPlaneBelongsToTheCellAboveUnlessCreepingDown) {
  // y = 2 exactly, moving along x: in cells y = 2 for d_y = 0 and -0 (and a positive
  // denormal); a negative denormal puts it in y = 1, the side it would move to.
  const VoxelSet g = small_set({{4, 1, 0}, {6, 2, 0}});
  const float dn = std::numeric_limits<float>::denorm_min();
  for (float dy : {0.0f, -0.0f, dn, -dn}) {
    const float o[3] = {0.5f, 2, 0.5f}, d[3] = {1, dy, 0};
    const SsvHit h = trace_all_same(g, ray_of(o, d));
    EXPECT_EQ(h.hit, 1u);
    EXPECT_EQ(h.x, dy < 0 ? 4u : 6u) << dy;
  }
}

TEST(TraverseExact, DenormalDirectionNeverMoves) {
  // d = (denormal, 0, 0) from inside an empty voxel: 1/d overflows, so the traversal stays
  // put and misses; the true rational ray would reach voxel 5 only at s ~ 2^149, past any
  // float t. The reference encodes the traversal's rule (a creeping axis never crosses).
  const float dn = std::numeric_limits<float>::denorm_min();
  const float o[3] = {0.5f, 0.5f, 0.5f}, d[3] = {dn, 0, 0};
  const SsvHit h = trace_all_same(small_set({{5, 0, 0}}), ray_of(o, d));
  EXPECT_EQ(h.hit, 0u);
}

TEST(TraverseExact, GeneralCheckRejectsWrongHits) {
  // The bound-based check is not vacuous: a skipped voxel or a far-off voxel is reported.
  const VoxelSet g = small_set({{3, 3, 3}, {6, 3, 3}});
  const float o[3] = {0.25f, 3.5f, 3.5f}, d[3] = {0.7f, 1e-3f, -2e-3f};
  const SsvRay ray = ray_of(o, d);
  SsvHit h = trace_ray(all_structures(g)[0], ray);
  ASSERT_EQ(h.hit, 1u);
  EXPECT_EQ(check_general(ray, h, g), "");
  SsvHit skipped = h;
  skipped.x = 6, skipped.t = (6 - 0.25f) / 0.7f;
  EXPECT_NE(check_general(ray, skipped, g), "");
  SsvHit missed = h;
  missed.hit = 0;
  EXPECT_NE(check_general(ray, missed, g), "");
  SsvHit empty = h;
  empty.x = 4;
  EXPECT_NE(check_general(ray, empty, g), "");
}

}  // namespace
}  // namespace ssv
