// The splat's node slabs (raytrace/cpu/splat_slab.h): packed outwards, the support over a
// box cut by a slab exact, the least eigenvector right; every boxed node's slab holds every
// voxel of the node, seen through the mirrors and the 48 cube symmetries; and on a tilted
// wall the slabs start the rays nearer their hits without changing a pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <vector>

#include "common/morton.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/splat_slab.h"
#include "raytrace/cpu/traversal.h"
#include "raytrace/render/camera.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48pt/cube48pt_layout.h"
#include "structures/encode_all.h"
#include "structures/format_traits.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

SSV_FORMAT_TRAITS(Cube48ptLayout, cube48pt)
struct Cube48ptFormat : Cube48ptLayout, cube48::TraceTransforms {};

using rt::NodeSlab;

TEST(SplatSlab, PackedSlabHoldsTheExactOne) {
  test::SplitMix rng{5};
  for (int k = 0; k < 20000; ++k) {
    const int64_t side = int64_t(1) << (1 + rng.below(20));
    NodeSlab s;
    for (int a = 0; a < 3; ++a) s.n[a] = int(rng.below(255)) - 127;
    if (s.none()) continue;
    int64_t base = 0;
    for (int a = 0; a < 3; ++a) base += std::min(0, s.n[a]) * side;
    const int64_t range = s.l1() * side;
    const int64_t x = base + int64_t(rng.unit() * double(range)), y = base + int64_t(rng.unit() * double(range));
    s.lo = std::min(x, y), s.hi = std::max(x, y);
    const NodeSlab u = rt::unpack_slab(rt::pack_slab(s, side), side);
    ASSERT_EQ(u.n[0], s.n[0]);
    ASSERT_EQ(u.n[1], s.n[1]);
    ASSERT_EQ(u.n[2], s.n[2]);
    const int64_t unit = 1 + (range >> 19);
    ASSERT_LE(u.lo, s.lo) << side;
    ASSERT_GE(u.hi, s.hi) << side;
    ASSERT_LT(s.lo - u.lo, unit) << side;
    ASSERT_LT(u.hi - s.hi, unit) << side;
  }
  EXPECT_EQ(rt::pack_slab(NodeSlab{}, 64), 0u);
  EXPECT_TRUE(rt::unpack_slab(0, 64).none());
}

// Against the vertices of box cut by slab: the box's corners between the planes and the
// crossings of its edges with them.
TEST(SplatSlab, RegionSupportIsTheMaximumOverTheCutBox) {
  test::SplitMix rng{11};
  int cut = 0;
  for (int k = 0; k < 4000; ++k) {
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = int64_t(rng.below(16)), hi[a] = lo[a] + 1 + int64_t(rng.below(16));
    }
    NodeSlab s;
    for (int a = 0; a < 3; ++a) s.n[a] = int(rng.below(9)) - 4;
    if (s.none()) continue;
    std::vector<std::array<double, 3>> pts;
    for (int c = 0; c < 8; ++c) pts.push_back({double((c & 1) ? hi[0] : lo[0]), double((c & 2) ? hi[1] : lo[1]), double((c & 4) ? hi[2] : lo[2])});
    auto dot = [&](const std::array<double, 3>& p) { return s.n[0] * p[0] + s.n[1] * p[1] + s.n[2] * p[2]; };
    double mn = 1e300, mx = -1e300;
    for (const auto& p : pts) mn = std::min(mn, dot(p)), mx = std::max(mx, dot(p));
    s.lo = int64_t(std::floor(mn + rng.unit() * (mx - mn)));
    s.hi = std::min(int64_t(mx), s.lo + int64_t(rng.below(uint32_t(mx - mn) + 1)));
    std::vector<std::array<double, 3>> verts;
    for (const auto& p : pts)
      if (dot(p) >= double(s.lo) && dot(p) <= double(s.hi)) verts.push_back(p);
    for (int c = 0; c < 8; ++c)
      for (int a = 0; a < 3; ++a) {
        if (c >> a & 1) continue;
        const auto& p = pts[size_t(c)];
        const auto& q = pts[size_t(c | 1 << a)];
        for (const int64_t plane : {s.lo, s.hi}) {
          const double dp = dot(p), dq = dot(q);
          if ((dp - double(plane)) * (dq - double(plane)) > 0 || dp == dq) continue;
          const double f = (double(plane) - dp) / (dq - dp);
          verts.push_back({p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]), p[2] + f * (q[2] - p[2])});
        }
      }
    if (verts.empty()) continue;  // the planes miss the box
    for (int d = 0; d < 4; ++d) {
      const double v[3] = {double(int(rng.below(15)) - 7), double(int(rng.below(15)) - 7), double(int(rng.below(15)) - 7)};
      double want = -1e300;
      for (const auto& p : verts) want = std::max(want, v[0] * p[0] + v[1] * p[1] + v[2] * p[2]);
      ASSERT_NEAR(rt::region_support(v, lo, hi, s), want, 1e-9 * (1 + std::abs(want))) << k;
      cut += want < rt::box_support(v, lo, hi) - 1e-6;  // the slab cut the box's support
    }
  }
  EXPECT_GT(cut, 2000);
}

TEST(SplatSlab, LeastEigenvectorOfRotatedDiagonals) {
  test::SplitMix rng{3};
  for (int k = 0; k < 500; ++k) {
    double q[4];
    double len = 0;
    for (double& c : q) c = rng.unit() * 2 - 1, len += c * c;
    for (double& c : q) c /= std::sqrt(len);
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    const double ev[3] = {1 + rng.unit() * 9, 0.5 * rng.unit(), 12 + rng.unit()};
    double m[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        m[i][j] = 0;
        for (int t = 0; t < 3; ++t) m[i][j] += r[i][t] * ev[t] * r[j][t];
      }
    double v[3];
    rt::least_eigenvector(m, v);
    const double along = std::abs(v[0] * r[0][1] + v[1] * r[1][1] + v[2] * r[2][1]);
    ASSERT_NEAR(along, 1.0, 1e-9) << k;
  }
}

struct SlabCount {
  size_t nodes = 0, slabbed = 0, thinner = 0, outside = 0;
};

// Every voxel of every boxed node (each reference, through its path's transform) against
// the node's slab as the splat reads it.
template <class F>
void count_slabs(const Structure& s, const SplatBoxes& table, SlabCount& c) {
  using T = rt::Traversal<F>;
  const ssv_buf_t b{s.words().data()};
  const int levels = s.info().levels, finest = levels - 2;
  using V = std::array<int64_t, 3>;
  auto visit = [&](auto&& self, int d, ssv_uint node, ssv_uint state, uint32_t x, uint32_t y, uint32_t z, std::vector<V>& out) -> void {
    const size_t first = out.size();
    if (d == finest) {
      const uint64_t bits = FormatTransforms<F>::brick(b, node, state);
      for (uint64_t w = bits; w != 0; w &= w - 1) {
        const int v = std::countr_zero(w);
        out.push_back({4 * int64_t(x) + ((v & 1) | (v >> 3 & 1) << 1), 4 * int64_t(y) + ((v >> 1 & 1) | (v >> 4 & 1) << 1),
                       4 * int64_t(z) + ((v >> 2 & 1) | (v >> 5 & 1) << 1)});
      }
      return;
    }
    rt::for_each_child<F>(b, d, node, state, 0, [&](ssv_uint a, ssv_uint child, ssv_uint cs) {
      self(self, d + 1, child, cs, 2 * x + (a & 1), 2 * y + (a >> 1 & 1), 2 * z + (a >> 2), out);
    });
    const SplatBoxes::Slot* e = table.find_slot(d, node);
    ASSERT_NE(e, nullptr) << d;
    ++c.nodes;
    const int64_t side = int64_t(1) << (levels - d);
    const NodeSlab sl = rt::slab_in_walk_frame(e->slab, rt::axis_map<T>(state), side, x, y, z);
    if (sl.none()) return;
    ++c.slabbed;
    double across_lo = 1e300, across_hi = -1e300;
    for (size_t i = first; i < out.size(); ++i) {
      int64_t lo = 0, hi = 0;  // n.x over the voxel's cube
      for (int a = 0; a < 3; ++a) {
        lo += sl.n[a] * (sl.n[a] > 0 ? out[i][a] : out[i][a] + 1);
        hi += sl.n[a] * (sl.n[a] > 0 ? out[i][a] + 1 : out[i][a]);
      }
      c.outside += lo < sl.lo || hi > sl.hi;
      across_lo = std::min(across_lo, double(lo)), across_hi = std::max(across_hi, double(hi));
    }
    // Thinner than half the node across its normal.
    c.thinner += 2 * double(sl.hi - sl.lo) <= double(sl.l1() * side);
  };
  std::vector<V> voxels;
  visit(visit, 0, F::root(b), T::compose(0, F::root_tag(b)), 0, 0, 0, voxels);
  EXPECT_EQ(voxels.size(), s.info().voxels);
}

// A tilted wall of a 2^8 grid, z = 40 + 0.4 x + 0.25 y, one voxel per column.
std::vector<uint64_t> tilted_wall() {
  std::vector<uint64_t> codes;
  for (uint32_t y = 0; y < 256; ++y)
    for (uint32_t x = 0; x < 256; ++x) codes.push_back(morton_encode(x, y, uint32_t(std::lround(40 + 0.4 * x + 0.25 * y))));
  std::sort(codes.begin(), codes.end());
  return codes;
}

TEST(SplatSlab, SlabsHoldEveryVoxelOfTheirNode) {
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag, Format::kSsvdag, Format::kEsvdag, *parse_format("cube48pt")};
  std::vector<test::Reduced> inputs;
  inputs.push_back(test::reduce_codes(tilted_wall(), 8, sreq));
  inputs.push_back(test::reduce_codes(test::make_grid(test::GridKind::kSphereShell, 7, 3), 7, sreq));
  inputs.push_back(test::reduce_scene("plant", 8, sreq));
  inputs.push_back(test::reduce_scene("atrium", 8, sreq));
  for (size_t i = 0; i < inputs.size(); ++i) {
    for (const Structure& s : test::encode_both_leaves(inputs[i], sreq)) {
      const auto table = splat_boxes_of(s);
      SlabCount c;
      switch (s.info().format) {
        case Format::kSvdag: count_slabs<SvdagFormat>(s, *table, c); break;
        case Format::kSsvdag: count_slabs<SsvdagFormat>(s, *table, c); break;
        case Format::kEsvdag: count_slabs<EsvdagFormat>(s, *table, c); break;
        default: count_slabs<Cube48ptFormat>(s, *table, c); break;
      }
      const std::string what = std::string(format_name(s.info().format)) + " input " + std::to_string(i);
      EXPECT_EQ(c.outside, 0u) << what;
      EXPECT_GT(c.slabbed, 0u) << what;
      if (i < 2) EXPECT_GE(2 * c.thinner, c.nodes) << what << ": " << c.thinner << " of " << c.nodes;
    }
  }
}

// Seen from above, the tilted wall's boxes are as deep as their nodes are wide across the
// slope; with the slabs the rays start nearer their hits (on average less than half as far),
// every walk still finds the walk's hit from the grid entry, and the 4-wide fill's slab
// test gives the one-pixel fill's starts bit for bit.
TEST(SplatSlab, SlabsStartTiltedWallsNearer) {
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
  const test::Reduced r = test::reduce_codes(tilted_wall(), 8, sreq);
  for (const auto& eye : {std::array<double, 3>{0.45, 0.55, 1.6}, std::array<double, 3>{1.3, -0.2, 1.1}}) {
    View v;
    v.eye = eye;
    v.target = {0.5, 0.5, 0.3};
    const int width = 150, height = 110;
    for (const Structure& s : encode_all(r.r, r.in, sreq)) {
      const std::string what = format_name(s.info().format);
      const auto rays = primary_rays(v, s.info().grid, width, height);
      const auto cold = trace_rays(s, rays, 1);
      const SplatCamera cam = splat_camera(v, s.info().grid, width, height);
      const auto boxes = splat_boxes_of(s);
      SplatPass with(cam, 2), without(cam, 2), one(cam, 2);
      with.prepare(s, boxes);
      without.prepare(s, boxes);
      one.prepare(s, boxes);
      without.set_slab_rule(false);
      one.set_one_pixel_fill(true);
      std::vector<float> a(rays.size()), b(rays.size()), c(rays.size());
      with.starts_into(s, rays, a);
      without.starts_into(s, rays, b);
      one.starts_into(s, rays, c);
      double gap_with = 0, gap_without = 0;
      size_t hits = 0;
      for (size_t i = 0; i < rays.size(); ++i) {
        ASSERT_EQ(std::bit_cast<uint32_t>(a[i]), std::bit_cast<uint32_t>(c[i])) << what << " pixel " << i;
        if (!cold[i].hit) continue;
        ++hits;
        gap_with += cold[i].t - a[i], gap_without += cold[i].t - b[i];
      }
      EXPECT_GT(4 * hits, rays.size()) << what;  // a quarter of the image at least
      EXPECT_LT(2 * gap_with, gap_without) << what << ": " << gap_with / double(hits) << " against " << gap_without / double(hits);
      for (const auto* starts : {&a, &b}) {
        const auto h = trace_rays(s, rays, 1, *starts);
        for (size_t i = 0; i < rays.size(); ++i) {
          ASSERT_EQ(h[i].bound_reached, 0u);
          ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(cold[i], h[i], what + " pixel " + std::to_string(i)));
        }
      }
    }
  }
}

// Planes at random angles through a 2^levels grid, one voxel per column along each
// plane's steepest axis, so the slabs of their nodes lie at every angle.
std::vector<uint64_t> tilted_planes(int levels, uint64_t seed) {
  test::SplitMix rng{seed};
  const int64_t n = int64_t(1) << levels;
  std::vector<uint64_t> codes;
  for (int k = 0; k < 3; ++k) {
    double nv[3];
    for (double& c : nv) c = rng.unit() * 2 - 1;
    int up = 0;  // the axis the plane is steepest against: one voxel per column along it
    for (int a = 1; a < 3; ++a)
      if (std::abs(nv[a]) > std::abs(nv[up])) up = a;
    const double off = (0.3 + 0.4 * rng.unit()) * double(n) * (std::abs(nv[0]) + std::abs(nv[1]) + std::abs(nv[2]));
    const int u = (up + 1) % 3, w = (up + 2) % 3;
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < n; ++j) {
        int64_t c[3];
        c[u] = i, c[w] = j;
        const double base = (nv[0] > 0 ? 0 : -nv[0]) + (nv[1] > 0 ? 0 : -nv[1]) + (nv[2] > 0 ? 0 : -nv[2]);
        c[up] = std::lround((off - base * double(n) - nv[u] * double(i) - nv[w] * double(j)) / nv[up]);
        if (c[up] < 0 || c[up] >= n) continue;
        codes.push_back(morton_encode(uint32_t(c[0]), uint32_t(c[1]), uint32_t(c[2])));
      }
  }
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  return codes;
}

// The slabs' closing test against every hit: planes at random angles and the procedural
// atrium and plant (their walls cross the nodes' faces), seen from eyes outside, inside and
// among them with random fields of view, and the scenes' named views in one and two bands.
// A pixel closed by a node whose box its ray passes but whose slab it enters only after
// leaving the shrunk box would keep a start past a hit just beyond that node (so a pixel
// closes only where its entry comes before it leaves the shrunk box: without that test,
// and with no margin on the slab's entry, this test fails).
TEST(SplatSlab, RandomViewsOverTiltedPlanesKeepEveryHit) {
  test::SplitMix rng{29};
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
  size_t pixels = 0;
  for (int input = 0; input < 8; ++input) {
    const int levels = 7 + input % 2;
    const uint64_t seed = uint64_t(input / 2);
    {
      // Tilted planes, then the procedural atrium (its walls cross the nodes' faces).
      const test::Reduced r = input < 6 ? test::reduce_codes(tilted_planes(levels, seed), levels, sreq)
                                        : test::reduce_scene(input == 6 ? "atrium" : "plant", 8, sreq);
      const std::vector<Structure> structures = test::encode_both_leaves(r, sreq);
      std::vector<View> named;
      if (input >= 6)
        for (const std::string& cam : view_names(input == 6 ? "proc:atrium" : "proc:plant"))
          named.push_back(named_view(input == 6 ? "proc:atrium" : "proc:plant", cam));
      for (int v = 0; v < 24 + int(named.size()); ++v) {
        View view;
        view.fov_y_deg = 20 + rng.unit() * 90;
        const double rad = v % 3 == 0 ? 0.3 * rng.unit() : v % 3 == 1 ? 0.8 : 1.2 + rng.unit();
        for (int a = 0; a < 3; ++a) view.eye[a] = 0.5 + rad * (rng.unit() * 2 - 1), view.target[a] = rng.unit();
        int width = 48 + int(rng.below(48)), height = 36 + int(rng.below(36));
        if (v >= 24) view = named[size_t(v - 24)], width = 96, height = 64;
        for (const Structure& s : structures) {
          const auto rays = primary_rays(view, s.info().grid, width, height);
          const auto cold = trace_rays(s, rays, 1);
          SplatPass pass(splat_camera(view, s.info().grid, width, height), 1 + v % 2);
          pass.prepare(s, splat_boxes_of(s));
          std::vector<float> start(rays.size());
          pass.starts_into(s, rays, start);
          const auto h = trace_rays(s, rays, 1, start);
          for (size_t i = 0; i < rays.size(); ++i)
            ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(cold[i], h[i], std::string(format_name(s.info().format)) + " input " +
                                                                             std::to_string(input) + " view " + std::to_string(v) +
                                                                             " pixel " + std::to_string(i)));
          pixels += rays.size();
        }
      }
    }
  }
  EXPECT_GT(pixels, 300000u);
}

}  // namespace
}  // namespace ssv
