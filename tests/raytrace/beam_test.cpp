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

TEST(Beam, NeverChangesAPixelOnGl) {
  std::string why;
  ASSERT_TRUE(gl::GlContext::available(&why)) << why;
  check_beam_keeps_every_hit(true);
}

}  // namespace
}  // namespace ssv
