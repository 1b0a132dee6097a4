// The shared traversal (raytrace/shaders/traverse.h, compiled as C++) against a flat
// cell-by-cell DDA over the explicit voxel set, written independently here with the same
// ray arithmetic: every hit must be the same voxel at the same t through the same face,
// for every format, including degenerate directions, grazing rays and far origins.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/traversal.h"
#include "structures/format_traits.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"
#include "tests/test_formats.h"

namespace ssv {
namespace {

using test::GridKind;

float tplane(float p, float o, float inv) { return (p - o) * inv; }

// Flat reference: mirror into the positive octant, enter the cube, re-origin there, then
// step one cell at a time, crossing all planes with the earliest t together.
SsvHit reference(const std::unordered_set<uint64_t>& vox, int levels, const SsvRay& ray) {
  SsvHit h{};
  h.axis = 3;
  const int n = 1 << levels;
  const float fn = float(n);
  float o[3] = {ray.ox, ray.oy, ray.oz}, d[3] = {ray.dx, ray.dy, ray.dz}, inv[3] = {ray.ix, ray.iy, ray.iz};
  unsigned mirror = 0;
  const float inf = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] < 0) {
      mirror |= 1u << a;
      o[a] = fn - o[a];
      d[a] = -d[a];
      inv[a] = -inv[a];
    } else if (d[a] == 0) {
      d[a] = 0;
      inv[a] = inf;
    }
  }
  float tin = 0;
  int entry = 3;
  for (int a = 0; a < 3; ++a) {
    if (o[a] >= fn) return h;
    if (o[a] < 0 && tplane(0, o[a], inv[a]) > tin) {
      tin = tplane(0, o[a], inv[a]);
      entry = a;
    }
  }
  if (!(tin <= ray.tmax)) return h;
  int c[3];
  for (int a = 0; a < 3; ++a) {
    if (a == entry) {
      o[a] = 0;
      c[a] = 0;
      continue;
    }
    o[a] = o[a] + tin * d[a];
    if (!(o[a] < fn)) return h;
    if (o[a] < 0) o[a] = 0;
    c[a] = int(std::floor(o[a]));
  }
  float t = 0;
  int axis = entry;
  for (int step = 0; step < 3 * n + 3; ++step) {
    uint32_t x = uint32_t(c[0]), y = uint32_t(c[1]), z = uint32_t(c[2]);
    if (mirror & 1) x = uint32_t(n - 1) - x;
    if (mirror & 2) y = uint32_t(n - 1) - y;
    if (mirror & 4) z = uint32_t(n - 1) - z;
    if (vox.count(morton_encode(x, y, z))) {
      h.hit = 1, h.x = x, h.y = y, h.z = z, h.t = tin + t, h.axis = uint32_t(axis);
      return h;
    }
    float tn = inf;
    for (int a = 0; a < 3; ++a) tn = std::min(tn, tplane(float(c[a] + 1), o[a], inv[a]));
    if (!(tn <= ray.tmax - tin) || std::isinf(tn)) return h;
    for (int a = 0; a < 3; ++a)
      if (tplane(float(c[a] + 1), o[a], inv[a]) == tn) {
        ++c[a];
        axis = a;
        if (c[a] >= n) return h;
      }
    t = tn;
  }
  ADD_FAILURE() << "reference DDA did not terminate";
  return h;
}

SsvRay ray_of(float ox, float oy, float oz, float dx, float dy, float dz) {
  SsvRay r;
  r.ox = ox, r.oy = oy, r.oz = oz, r.dx = dx, r.dy = dy, r.dz = dz;
  r.ix = 1.0f / dx, r.iy = 1.0f / dy, r.iz = 1.0f / dz;
  r.tmax = std::numeric_limits<float>::infinity();
  return r;
}

// Rays that stress the arithmetic: random, axis-parallel, zero/-0/denormal/1e-30
// components, grazing faces, edges and corners, origins on boundaries, inside voxels,
// inside the volume, and very far away.
std::vector<SsvRay> stress_rays(int levels, const std::vector<uint64_t>& codes, uint64_t seed, int count) {
  test::SplitMix rng{seed};
  const float n = float(1 << levels);
  const float specials[] = {0.0f, -0.0f, 1e-30f, -1e-30f, std::numeric_limits<float>::denorm_min(), -1e-40f, 1.0f, -1.0f};
  std::vector<SsvRay> rays;
  for (int i = 0; i < count; ++i) {
    float o[3], d[3];
    const int kind = i % 8;
    for (int a = 0; a < 3; ++a) {
      d[a] = float(rng.unit() * 2 - 1);
      o[a] = float(rng.unit() * 3 * n - n);
    }
    if (kind == 1 || kind == 2) {
      // Aim at a voxel corner, edge or face of an occupied voxel, origin on integer planes.
      const Coord3 c = morton_decode(codes[rng.below(uint32_t(codes.size()))]);
      const float target[3] = {float(c.x + rng.below(2)), float(c.y + rng.below(2)), float(c.z) + (kind == 1 ? 0.5f : 0.0f)};
      for (int a = 0; a < 3; ++a) {
        o[a] = std::floor(o[a]);
        d[a] = target[a] - o[a];
      }
    }
    if (kind == 3)
      for (int a = 0; a < 3; ++a)
        if (rng.below(2)) d[a] = specials[rng.below(8)];
    if (kind == 4) {  // axis-parallel along integer lines
      const int ax = int(rng.below(3));
      for (int a = 0; a < 3; ++a) {
        o[a] = std::floor(float(rng.unit() * n));
        d[a] = a == ax ? (rng.below(2) ? 1.0f : -1.0f) : specials[rng.below(2)];
      }
      o[ax] = rng.below(2) ? -3.0f : n + 3.0f;
      d[ax] = o[ax] < 0 ? 1.0f : -1.0f;
    }
    if (kind == 5)  // inside the volume, often inside a voxel
      for (int a = 0; a < 3; ++a) o[a] = float(rng.unit() * n);
    if (kind == 6) {  // far away, aimed at the cube
      for (int a = 0; a < 3; ++a) o[a] = float((rng.unit() - 0.5) * 2e6 * n);
      for (int a = 0; a < 3; ++a) d[a] = float(n * rng.unit()) - o[a];
    }
    if (kind == 7)  // grazing: on a voxel face plane, moving within it
      for (int a = 0; a < 3; ++a) {
        o[a] = std::floor(o[a]);
        if (a == 2) d[a] = 0.0f;
      }
    rays.push_back(ray_of(o[0], o[1], o[2], d[0], d[1], d[2]));
  }
  return rays;
}

std::vector<Structure> traced_structures(const std::vector<uint64_t>& codes, int levels, std::vector<Format> formats) {
  StructureRequest req;
  req.formats = std::move(formats);
  return test::encode_both_leaves(test::reduce_codes(codes, levels, req), req);
}

void check_against_reference(const std::vector<uint64_t>& codes, int levels, int rays_count, uint64_t seed) {
  std::unordered_set<uint64_t> vox(codes.begin(), codes.end());
  const auto structures = traced_structures(codes, levels, test::traversable_formats());
  const auto rays = stress_rays(levels, codes, seed, rays_count);
  int hits = 0;
  for (const SsvRay& ray : rays) {
    const SsvHit want = reference(vox, levels, ray);
    hits += int(want.hit);
    for (const Structure& s : structures) {
      const SsvHit got = trace_ray(s, ray);
      ASSERT_EQ(got.bound_reached, 0u);
      ASSERT_EQ(got.hit, want.hit) << format_name(s.info().format) << " leaf " << leaf_side(s.info().leaf) << " ray o=(" << ray.ox << "," << ray.oy << ","
                                   << ray.oz << ") d=(" << ray.dx << "," << ray.dy << "," << ray.dz << ")";
      if (!want.hit) continue;
      ASSERT_EQ(got.x, want.x) << format_name(s.info().format);
      ASSERT_EQ(got.y, want.y);
      ASSERT_EQ(got.z, want.z);
      ASSERT_EQ(got.t, want.t);
      ASSERT_EQ(got.axis, want.axis);
      ASSERT_FALSE(std::isnan(got.t));
    }
  }
  EXPECT_GT(hits, rays_count / 20) << "too few hits to be a meaningful test";
}

TEST(Traverse, MatchesFlatDdaOnSmallGrids) {
  for (GridKind k : {GridKind::kRandomSparse, GridKind::kSphereShell, GridKind::kRepeatedMirrored, GridKind::kRandomDense})
    for (int levels : {2, 3, 5, 7}) check_against_reference(test::make_grid(k, levels, 17 + levels), levels, 1500, levels);
}

TEST(Traverse, MatchesFlatDdaAtDeepLevels) {
  // A few voxel clusters in a huge grid: exercises long empty jumps and big coordinates.
  for (int levels : {12, 17, 20}) {
    test::SplitMix rng{uint64_t(levels)};
    std::vector<uint64_t> codes;
    const uint32_t n = 1u << levels;
    for (int c = 0; c < 12; ++c) {
      const uint32_t x = rng.below(n - 8), y = rng.below(n - 8), z = rng.below(n - 8);
      for (int i = 0; i < 40; ++i) codes.push_back(morton_encode(x + rng.below(8), y + rng.below(8), z + rng.below(8)));
    }
    // Aim most rays at the clusters, so the hits are not all misses.
    std::unordered_set<uint64_t> vox(codes.begin(), codes.end());
    const auto structures = traced_structures(codes, levels, {Format::kSvdag, Format::kSsvdag});
    int hits = 0;
    const int count = levels >= 20 ? 40 : 200;
    for (int i = 0; i < count; ++i) {
      const Coord3 c = morton_decode(codes[rng.below(uint32_t(codes.size()))]);
      const float o[3] = {float(rng.unit() * n), float(rng.unit() * n), i % 3 ? -float(n) * 3 : float(rng.unit() * n)};
      const SsvRay ray = ray_of(o[0], o[1], o[2], float(c.x) + 0.5f - o[0], float(c.y) + 0.5f - o[1], float(c.z) + 0.5f - o[2]);
      const SsvHit want = reference(vox, levels, ray);
      hits += int(want.hit);
      for (const Structure& s : structures) {
        const SsvHit got = trace_ray(s, ray);
        ASSERT_EQ(got.bound_reached, 0u);
        ASSERT_EQ(got.hit, want.hit) << "L" << levels;
        ASSERT_EQ(got.x, want.x);
        ASSERT_EQ(got.y, want.y);
        ASSERT_EQ(got.z, want.z);
        ASSERT_EQ(got.t, want.t);
      }
    }
    EXPECT_GT(hits, count * 2 / 3) << "L" << levels;
  }
}

// Rays for walks handed from one to the next: 600 stress rays (any previous stack, mirror
// changes, misses, inside starts), then a coherent 32x32 fan from one eye, where
// neighbouring walks share most of their path.
std::vector<SsvRay> chained_rays(int levels, const std::vector<uint64_t>& codes, uint64_t seed) {
  std::vector<SsvRay> rays = stress_rays(levels, codes, seed, 600);
  const float n = float(1 << levels);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      rays.push_back(ray_of(-0.3f * n, 0.37f * n, 1.6f * n, 1.0f + 0.8f * (x / 32.0f), 0.4f * (y / 32.0f - 0.5f), -1.0f));
  return rays;
}

// The C++ tracer hands each walk the stack the previous ray's walk left (SsvWalk): every
// field of every hit, iterations included, must be the cold walk's, for random rays (any
// previous stack, mirror changes, misses, inside starts), late starts, and a coherent fan
// of rays from one eye, where most of the path is shared.
TEST(Traverse, HandedOverStackGivesTheColdWalk) {
  for (GridKind k : {GridKind::kSphereShell, GridKind::kRepeatedMirrored, GridKind::kRandomSparse})
    for (int levels : {3, 6, 8}) {
      const auto codes = test::make_grid(k, levels, 5 + levels);
      const std::vector<SsvRay> rays = chained_rays(levels, codes, 31 + levels);
      std::unordered_set<uint64_t> vox(codes.begin(), codes.end());
      std::vector<float> starts;
      for (size_t i = 0; i < rays.size(); ++i) {
        const SsvHit r = reference(vox, levels, rays[i]);
        starts.push_back(i % 2 && r.hit ? r.t * 0.75f : 0.0f);
      }
      int deep = 0;
      for (const Structure& s : traced_structures(codes, levels, test::traversable_formats())) {
        for (bool late : {false, true}) {
          const std::span<const float> ts = late ? std::span<const float>(starts) : std::span<const float>();
          const auto warm = trace_rays(s, rays, 1, ts);
          for (size_t i = 0; i < rays.size(); ++i) {
            const auto cold = trace_rays(s, std::span<const SsvRay>(&rays[i], 1), 1, late ? ts.subspan(i, 1) : ts);
            const SsvHit& a = warm[i];
            const SsvHit& b = cold[0];
            ASSERT_EQ(a.hit, b.hit) << format_name(s.info().format) << " L" << levels << " ray " << i;
            ASSERT_EQ(a.iterations, b.iterations) << format_name(s.info().format) << " L" << levels << " ray " << i;
            ASSERT_EQ(a.bound_reached, b.bound_reached);
            if (!b.hit) continue;
            ASSERT_EQ(a.x, b.x);
            ASSERT_EQ(a.y, b.y);
            ASSERT_EQ(a.z, b.z);
            ASSERT_EQ(a.t, b.t);
            ASSERT_EQ(a.axis, b.axis);
            deep += int(b.iterations > 2);
          }
        }
      }
      EXPECT_GT(deep, 100) << "L" << levels << ": too few walks of more than two steps";
    }
}

// F's interface with its bricks only gathered (no grid-at-a-time reads), counting the
// present 2^3 grids it reads.
template <class F>
struct Gathered {
  static inline uint64_t grids = 0;
  static ssv_uint root(ssv_buf_t b) { return F::root(b); }
  static ssv_uint root_tag(ssv_buf_t b) { return F::root_tag(b); }
  static ssv_uint child_mask(ssv_buf_t b, ssv_uint l, ssv_uint n) { return F::child_mask(b, l, n); }
  static ssv_uint has_child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s) { return F::has_child(b, l, n, s); }
  static ssv_uint child(ssv_buf_t b, ssv_uint l, ssv_uint n, ssv_uint s, ssv_uint& t) { return F::child(b, l, n, s, t); }
  static void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) {
    F::leaf(b, n, lo, hi);
    grids += uint64_t(std::popcount(F::leaf_blocks(b, n)));
  }
};
// F itself, counting its whole-brick and its grid reads.
template <class F>
struct ByGrid : F {
  static inline uint64_t bricks = 0, grids = 0;
  static void leaf(ssv_buf_t b, ssv_uint n, ssv_uint& lo, ssv_uint& hi) {
    ++bricks;
    F::leaf(b, n, lo, hi);
  }
  static ssv_uint leaf_block(ssv_buf_t b, ssv_uint n, ssv_uint k) {
    ++grids;
    return F::leaf_block(b, n, k);
  }
};

// Both walks over `rays` in one chain each (the hand-over carries a brick partly read),
// from the grid entry and from `starts`: every field of every hit the same.
template <class F>
void expect_grid_reads_give_the_gather(const Structure& s, const std::vector<SsvRay>& rays, const std::vector<float>& starts) {
  static_assert(rt::Traversal<ByGrid<F>>::kLeafBlocks && !rt::Traversal<Gathered<F>>::kLeafBlocks);
  const ssv_buf_t b{s.words().data()};
  const uint32_t levels = uint32_t(s.info().levels);
  const bool leaf2 = s.info().leaf == LeafSize::k2;
  Gathered<F>::grids = ByGrid<F>::bricks = ByGrid<F>::grids = 0;
  for (bool late : {false, true}) {
    SsvWalk wg = rt::Traversal<Gathered<F>>::ssv_walk_cold(), wb = rt::Traversal<ByGrid<F>>::ssv_walk_cold();
    for (size_t i = 0; i < rays.size(); ++i) {
      const float t0 = late ? starts[i] : 0.0f;
      const SsvHit g = rt::Traversal<Gathered<F>>::ssv_walk(b, levels, rays[i], t0, wg);
      const SsvHit h = rt::Traversal<ByGrid<F>>::ssv_walk(b, levels, rays[i], t0, wb);
      ASSERT_EQ(h.hit, g.hit) << format_name(s.info().format) << " leaf " << leaf_side(s.info().leaf) << " ray " << i;
      ASSERT_EQ(h.iterations, g.iterations) << format_name(s.info().format) << " ray " << i;
      ASSERT_EQ(h.bound_reached, 0u);
      ASSERT_EQ(h.x, g.x);
      ASSERT_EQ(h.y, g.y);
      ASSERT_EQ(h.z, g.z);
      ASSERT_EQ(h.t, g.t);
      ASSERT_EQ(h.axis, g.axis);
    }
  }
  if (leaf2) {
    // Every brick read a grid at a time, and fewer grids read than the gather reads.
    EXPECT_EQ(ByGrid<F>::bricks, 0u) << format_name(s.info().format);
    EXPECT_GT(ByGrid<F>::grids, 0u) << format_name(s.info().format);
    EXPECT_LT(ByGrid<F>::grids, Gathered<F>::grids) << format_name(s.info().format);
  } else {
    EXPECT_GT(ByGrid<F>::bricks, 0u) << format_name(s.info().format);
    EXPECT_EQ(ByGrid<F>::grids, 0u) << format_name(s.info().format);
  }
}

// The C++ walk reads a gathered brick's 2^3 grids only as its ray enters them
// (traverse.h, FMT_LEAF_BLOCKS): the same hits, times, faces and loop counts as the walk
// that gathers every brick, for random rays and a coherent fan, cold and late starts.
TEST(Traverse, BricksReadByGridGiveTheGatheringWalk) {
  for (GridKind k : {GridKind::kSphereShell, GridKind::kRepeatedMirrored, GridKind::kRandomDense})
    for (int levels : {3, 6, 8}) {
      const auto codes = test::make_grid(k, levels, 9 + levels);
      const std::vector<SsvRay> rays = chained_rays(levels, codes, 77 + levels);
      std::unordered_set<uint64_t> vox(codes.begin(), codes.end());
      std::vector<float> starts;
      for (size_t i = 0; i < rays.size(); ++i) {
        const SsvHit r = reference(vox, levels, rays[i]);
        starts.push_back(r.hit ? r.t * (i % 2 ? 0.75f : 0.999f) : 0.0f);
      }
      int checked = 0;
      for (const Structure& s :
           traced_structures(codes, levels, {Format::kSvdag, Format::kUssvdag, Format::kSsvdag, Format::kEsvdag})) {
        switch (s.info().format) {
          case Format::kSvdag: expect_grid_reads_give_the_gather<SvdagFormat>(s, rays, starts); break;
          case Format::kUssvdag: expect_grid_reads_give_the_gather<UssvdagFormat>(s, rays, starts); break;
          case Format::kSsvdag: expect_grid_reads_give_the_gather<SsvdagFormat>(s, rays, starts); break;
          case Format::kEsvdag: expect_grid_reads_give_the_gather<EsvdagFormat>(s, rays, starts); break;
          default: FAIL() << format_name(s.info().format);
        }
        ++checked;
      }
      EXPECT_EQ(checked, 8);
    }
}

}  // namespace
}  // namespace ssv
