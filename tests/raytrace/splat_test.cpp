// The CPU tracer's splat pass for primary rays (raytrace/cpu/splat.h): started where it
// says, every pixel's walk finds the voxel, time and face of the walk from the grid
// entry, on every traversable format, from eyes outside, on and inside the cube and
// next to a voxel, in one band of rows or several; and it saves steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "common/errors.h"
#include "common/morton.h"
#include "raytrace/render/render.h"
#include "tests/test_build.h"
#include "tests/test_formats.h"
#include "tests/test_grids.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

using test::GridKind;

void expect_same_walk(const SsvHit& cold, const SsvHit& splat, const std::string& what) {
  ASSERT_EQ(splat.bound_reached, 0u) << what;
  // A start rounded into the voxel hit costs one iteration, then walks from the entry.
  ASSERT_LE(splat.iterations, cold.iterations + 1) << what;
  ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(cold, splat, what));
}

// Renders with no start pass and with the splat, and compares every pixel.
void compare(const Structure& s, RenderRequest req, const std::string& what, uint64_t& steps_cold, uint64_t& steps_splat) {
  req.shadows = false;
  req.beam = false;
  const RenderOutput a = render_cpu(s, req);
  req.beam = true;
  req.splat = true;
  const RenderOutput b = render_cpu(s, req);
  ASSERT_FALSE(a.splat);
  ASSERT_TRUE(b.splat);
  ASSERT_EQ(a.splat_visits, 0u);
  ASSERT_GT(b.splat_visits, 0u);  // at least the root
  ASSERT_STREQ(start_pass_name(b), "splat");
  ASSERT_EQ(a.hits.size(), b.hits.size());
  for (size_t i = 0; i < a.hits.size(); ++i) {
    ASSERT_NO_FATAL_FAILURE(expect_same_walk(a.hits[i], b.hits[i], what + " pixel " + std::to_string(i)));
    steps_cold += a.hits[i].iterations;
    steps_splat += b.hits[i].iterations;
  }
}

TEST(Splat, NeverChangesAPixelOnAnyFormat) {
  uint64_t cold = 0, splat = 0;
  int compared = 0;
  for (const char* scene : {"plant", "atrium"})
    for (int levels : {8, 10}) {
      StructureRequest sreq;
      sreq.formats = test::traversable_formats();
      const test::Reduced x = test::reduce_scene(scene, levels, sreq);
      for (const Structure& s : encode_all(x.r, x.in, sreq))
        for (const char* cam : {"overview", "top", "inside", "closeup"}) {
          const std::string spec = std::string("proc:") + scene;
          const auto names = view_names(spec);
          if (std::find(names.begin(), names.end(), cam) == names.end()) continue;
          RenderRequest req;
          req.width = 83;  // odd sizes: bands of unequal rows, partial tiles
          req.height = 61;
          req.threads = 1 + compared % 3;
          req.view = named_view(spec, cam);
          ASSERT_NO_FATAL_FAILURE(compare(s, req,
                                          std::string(format_name(s.info().format)) + " " + scene + " L" +
                                              std::to_string(levels) + " " + cam + " j" + std::to_string(req.threads),
                                          cold, splat));
          ++compared;
        }
    }
  EXPECT_GE(compared, 16);
  // The splat must save steps, or it is not running.
  EXPECT_LT(splat, cold);
}

// Random eyes (outside, at the cube's faces, inside, and within a voxel or two of a set
// voxel, where the near-eye boxes are projected as the whole image), targets, fields of
// view, image sizes and bands over isolated voxels and thin shells, where rays pass next
// to nodes they miss and graze the ones they enter.
TEST(Splat, RandomViewsOverThinGeometryKeepEveryHit) {
  test::SplitMix rng{41};
  uint64_t cold = 0, splat = 0;
  for (int levels : {7, 9}) {
    for (GridKind kind : {GridKind::kRandomSparse, GridKind::kSphereShell}) {
      const std::vector<uint64_t> codes = test::make_grid(kind, levels, uint64_t(levels) * 11 + uint64_t(kind));
      StructureRequest sreq;
      sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
      const test::Reduced x = test::reduce_codes(codes, levels, sreq);
      const std::vector<Structure> structures = encode_all(x.r, x.in, sreq);
      const double n = double(1u << levels);
      for (int v = 0; v < 16; ++v) {
        RenderRequest req;
        req.width = 40 + int(rng.below(60));
        req.height = 30 + int(rng.below(50));
        req.threads = 1 + int(rng.below(3));
        req.view.fov_y_deg = 10 + rng.unit() * 100;
        const double r = v % 4 == 0 ? 0.2 + rng.unit() * 0.6 : v % 4 == 1 ? 1.0 : 1.5 + rng.unit() * 2;
        for (int a = 0; a < 3; ++a) {
          req.view.eye[a] = 0.5 + r * (rng.unit() * 2 - 1);
          req.view.target[a] = rng.unit();
        }
        if (v % 4 == 3) {  // next to a set voxel (root-cube units), looking anywhere
          const Coord3 p = morton_decode(codes[rng.below(uint32_t(codes.size()))]);
          const double c[3] = {double(p.x), double(p.y), double(p.z)};
          for (int a = 0; a < 3; ++a) req.view.eye[a] = (c[a] + rng.unit() * 3 - 1) / n;
        }
        for (const Structure& s : structures)
          ASSERT_NO_FATAL_FAILURE(compare(s, req,
                                          std::string(format_name(s.info().format)) + " L" + std::to_string(levels) +
                                              " grid " + std::to_string(int(kind)) + " view " + std::to_string(v),
                                          cold, splat));
      }
    }
  }
  EXPECT_LT(splat, cold);
}

// The start's margins against float rounding where it is largest: grids of 2^17 and 2^18
// voxels seen from eyes up to six grid widths away (the times reach millions of voxels,
// whose float steps are a sixteenth of one), aimed with narrow fields of view at small
// shells, whose rays graze voxels at every angle. A start past the voxel a ray grazes
// would lose that hit.
TEST(Splat, FarEyesOverLargeGridsKeepEveryHit) {
  test::SplitMix rng{73};
  uint64_t cold = 0, splat = 0, hits = 0;
  for (int levels : {17, 18}) {
    const uint32_t n = 1u << levels;
    std::vector<std::array<double, 3>> centres;
    std::vector<uint64_t> codes;
    const double radius = 6.5;
    for (int k = 0; k < 6; ++k) {
      std::array<double, 3> c;
      for (int a = 0; a < 3; ++a) c[a] = 16 + rng.unit() * (n - 32);
      centres.push_back(c);
      for (int z = -8; z <= 8; ++z)
        for (int y = -8; y <= 8; ++y)
          for (int x = -8; x <= 8; ++x) {
            const uint32_t p[3] = {uint32_t(c[0]) + x, uint32_t(c[1]) + y, uint32_t(c[2]) + z};
            const double dx = p[0] + 0.5 - c[0], dy = p[1] + 0.5 - c[1], dz = p[2] + 0.5 - c[2];
            if (std::abs(std::sqrt(dx * dx + dy * dy + dz * dz) - radius) < 0.7) codes.push_back(morton_encode(p[0], p[1], p[2]));
          }
    }
    std::sort(codes.begin(), codes.end());
    codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
    StructureRequest sreq;
    sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
    const test::Reduced x = test::reduce_codes(codes, levels, sreq);
    const std::vector<Structure> structures = encode_all(x.r, x.in, sreq);
    for (int v = 0; v < 12; ++v) {
      const std::array<double, 3>& c = centres[size_t(v) % centres.size()];
      RenderRequest req;
      req.width = 48;
      req.height = 36;
      req.threads = 1 + v % 2;
      // Eyes outside the cube, 1.5 to 6 widths from its centre, each towards its shell.
      const double far = 1.5 + rng.unit() * 4.5;
      double dir[3], len = 0;
      for (int a = 0; a < 3; ++a) dir[a] = rng.unit() * 2 - 1, len += dir[a] * dir[a];
      len = std::sqrt(len);
      double dist = 0;
      for (int a = 0; a < 3; ++a) {
        req.view.eye[a] = 0.5 + far * dir[a] / len;
        req.view.target[a] = c[a] / n;
        dist += (req.view.eye[a] - req.view.target[a]) * (req.view.eye[a] - req.view.target[a]);
      }
      dist = std::sqrt(dist) * n;
      req.view.fov_y_deg = 2 * std::atan((radius + 2) / dist) * 180 / M_PI;
      for (const Structure& s : structures)
        ASSERT_NO_FATAL_FAILURE(compare(s, req,
                                        std::string(format_name(s.info().format)) + " L" + std::to_string(levels) +
                                            " view " + std::to_string(v),
                                        cold, splat));
      RenderRequest one = req;
      one.shadows = false;
      one.beam = false;
      for (const SsvHit& h : render_cpu(structures.front(), one).hits) hits += h.hit;
    }
  }
  // Most of each image is its shell, or the views test nothing.
  EXPECT_GT(hits, uint64_t(2 * 12 * 48 * 36 / 3));
  EXPECT_LT(splat, cold);
}

// One setup (the node boxes) built apart and handed to renders of several views gives
// every pixel the walk of a render that builds its own, and reports the setup's time; a
// setup of another structure, or of the beam, is refused.
TEST(Splat, ASharedSetupServesEveryView) {
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag, Format::kSsvdag};
  const test::Reduced x = test::reduce_scene("atrium", 9, sreq);
  const std::vector<Structure> ss = encode_all(x.r, x.in, sreq);
  for (const Structure& s : ss) {
    auto setup = std::make_shared<const StartPassSetup>(start_pass_setup(s, true, true));
    ASSERT_TRUE(setup->boxes);
    ASSERT_GT(setup->boxes->count, 0u);
    for (const char* cam : {"overview", "inside", "top"}) {
      RenderRequest req;
      req.width = 71;
      req.height = 43;
      req.shadows = false;
      req.view = named_view("proc:atrium", cam);
      const RenderOutput own = render_cpu(s, req);
      req.setup = setup;
      const RenderOutput shared = render_cpu(s, req);
      ASSERT_EQ(shared.splat_setup_seconds, setup->seconds);
      ASSERT_EQ(own.hits.size(), shared.hits.size());
      for (size_t i = 0; i < own.hits.size(); ++i) {
        ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(own.hits[i], shared.hits[i], std::string(cam) + " pixel " + std::to_string(i)));
        ASSERT_EQ(own.hits[i].iterations, shared.hits[i].iterations) << cam << " pixel " << i;
      }
    }
  }
  RenderRequest req;
  req.width = 16;
  req.height = 9;
  req.view = named_view("proc:atrium", "overview");
  req.setup = std::make_shared<const StartPassSetup>(start_pass_setup(ss[0], true, true));
  EXPECT_THROW(render_cpu(ss[1], req), UsageError);
  req.setup = std::make_shared<const StartPassSetup>(start_pass_setup(ss[0], true, false));
  EXPECT_THROW(render_cpu(ss[0], req), UsageError);
}

// The 4-wide fill gives every pixel the start the one-pixel fill gives, bit for bit: the
// named views, random ones, and views along an axis, whose rays at the image's middle
// row or column do not move on an axis (those groups take the one-pixel path).
TEST(Splat, FourWideFillGivesTheOnePixelFillsStarts) {
  test::SplitMix rng{7};
  int compared = 0, seen = 0, still_axes = 0;
  for (const char* scene : {"plant", "atrium"}) {
    StructureRequest sreq;
    sreq.formats = {Format::kSvdag, Format::kSsvdag, *parse_format("cube48pt")};
    const test::Reduced x = test::reduce_scene(scene, 9, sreq);
    const std::string spec = std::string("proc:") + scene;
    for (const Structure& s : encode_all(x.r, x.in, sreq)) {
      const auto boxes = splat_boxes_of(s);
      std::vector<View> views;
      for (const std::string& cam : view_names(spec)) views.push_back(named_view(spec, cam));
      for (int v = 0; v < 6; ++v) {
        View w = views[0];
        for (int a = 0; a < 3; ++a) w.eye[a] = 0.5 + 1.5 * (rng.unit() * 2 - 1), w.target[a] = rng.unit();
        if (v % 2 == 0) {  // straight along axis v / 2, from outside the cube
          for (int a = 0; a < 3; ++a) w.eye[a] = w.target[a] = 0.2 + 0.6 * rng.unit();
          w.eye[v / 2] = v < 3 ? -1.0 : 2.0;
          w.target[v / 2] = 0.5;
          w.up = {0, 0, 0};
          w.up[(v / 2 + 1) % 3] = 1;
        }
        views.push_back(w);
      }
      for (const View& view : views) {
        const int width = 67 + int(rng.below(40)), height = 41 + int(rng.below(30)), threads = 1 + int(rng.below(3));
        const auto rays = primary_rays(view, s.info().grid, width, height);
        for (const SsvRay& r : rays) still_axes += std::isinf(r.ix) || std::isinf(r.iy) || std::isinf(r.iz);
        std::vector<float> wide(rays.size()), one(rays.size());
        SplatPass a(splat_camera(view, s.info().grid, width, height), threads), b = a;
        a.prepare(s, boxes);
        b.prepare(s, boxes);
        b.set_one_pixel_fill(true);
        a.starts_into(s, rays, wide);
        b.starts_into(s, rays, one);
        size_t open = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
          ASSERT_EQ(std::bit_cast<uint32_t>(wide[i]), std::bit_cast<uint32_t>(one[i]))
              << format_name(s.info().format) << " " << scene << " view " << compared << " pixel " << i;
          open += std::isinf(one[i]) ? 0 : 1;
        }
        seen += open > 0 ? 1 : 0;
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 30);
  EXPECT_GE(seen, compared * 4 / 5);  // most views got starts: the fills ran
  EXPECT_GT(still_axes, 0);
}

// The node box table answers the same before and after finish() (hashed, then grouped by
// node with an index of the groups): every entry found with its box, absent keys not, one node
// at two depths kept apart, nodes near 2^32 and dense runs of neighbouring nodes.
TEST(SplatBoxesTable, FinishedTableFindsWhatTheHashedOneFinds) {
  SplatBoxes t;
  t.reserve(100);  // fewer than it gets: it grows
  std::vector<std::pair<int, uint32_t>> keys;
  uint64_t x = 0x243F6A8885A308D3ull;
  auto next = [&] { return x = x * 6364136223846793005ull + 1442695040888963407ull, uint32_t(x >> 33); };
  for (uint32_t n = 1000; n < 1300; ++n) keys.push_back({5, n});  // a dense run
  for (int k = 0; k < 3000; ++k) keys.push_back({int(next() % 12), next() % 5000000u});
  keys.push_back({3, 0xFFFFFFFEu});
  keys.push_back({4, 0xFFFFFFFEu});  // the same node at another depth
  keys.push_back({0, 0u});
  for (size_t i = 0; i < keys.size(); ++i) t.insert(keys[i].first, keys[i].second, 7 * uint64_t(keys[i].second) + uint64_t(keys[i].first));
  EXPECT_THROW(t.reserve(10), UsageError);
  const SplatBoxes hashed = t;
  t.finish();
  ASSERT_FALSE(t.bucket.empty());
  EXPECT_EQ(t.count, hashed.count);
  EXPECT_THROW(t.insert(1, 1u, 0), UsageError);
  std::vector<std::pair<int, uint32_t>> probes = keys;
  for (int k = 0; k < 3000; ++k) probes.push_back({int(next() % 12), next() % 6000000u});
  probes.push_back({5, 0xFFFFFFFFu});
  probes.push_back({2, 0xFFFFFFFEu});
  for (const auto& [d, n] : probes) {
    const uint64_t* a = hashed.find(d, n);
    const uint64_t* b = t.find(d, n);
    ASSERT_EQ(a == nullptr, b == nullptr) << "depth " << d << " node " << n;
    if (a) ASSERT_EQ(*a, *b) << "depth " << d << " node " << n;
  }
  for (const auto& [d, n] : keys) {
    ASSERT_NE(t.find(d, n), nullptr);
    EXPECT_EQ(*t.find(d, n), 7 * uint64_t(n) + uint64_t(d));
  }
  // One entry far up: the groups' shift stops at 31 bits.
  SplatBoxes one;
  one.insert(2, 0xFFFFFFF0u, 5);
  one.finish();
  EXPECT_LE(one.shift, 31);
  ASSERT_NE(one.find(2, 0xFFFFFFF0u), nullptr);
  EXPECT_EQ(*one.find(2, 0xFFFFFFF0u), 5u);
  EXPECT_EQ(one.find(2, 0xFFFFFFF1u), nullptr);
  EXPECT_EQ(one.find(2, 7u), nullptr);
  EXPECT_EQ(one.find(3, 0xFFFFFFF0u), nullptr);
}

// The structure of format f encoded from a procedural scene at 2^levels.
Structure scene_structure(const char* scene, int levels, Format f) {
  StructureRequest sreq;
  sreq.formats = {f};
  const test::Reduced x = test::reduce_scene(scene, levels, sreq);
  return std::move(encode_all(x.r, x.in, sreq).at(0));
}

// The wall z = 100 of a 2^8 grid seen from `eye`: a pass with the rule `on` of splat.h
// visits fewer than half the nodes of one without it (`both_off`, if given, switched off in
// both), and from either pass's starts every walk finds the walk's hit from the grid entry.
void expect_wall_splatted_whole(const std::array<double, 3>& eye, void (SplatPass::*on)(bool),
                                void (SplatPass::*both_off)(bool)) {
  const int levels = 8;
  const uint32_t n = 1u << levels;
  std::vector<uint64_t> codes;
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) codes.push_back(morton_encode(x, y, 100));
  std::sort(codes.begin(), codes.end());
  StructureRequest sreq;
  sreq.formats = {Format::kSvdag, Format::kSsvdag};
  const test::Reduced r = test::reduce_codes(codes, levels, sreq);
  View v;
  v.eye = eye;
  v.target = {0.5, 0.5, 0.5};
  const int width = 160, height = 120;
  for (const Structure& s : encode_all(r.r, r.in, sreq)) {
    const std::string what = format_name(s.info().format);
    const auto rays = primary_rays(v, s.info().grid, width, height);
    const auto cold = trace_rays(s, rays, 1);
    size_t hits = 0;
    for (const SsvHit& h : cold) hits += h.hit;
    EXPECT_GT(2 * hits, rays.size());  // the wall fills most of the image
    const SplatCamera cam = splat_camera(v, s.info().grid, width, height);
    const auto boxes = splat_boxes_of(s);
    SplatPass with(cam, 1), without(cam, 1);
    with.prepare(s, boxes);
    without.prepare(s, boxes);
    (without.*on)(false);
    if (both_off) (with.*both_off)(false), (without.*both_off)(false);
    std::vector<float> a(rays.size()), b(rays.size());
    with.starts_into(s, rays, a);
    without.starts_into(s, rays, b);
    EXPECT_LT(2 * with.visits(), without.visits()) << what << ": " << with.visits() << " visits against " << without.visits();
    for (const auto* starts : {&a, &b}) {
      const auto h = trace_rays(s, rays, 1, *starts);
      for (size_t i = 0; i < rays.size(); ++i)
        ASSERT_NO_FATAL_FAILURE(expect_same_walk(cold[i], h[i], what + " pixel " + std::to_string(i)));
    }
  }
}

// Seen face on, the wall's nodes' voxel boxes are one voxel deep along the view: the
// shallow rule splats them whole up to kSplatShallowPixels pixels (the thin rule, which
// would splat them too, off in both passes).
TEST(Splat, ShallowBoxesAreSplattedWhole) {
  expect_wall_splatted_whole({0.5, 0.5, -0.8}, &SplatPass::set_shallow_rule, &SplatPass::set_thin_rule);
}

// Seen at a grazing angle, the boxes of the wall's larger nodes are deep along the view
// (the shallow rule leaves them) but one voxel thin on z: the thin rule splats them whole up to
// kSplatThinPixels pixels (the shallow rule on in both passes).
TEST(Splat, ThinBoxesAreSplattedWhole) {
  expect_wall_splatted_whole({-0.2, 0.5, 0.05}, &SplatPass::set_thin_rule, nullptr);
}

// With fixed rays the pass copies what it reads of them at its first call only: its starts
// are a plain pass's, bit for bit, at every call, and stay those of the first rays when
// other rays are passed (the caller's promise broken, to show the copies are kept), until
// the promise is given again.
TEST(Splat, FixedRaysAreCopiedOnce) {
  const Structure s = scene_structure("atrium", 8, Format::kSvdag);
  const View v = named_view("proc:atrium", "overview");
  const int width = 61, height = 37;
  std::vector<SsvRay> rays = primary_rays(v, s.info().grid, width, height);
  const SplatCamera cam = splat_camera(v, s.info().grid, width, height);
  SplatPass fixed(cam, 2), plain(cam, 2);
  fixed.prepare(s, splat_boxes_of(s));
  plain.prepare(s, splat_boxes_of(s));
  fixed.set_fixed_rays(true);
  auto bits = [](const std::vector<float>& a) {
    std::vector<uint32_t> b(a.size());
    for (size_t i = 0; i < a.size(); ++i) b[i] = std::bit_cast<uint32_t>(a[i]);
    return b;
  };
  std::vector<float> first(rays.size()), again(rays.size()), other(rays.size()), out(rays.size());
  plain.starts_into(s, rays, first);
  size_t finite = 0;
  for (float t : first) finite += std::isfinite(t);
  ASSERT_GT(finite, rays.size() / 4);  // the view sees the scene: the starts say something
  for (int call = 0; call < 3; ++call) {
    fixed.starts_into(s, rays, out);
    ASSERT_EQ(bits(out), bits(first)) << "call " << call;
  }
  // The same eye, other directions: each ray turned towards its neighbour's.
  std::vector<SsvRay> turned = rays;
  for (size_t i = 0; i + 1 < turned.size(); ++i) {
    turned[i].dx = rays[i + 1].dx, turned[i].dy = rays[i + 1].dy, turned[i].dz = rays[i + 1].dz;
    turned[i].ix = rays[i + 1].ix, turned[i].iy = rays[i + 1].iy, turned[i].iz = rays[i + 1].iz;
  }
  plain.starts_into(s, turned, other);
  ASSERT_NE(bits(other), bits(first));
  fixed.starts_into(s, turned, out);
  EXPECT_EQ(bits(out), bits(first));
  fixed.set_fixed_rays(true);
  fixed.starts_into(s, turned, out);
  EXPECT_EQ(bits(out), bits(other));
  plain.starts_into(s, rays, again);
  EXPECT_EQ(bits(again), bits(first));  // a plain pass copies at every call
}

// A frame of a PrimaryTrace with the splat, the same at every frame and the walk's from the
// grid entry (its splat's rays fixed from the first frame on).
TEST(Splat, PrimaryTraceFramesAreAlike) {
  const Structure s = scene_structure("plant", 8, Format::kSsvdag);
  const View v = named_view("proc:plant", "overview");
  const int width = 48, height = 30;
  const auto rays = primary_rays(v, s.info().grid, width, height);
  const auto cold = trace_rays(s, rays, 1);
  PrimaryTrace primary(s, v, width, height, 2, true, true);
  ASSERT_TRUE(primary.splat());
  std::vector<SsvHit> hits(rays.size());
  size_t seen = 0;
  for (int frame = 0; frame < 3; ++frame) {
    primary.trace_into(s, rays, hits);
    for (size_t i = 0; i < rays.size(); ++i) {
      seen += hits[i].hit;
      ASSERT_NO_FATAL_FAILURE(expect_same_walk(cold[i], hits[i], "frame " + std::to_string(frame) + " pixel " + std::to_string(i)));
    }
  }
  EXPECT_GT(seen, 3 * rays.size() / 10);
}

TEST(Splat, RaysFromTwoEyesAreAnError) {
  const Structure s = scene_structure("plant", 6, Format::kSvdag);
  View v = named_view("proc:plant", "overview");
  std::vector<SsvRay> rays = primary_rays(v, s.info().grid, 8, 4);
  std::vector<float> out(rays.size());
  SplatPass pass(splat_camera(v, s.info().grid, 8, 4), 1);
  pass.starts_into(s, rays, out);
  rays[5].ox += 1;
  EXPECT_THROW(pass.starts_into(s, rays, out), UsageError);
  std::vector<float> short_out(rays.size() - 1);
  EXPECT_THROW(pass.starts_into(s, rays, short_out), UsageError);
}

}  // namespace
}  // namespace ssv
