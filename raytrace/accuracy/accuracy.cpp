#include "raytrace/accuracy/accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "builders/voxelize/voxelize.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "raytrace/render/render.h"
#include "structures/encode_all.h"

namespace ssv {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

DepthErrorStats stats_of(std::vector<double>& abs_err, double signed_sum) {
  DepthErrorStats s;
  if (abs_err.empty()) return s;
  std::sort(abs_err.begin(), abs_err.end());
  const size_t n = abs_err.size();
  double sum = 0;
  for (double e : abs_err) sum += e;
  s.mean = sum / double(n);
  s.signed_mean = signed_sum / double(n);
  s.median = n % 2 ? abs_err[n / 2] : 0.5 * (abs_err[n / 2 - 1] + abs_err[n / 2]);
  const size_t rank = size_t(std::ceil(0.99 * double(n)));  // nearest rank, 1-based
  s.p99 = abs_err[std::clamp<size_t>(rank, 1, n) - 1];
  s.max = abs_err.back();
  return s;
}

DepthErrorStats scaled(const DepthErrorStats& s, double k) {
  return {s.mean * k, s.signed_mean * k, s.median * k, s.p99 * k, s.max * k};
}

nlohmann::json stats_json(const DepthErrorStats& s) {
  return {{"mean", s.mean}, {"signed_mean", s.signed_mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
}

// One row per pixel: what an analysis of where the depth error comes from needs (the mesh
// hit point gives the plane a pixel sees and its offset inside its voxel).
void write_hits_csv(const std::string& path, std::span<const SsvRay> rays, std::span<const SsvHit> hits,
                    std::span<const float> mesh_t, std::span<const std::array<float, 3>> normals, size_t width) {
  write_file_atomic_streamed(path, [&](const ChunkWriter& out) {
    std::string buf = "x,y,t_voxel,t_mesh,dir_length,dir_x,dir_y,dir_z,mesh_nx,mesh_ny,mesh_nz,mesh_hit_x,mesh_hit_y,mesh_hit_z\n";
    char line[320];
    for (size_t i = 0; i < rays.size(); ++i) {
      const SsvRay& r = rays[i];
      const double len = std::sqrt(double(r.dx) * r.dx + double(r.dy) * r.dy + double(r.dz) * r.dz);
      const bool m = std::isfinite(mesh_t[i]);
      const double t = m ? double(mesh_t[i]) : 0.0;
      std::snprintf(line, sizeof line, "%zu,%zu,%.9g,%.9g,%.9g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.9g,%.9g,%.9g\n", i % width,
                    i / width, hits[i].hit ? double(hits[i].t) : -1.0, m ? t : -1.0, len, r.dx / len, r.dy / len,
                    r.dz / len, double(normals[i][0]),
                    double(normals[i][1]), double(normals[i][2]), m ? r.ox + t * r.dx : 0.0, m ? r.oy + t * r.dy : 0.0,
                    m ? r.oz + t * r.dz : 0.0);
      buf += line;
      if (buf.size() > (1u << 20)) {
        out(buf);
        buf.clear();
      }
    }
    out(buf);
  });
}

}  // namespace

HitComparison compare_hits(std::span<const SsvRay> rays, std::span<const SsvHit> voxel, std::span<const float> mesh_t,
                           double diagonal_voxels, std::span<const std::array<float, 3>> mesh_normal) {
  if (voxel.size() != rays.size() || mesh_t.size() != rays.size() ||
      (!mesh_normal.empty() && mesh_normal.size() != rays.size()))
    throw UsageError("compare_hits: rays, voxel hits and mesh hits differ in number");
  std::vector<double> within, beyond, bound;
  double within_sum = 0, beyond_sum = 0;
  HitComparison c;
  c.pixels = rays.size();
  c.diagonal_voxels = diagonal_voxels;
  std::vector<double> abs_err;
  abs_err.reserve(rays.size());
  double signed_sum = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const bool v = voxel[i].hit != 0, m = std::isfinite(mesh_t[i]);
    if (v && m) {
      ++c.both_hit;
      const SsvRay& r = rays[i];
      const double len = std::sqrt(double(r.dx) * r.dx + double(r.dy) * r.dy + double(r.dz) * r.dz);
      const double e = (double(voxel[i].t) - double(mesh_t[i])) * len;
      signed_sum += e;
      abs_err.push_back(std::fabs(e));
      if (!mesh_normal.empty()) {
        const auto& n = mesh_normal[i];
        const double cos = std::fabs(double(n[0]) * r.dx + double(n[1]) * r.dy + double(n[2]) * r.dz) / len;
        const double l1 = std::fabs(double(n[0])) + std::fabs(double(n[1])) + std::fabs(double(n[2]));
        if (l1 > 0) {
          const double b = cos > 0 ? l1 / cos : std::numeric_limits<double>::infinity();
          // 1e-3 voxels: the float rounding of both t's, far below any geometric cause.
          (std::fabs(e) <= b + 1e-3 ? within : beyond).push_back(std::fabs(e));
          (std::fabs(e) <= b + 1e-3 ? within_sum : beyond_sum) += std::fabs(e);
          if (std::isfinite(b)) bound.push_back(b);
        }
      }
    } else if (v) {
      ++c.voxel_only;
    } else if (m) {
      ++c.mesh_only;
    } else {
      ++c.both_miss;
    }
  }
  c.voxels = stats_of(abs_err, signed_sum);
  c.diagonal = diagonal_voxels > 0 ? scaled(c.voxels, 1.0 / diagonal_voxels) : DepthErrorStats{};
  c.bound.within = within.size();
  c.bound.beyond = beyond.size();
  c.bound.within_voxels = stats_of(within, -within_sum);
  c.bound.beyond_voxels = stats_of(beyond, -beyond_sum);
  c.bound.bound_voxels = stats_of(bound, 0);
  c.bound.beyond_diagonal = diagonal_voxels > 0 ? scaled(c.bound.beyond_voxels, 1.0 / diagonal_voxels) : DepthErrorStats{};
  c.bound.beyond_error_share = within_sum + beyond_sum > 0 ? beyond_sum / (within_sum + beyond_sum) : 0.0;
  return c;
}

double mesh_diagonal_voxels(const TriangleSoup& soup, const GridSpec& grid) {
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  double d2 = 0;
  for (int a = 0; a < 3; ++a) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
  return std::sqrt(d2) * double(grid.resolution()) / grid.size;
}

AccuracyResult measure_accuracy(const Structure& s, const EmbreeScene& mesh, double diagonal_voxels,
                                const AccuracyRequest& req) {
  if (!format_is_traversable(s.info().format))
    throw UsageError(std::string("the ") + format_name(s.info().format) + " structure cannot be traced");
  const int threads = std::max(1, req.threads);
  const auto rays = primary_rays(req.view, s.info().grid, req.width, req.height);
  AccuracyResult r;
  r.rays = rays.size();
  std::vector<SsvHit> hits(rays.size());  // kept across frames, as mesh_t is for Embree
  std::vector<float> mesh_t(rays.size());
  PrimaryTrace primary(s, req.view, req.width, req.height, threads, req.beam, req.splat);
  r.start_pass = primary.start_pass_name();
  r.splat_setup_seconds = primary.splat_setup_seconds();
  for (int f = 0; f < std::max(1, req.frames); ++f) {
    auto t = Clock::now();
    primary.trace_into(s, rays, hits);
    r.voxel_frame_seconds.push_back(seconds_since(t));
    t = Clock::now();
    mesh.intersect(rays, mesh_t, threads, size_t(req.width), req.embree_mode);
    r.mesh_frame_seconds.push_back(seconds_since(t));
  }
  r.voxel_seconds = median(r.voxel_frame_seconds);
  r.mesh_seconds = median(r.mesh_frame_seconds);
  for (const SsvHit& h : hits) {
    r.max_iterations = std::max<uint64_t>(r.max_iterations, h.iterations);
    r.bound_reached |= h.bound_reached != 0;
  }
  // The normals come from one more, untimed, pass; its t's are the timed passes' t's.
  std::vector<std::array<float, 3>> normals(rays.size());
  mesh.intersect_with_normals(rays, mesh_t, normals, threads, size_t(req.width));
  r.cmp = compare_hits(rays, hits, mesh_t, diagonal_voxels, normals);
  if (!req.hits_csv.empty()) write_hits_csv(req.hits_csv, rays, hits, mesh_t, normals, size_t(req.width));
  return r;
}

AccuracyLevel run_accuracy_level(const TriangleSoup& soup, int levels, Format format, const AccuracyRequest& req,
                                 int build_threads) {
  if (!format_is_traversable(format))
    throw UsageError(std::string("the ") + format_name(format) + " structure cannot be traced");
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  const GridSpec grid = grid_for_bounds(lo, hi, levels);
  AccuracyLevel out;
  out.levels = levels;
  auto t = Clock::now();
  StructureRequest sreq;
  sreq.formats = {format};
  Reducer reducer(reduce_options_for(sreq, levels));
  voxelize(soup, grid, std::max(1, build_threads), [&](std::span<const Brick> b) { reducer.consume(b); });
  const Reducer::Result red = reducer.finish();
  std::vector<Structure> structures = encode_all(red, EncodeInput{grid, red.svo.voxels, std::max(1, build_threads)}, sreq);
  out.voxelize_encode_seconds = seconds_since(t);
  const Structure& s = structures.at(0);
  out.structure = s.info();
  const EmbreeScene mesh(soup, grid, build_threads);
  out.embree_build_seconds = mesh.build_seconds();
  out.result = measure_accuracy(s, mesh, mesh_diagonal_voxels(soup, grid), req);
  return out;
}

nlohmann::json accuracy_json(const std::string& scene, const AccuracyLevel& level, const AccuracyRequest& req) {
  const AccuracyResult& r = level.result;
  const HitComparison& c = r.cmp;
  const StructureInfo& i = level.structure;
  return {{"scene", scene},
          {"level", level.levels},
          {"resolution", i.grid.resolution()},
          {"structure", format_name(i.format)},
          {"voxels", i.voxels},
          {"nodes", i.nodes()},
          {"bytes", i.data_bytes},
          {"camera", req.view.name},
          {"width", req.width},
          {"height", req.height},
          {"frames", r.voxel_frame_seconds.size()},
          {"threads", std::max(1, req.threads)},
          {"pixels", c.pixels},
          {"both_hit", c.both_hit},
          {"both_miss", c.both_miss},
          {"voxel_only", c.voxel_only},
          {"mesh_only", c.mesh_only},
          {"agreement", c.agreement()},
          {"diagonal_voxels", c.diagonal_voxels},
          {"depth_error_voxels", stats_json(c.voxels)},
          {"depth_error_diagonal", stats_json(c.diagonal)},
          {"planar_bound",
           {{"rule", "voxel hit at most |n|_1/|n.d| voxels before the mesh hit (n: its triangle's unit normal)"},
            {"within", c.bound.within},
            {"beyond", c.bound.beyond},
            {"beyond_share", c.bound.beyond_share()},
            {"beyond_error_share", c.bound.beyond_error_share},
            {"bound_voxels", stats_json(c.bound.bound_voxels)},
            {"within_voxels", stats_json(c.bound.within_voxels)},
            {"beyond_voxels", stats_json(c.bound.beyond_voxels)},
            {"beyond_diagonal", stats_json(c.bound.beyond_diagonal)}}},
          {"clock", "steady_clock"},
          {"voxel_frame_seconds", r.voxel_frame_seconds},
          {"mesh_frame_seconds", r.mesh_frame_seconds},
          {"voxel_seconds", r.voxel_seconds},
          {"mesh_seconds", r.mesh_seconds},
          {"voxel_over_mesh_time", r.time_ratio()},
          {"voxel_rays_per_second", r.voxel_rays_per_second()},
          {"mesh_rays_per_second", r.mesh_rays_per_second()},
          {"voxel_tracer", r.start_pass == "none" ? std::string("C++ reference tracer") : "C++ reference tracer, " + r.start_pass + " pass"},
          {"start_pass", r.start_pass},
          {"splat_setup_seconds", r.splat_setup_seconds},
          {"mesh_tracer", EmbreeScene::version() + " (" + embree_mode_name(req.embree_mode) + ", robust)"},
          {"max_iterations", r.max_iterations},
          {"bound_reached", r.bound_reached},
          {"voxelize_encode_seconds", level.voxelize_encode_seconds},
          {"embree_build_seconds", level.embree_build_seconds}};
}

}  // namespace ssv
