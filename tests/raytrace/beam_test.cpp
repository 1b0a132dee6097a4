// The beam pass for primary rays (raytrace/shaders/beam.h) and the walk from a start
// time (ssv_trace_from): a walk started at any time before its hit takes the same hit,
// at the same t, through the same face, as the walk from the grid entry; the beam's
// marked cells are the non-empty coarse nodes dilated by one; and with the beam every
// pixel's hit is unchanged, on both backends, in fewer steps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "raytrace/gl/gl_context.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "tests/test_build.h"
#include "tests/test_formats.h"
#include "tests/test_grids.h"
#include "tests/test_hits.h"

namespace ssv {
namespace {

using test::GridKind;

std::vector<Structure> grid_structures(const std::vector<uint64_t>& codes, int levels) {
  StructureRequest req;
  req.formats = test::traversable_formats();
  const test::Reduced x = test::reduce_codes(codes, levels, req);
  return encode_all(x.r, x.in, req);
}

std::vector<Structure> scene_structures(const std::string& name, int levels) {
  StructureRequest req;
  req.formats = test::traversable_formats();
  const test::Reduced x = test::reduce_scene(name, levels, req);
  return encode_all(x.r, x.in, req);
}

SsvRay random_ray(test::SplitMix& rng, float n) {
  float o[3], d[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = float(rng.unit() * 3 * n - n);
    d[a] = float(rng.unit() * 2 - 1);
    if (rng.below(8) == 0) d[a] = rng.below(2) ? 0.0f : -0.0f;
  }
  if (rng.below(3) == 0)  // from inside the volume
    for (float& c : o) c = float(rng.unit() * n);
  SsvRay r;
  r.ox = o[0], r.oy = o[1], r.oz = o[2], r.dx = d[0], r.dy = d[1], r.dz = d[2];
  r.ix = 1.0f / d[0], r.iy = 1.0f / d[1], r.iz = 1.0f / d[2];
  r.tmax = std::numeric_limits<float>::infinity();
  return r;
}

void expect_same_hit(const SsvHit& a, const SsvHit& b, const std::string& what) {
  ASSERT_EQ(a.hit, b.hit) << what;
  ASSERT_EQ(b.bound_reached, 0u) << what;
  // A start rounded into the voxel hit costs one iteration, then walks from the entry.
  ASSERT_LE(b.iterations, a.iterations + 1) << what;
  ASSERT_NO_FATAL_FAILURE(test::expect_same_hit(a, b, what));
}

TEST(TraceFrom, AnyStartBeforeTheHitGivesTheSameHit) {
  for (GridKind kind : {GridKind::kSphereShell, GridKind::kRandomSparse, GridKind::kRepeatedMirrored}) {
    const int levels = 6;
    const auto structures = grid_structures(test::make_grid(kind, levels, 11), levels);
    test::SplitMix rng{uint64_t(kind) + 3};
    std::vector<SsvRay> rays;
    for (int i = 0; i < 3000; ++i) rays.push_back(random_ray(rng, float(1 << levels)));
    for (const Structure& s : structures) {
      const auto base = trace_rays(s, rays, 1);
      // Starts anywhere before the hit (for a miss: anywhere), including the last float
      // before it, and starts before the grid entry.
      for (int round = 0; round < 4; ++round) {
        std::vector<float> start(rays.size());
        for (size_t i = 0; i < rays.size(); ++i) {
          const float limit = base[i].hit ? base[i].t : float(8 << levels);
          start[i] = round == 0 ? std::nextafter(limit, 0.0f) : round == 1 ? 0.0f : float(rng.unit()) * limit;
          if (base[i].hit && !(start[i] < base[i].t)) start[i] = 0;
        }
        const auto from = trace_rays(s, rays, 1, start);
        for (size_t i = 0; i < rays.size(); ++i)
          expect_same_hit(base[i], from[i], std::string(format_name(s.info().format)) + " ray " + std::to_string(i) +
                                                " round " + std::to_string(round) + " start " + std::to_string(start[i]) +
                                                " hit t " + std::to_string(base[i].t) + " iterations " +
                                                std::to_string(base[i].iterations) + "/" + std::to_string(from[i].iterations) +
                                                " o " + std::to_string(rays[i].ox) + "," + std::to_string(rays[i].oy) + "," +
                                                std::to_string(rays[i].oz) + " d " + std::to_string(rays[i].dx) + "," +
                                                std::to_string(rays[i].dy) + "," + std::to_string(rays[i].dz));
      }
    }
  }
}

TEST(Beam, MarkedCellsAreTheNonEmptyNodesDilatedByOne) {
  const int levels = 6;
  for (GridKind kind : {GridKind::kSphereShell, GridKind::kRepeatedMirrored}) {
    const auto codes = test::make_grid(kind, levels, 5);
    for (const Structure& s : grid_structures(codes, levels))
      for (int depth : {0, 2, levels - 2}) {
        const uint32_t m = 1u << depth, e = m + 2, shift = uint32_t(levels - depth);
        std::set<uint64_t> occupied;
        for (uint64_t c : codes) {
          const Coord3 v = morton_decode(c);
          occupied.insert((uint64_t(v.z >> shift) * m + (v.y >> shift)) * m + (v.x >> shift));
        }
        std::vector<uint32_t> want((size_t(e) * e * e + 31) / 32, 0);
        for (uint64_t k : occupied) {
          const uint32_t x = uint32_t(k % m), y = uint32_t(k / m % m), z = uint32_t(k / m / m);
          for (uint32_t dz = 0; dz < 3; ++dz)
            for (uint32_t dy = 0; dy < 3; ++dy)
              for (uint32_t dx = 0; dx < 3; ++dx) {
                const size_t i = (size_t(z + dz) * e + (y + dy)) * e + (x + dx);
                want[i >> 5] |= 1u << (i & 31);
              }
        }
        EXPECT_EQ(format_entry(s.info().format).trace.occupancy(s, depth), want)
            << format_name(s.info().format) << " depth " << depth;
      }
  }
}

struct ViewCase {
  std::string scene, camera;
};

// Renders with and without the beam on one backend.
void check_beam_keeps_every_hit(bool gl_backend) {
  uint64_t steps_beam = 0, steps_plain = 0;
  int compared = 0;
  const std::vector<std::string> cameras = {"overview", "top", "inside", "closeup"};
  for (const char* scene : {"plant", "atrium"})
    for (int levels : gl_backend ? std::vector<int>{8} : std::vector<int>{8, 10})
      for (const Structure& s : scene_structures(scene, levels))
        for (const std::string& cam : cameras) {
          const std::string spec = std::string("proc:") + scene;
          const auto names = view_names(spec);
          if (std::find(names.begin(), names.end(), cam) == names.end()) continue;
          RenderRequest req;
          req.width = 83;  // not a multiple of the tile: partial tiles on both edges
          req.height = 61;
          req.threads = 2;
          req.shadows = false;
          req.view = named_view(spec, cam);
          req.splat = false;  // the CPU's beam, not its splat (splat_test.cpp)
          req.beam = false;
          const RenderOutput a = gl_backend ? render_gl(s, req) : render_cpu(s, req);
          req.beam = true;
          const RenderOutput b = gl_backend ? render_gl(s, req) : render_cpu(s, req);
          ASSERT_FALSE(a.beam);
          ASSERT_TRUE(b.beam);
          ASSERT_EQ(a.hits.size(), b.hits.size());
          for (size_t i = 0; i < a.hits.size(); ++i) {
            expect_same_hit(a.hits[i], b.hits[i], std::string(format_name(s.info().format)) + " " + scene + " L" +
                                                      std::to_string(levels) + " " + cam + " pixel " + std::to_string(i));
            steps_plain += a.hits[i].iterations;
            steps_beam += b.hits[i].iterations;
          }
          ++compared;
        }
  EXPECT_GE(compared, 8);
  // The beam must save work somewhere, or it is not running.
  EXPECT_LT(steps_beam, steps_plain);
}

TEST(Beam, NeverChangesAPixelOnTheCpu) { check_beam_keeps_every_hit(false); }

SsvRay ray_of(const double o[3], const double d[3], float tmax) {
  SsvRay r;
  r.ox = float(o[0]), r.oy = float(o[1]), r.oz = float(o[2]);
  r.dx = float(d[0]), r.dy = float(d[1]), r.dz = float(d[2]);
  r.ix = 1.0f / r.dx, r.iy = 1.0f / r.dy, r.iz = 1.0f / r.dz;
  r.tmax = tmax;
  return r;
}

// The beam's promise itself: a centre ray and a spread delta (every ray of the tile is
// within t delta of it, L-inf, at parameter t) give a start before which none of those
// rays hits a voxel. Checked adversarially: a few isolated voxels (so most coarse cells
// are empty and the walk reaches every level of the pyramid), and for each, rays aimed at
// it from random eyes (outside, on and inside the cube) with the centre ray placed so
// that the aimed ray lies at a corner or an edge of the spread, at spreads that stop the
// walk at every level.
TEST(Beam, NoRayWithinTheSpreadHitsBeforeTheStart) {
  test::SplitMix rng{41};
  int checked = 0;
  for (int levels : {8, 10}) {
    const uint32_t n = 1u << levels;
    std::vector<uint64_t> codes;
    std::vector<std::array<double, 3>> voxels;
    for (int i = 0; i < 40; ++i) {
      const uint32_t x = rng.below(n), y = rng.below(n), z = rng.below(n);
      codes.push_back(morton_encode(x, y, z));
      voxels.push_back({x + 0.5, y + 0.5, z + 0.5});
    }
    StructureRequest sreq;
    sreq.formats = {Format::kSvdag};
    const test::Reduced x = test::reduce_codes(codes, levels, sreq);
    const Structure s = std::move(encode_all(x.r, x.in, sreq).at(0));
    const BeamGrid g = beam_grid(s);
    ASSERT_LT(g.first, g.depth);
    for (int tile = 0; tile < 3000; ++tile) {
      const auto& v = voxels[rng.below(uint32_t(voxels.size()))];
      double o[3], d[3], dc[3];
      const double r = tile % 3 == 0 ? 0.4 : tile % 3 == 1 ? 0.5 : 2.0;
      for (int a = 0; a < 3; ++a) {
        o[a] = n * (0.5 + r * (rng.unit() * 2 - 1));
        d[a] = (v[a] + (rng.unit() - 0.5) * 0.9) - o[a];
      }
      const double len = std::max({std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])});
      for (double& c : d) c /= len;
      const double delta = std::exp(std::log(1e-4) + rng.unit() * (std::log(0.1) - std::log(1e-4)));
      for (int a = 0; a < 3; ++a) {
        const double u = rng.below(4) ? (rng.below(2) ? 1.0 : -1.0) : rng.unit() * 2 - 1;
        dc[a] = d[a] - 0.999 * delta * u;
      }
      const SsvRay centre = ray_of(o, dc, float(0.5 * g.side / delta));
      const float start = beam_starts(g, std::span<const SsvRay>(&centre, 1), 1).at(0);
      const SsvHit h = trace_ray(s, ray_of(o, d, std::numeric_limits<float>::infinity()));
      if (!h.hit) continue;
      ++checked;
      ASSERT_GE(h.t, start) << "L" << levels << " tile " << tile << " delta " << delta;
    }
  }
  EXPECT_GT(checked, 3000);
}

// Random eyes (outside, at the cube's faces, inside), targets, fields of view and image
// sizes over grids of isolated voxels and thin shells, where a tile's rays pass next to
// geometry that its centre ray misses: every level of the beam's pyramid, its caps and
// its steps between levels are exercised, and no pixel may change.
TEST(Beam, RandomViewsOverThinGeometryKeepEveryHit) {
  test::SplitMix rng{29};
  uint64_t steps_beam = 0, steps_plain = 0;
  for (int levels : {7, 9}) {
    for (GridKind kind : {GridKind::kRandomSparse, GridKind::kSphereShell}) {
      StructureRequest sreq;
      sreq.formats = {Format::kSvdag};
      const test::Reduced x = test::reduce_codes(test::make_grid(kind, levels, uint64_t(levels) * 7 + uint64_t(kind)), levels, sreq);
      const Structure s = std::move(encode_all(x.r, x.in, sreq).at(0));
      for (int v = 0; v < 12; ++v) {
        RenderRequest req;
        req.width = 40 + int(rng.below(60));
        req.height = 30 + int(rng.below(50));
        req.threads = 2;
        req.shadows = false;
        req.view.fov_y_deg = 10 + rng.unit() * 90;
        const double r = v % 3 == 0 ? 0.2 + rng.unit() * 0.6 : v % 3 == 1 ? 1.0 : 1.5 + rng.unit() * 2;
        for (int a = 0; a < 3; ++a) {
          req.view.eye[a] = 0.5 + r * (rng.unit() * 2 - 1);
          req.view.target[a] = rng.unit();
        }
        req.splat = false;  // the beam, not the splat (splat_test.cpp)
        req.beam = false;
        const RenderOutput a = render_cpu(s, req);
        req.beam = true;
        const RenderOutput b = render_cpu(s, req);
        ASSERT_TRUE(b.beam);
        for (size_t i = 0; i < a.hits.size(); ++i) {
          expect_same_hit(a.hits[i], b.hits[i], "L" + std::to_string(levels) + " grid " + std::to_string(int(kind)) + " view " +
                                                    std::to_string(v) + " pixel " + std::to_string(i));
          steps_plain += a.hits[i].iterations;
          steps_beam += b.hits[i].iterations;
        }
      }
    }
  }
  EXPECT_LT(steps_beam, steps_plain);
}

TEST(Beam, NeverChangesAPixelOnGl) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  check_beam_keeps_every_hit(true);
}

}  // namespace
}  // namespace ssv
