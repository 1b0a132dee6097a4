#pragma once
// Accuracy of the voxel tracer against the exact triangle mesh: the same primary rays
// (primary_rays) traced through a structure by the C++ tracer and through the mesh by
// Embree, compared pixel by pixel for hit/miss agreement and depth, and both timed.
//
// Depth errors are distances along the ray, t * |d| with d in grid units, so they are in
// voxel units; dividing by the mesh bounding-box diagonal (in grid units) gives
// scene-diagonal units, comparable across resolutions. The voxel surface is conservative
// (every voxel touching a triangle is set), so the voxel hit is usually slightly before
// the mesh hit: the signed error t_voxel - t_mesh is mostly negative.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "builders/mesh/triangle_soup.h"
#include "raytrace/accuracy/embree_scene.h"
#include "raytrace/render/camera.h"
#include "structures/structure.h"

namespace ssv {

struct DepthErrorStats {
  double mean = 0;         // mean |t_voxel - t_mesh| |d|
  double signed_mean = 0;  // mean (t_voxel - t_mesh) |d|: negative when voxels are hit first
  double median = 0;
  double p99 = 0;          // nearest-rank 99th percentile of the absolute error
  double max = 0;
};

// Where a depth error comes from, given the normal n (unit) of the mesh triangle the ray
// hits. A conservative voxel set holds every voxel the triangle touches, and such a voxel
// lies within |n|_1 voxels of the triangle's plane (|n.(c - p)| <= |n|_1 / 2 for its
// centre c), so a voxel hit caused by that surface is at most |n|_1 / |n.d| voxels before
// the mesh hit (d: the unit ray direction): the planar bound. An error past it means the
// first voxel was set by other geometry (a neighbouring surface nearer than a voxel, an
// edge, a thin gap closed by the voxels, a degenerate triangle Embree cannot hit): an
// error of the scene's geometry, fixed in scene units, so it grows with the resolution
// in voxel units.
struct BoundSplit {
  uint64_t within = 0, beyond = 0;  // pixels hit by both tracers, with a normal
  DepthErrorStats within_voxels, beyond_voxels, bound_voxels;  // the bound itself too
  DepthErrorStats beyond_diagonal;
  double beyond_share() const { return within + beyond ? double(beyond) / double(within + beyond) : 0.0; }
  // Share of the summed absolute error that the pixels past the bound carry.
  double beyond_error_share = 0;
};

struct HitComparison {
  uint64_t pixels = 0, both_hit = 0, both_miss = 0, voxel_only = 0, mesh_only = 0;
  DepthErrorStats voxels;    // in voxel units
  DepthErrorStats diagonal;  // in units of the mesh bounding-box diagonal
  BoundSplit bound;          // empty unless compare_hits was given normals
  double diagonal_voxels = 0;  // that diagonal, in voxel units
  // Share of pixels where both hit or both miss.
  double agreement() const { return pixels ? double(both_hit + both_miss) / double(pixels) : 0.0; }
};

// Compares the voxel hits with the mesh hit parameters (+inf: miss) of the same rays.
// mesh_normal (optional, same size): the unit normal of each mesh hit, for BoundSplit.
HitComparison compare_hits(std::span<const SsvRay> rays, std::span<const SsvHit> voxel, std::span<const float> mesh_t,
                           double diagonal_voxels, std::span<const std::array<float, 3>> mesh_normal = {});

// The mesh bounding-box diagonal in the grid's voxel units.
double mesh_diagonal_voxels(const TriangleSoup& soup, const GridSpec& grid);

struct AccuracyRequest {
  View view;
  int width = 320, height = 200;
  int frames = 5;   // each tracer traces every ray this many times; times are medians
  int threads = 1;
  EmbreeMode embree_mode = EmbreeMode::kSingle;
  // The voxel tracer's beam pass for these primary rays (raytrace/shaders/beam.h), timed
  // with it; Embree traces the same rays from their origin.
  bool beam = true;
  // With the beam on: the splat pass (raytrace/cpu/splat.h) instead of the beam.
  bool splat = true;
  // When set, one CSV row per pixel (voxel and mesh t, mesh normal and hit point) is
  // written there, atomically (raytrace/accuracy/accuracy_hits.py reads it).
  std::string hits_csv;
};

struct AccuracyResult {
  HitComparison cmp;
  std::vector<double> voxel_frame_seconds, mesh_frame_seconds;  // steady clock per frame
  double voxel_seconds = 0, mesh_seconds = 0;                   // medians
  uint64_t rays = 0;
  uint64_t max_iterations = 0;   // voxel tracer, largest loop count of any ray
  bool bound_reached = false;    // voxel tracer hit its iteration bound (a bug if ever true)
  std::string start_pass;        // the voxel tracer's start pass: "splat", "beam" or "none"
  double splat_setup_seconds = 0;  // the splat's node boxes, built before the frames
  double voxel_rays_per_second() const { return voxel_seconds > 0 ? double(rays) / voxel_seconds : 0.0; }
  double mesh_rays_per_second() const { return mesh_seconds > 0 ? double(rays) / mesh_seconds : 0.0; }
  // Voxel trace time over Embree trace time (> 1: the voxel tracer is slower).
  double time_ratio() const { return mesh_seconds > 0 ? voxel_seconds / mesh_seconds : 0.0; }
};

// Traces the request's primary rays through s (trace_rays) and through mesh (which must
// be in s's grid space), frames times each, interleaved, and compares the last frame's
// hits. diagonal_voxels: mesh_diagonal_voxels of the soup the mesh was built from.
AccuracyResult measure_accuracy(const Structure& s, const EmbreeScene& mesh, double diagonal_voxels,
                                const AccuracyRequest& req);

// One level of a sweep: the scene voxelized at `levels` and encoded as `format` in
// memory, its Embree scene in that grid, and the measurement. build_threads: voxelizer
// and Embree BVH build threads.
struct AccuracyLevel {
  int levels = 0;
  StructureInfo structure;
  double voxelize_encode_seconds = 0, embree_build_seconds = 0;
  AccuracyResult result;
};
AccuracyLevel run_accuracy_level(const TriangleSoup& soup, int levels, Format format, const AccuracyRequest& req,
                                 int build_threads);

// The record of one level: every figure above plus scene, camera and image size.
nlohmann::json accuracy_json(const std::string& scene, const AccuracyLevel& level, const AccuracyRequest& req);

}  // namespace ssv
