#pragma once
// One frame: primary rays (closest hit), hard shadow rays to the point light for the
// pixels that hit, and deferred shading. The CPU and GL backends share the traversal
// and shading sources and trace identical primary rays.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "raytrace/render/camera.h"
#include "structures/structure.h"

namespace ssv {

struct RenderRequest {
  int width = 640, height = 360;
  int frames = 1;
  bool shadows = true;
  View view;
  int threads = 1;  // CPU backend
  // A start pass for primary rays: the same hits, fewer steps. The GL backend has the
  // beam (raytrace/shaders/beam.h); the CPU backend the splat (raytrace/cpu/splat.h), or
  // the beam with splat = false.
  bool beam = true;
  bool splat = true;
  // The start pass's setup, built once by a caller that renders this structure many times
  // (start_pass_setup(s, beam, splat)), or null: each render builds its own.
  std::shared_ptr<const StartPassSetup> setup;
};

struct RenderOutput {
  std::string backend, device, driver;
  std::vector<uint32_t> rgba;     // packed RGBA8, row-major, y down
  std::vector<SsvHit> hits;       // primary hits
  // Per pixel: 1 where a shadow ray was traced and reached the light unoccluded.
  std::vector<uint8_t> lit;
  std::vector<double> frame_seconds;  // per frame, by `clock`
  std::vector<double> wall_seconds;   // per frame, steady clock around the frame
  // Per frame, the process's CPU time (all threads; CPU backend only): with one thread a
  // measure of the frame's work that other processes on a shared machine barely disturb.
  std::vector<double> cpu_seconds;
  std::string clock = "steady_clock";
  uint64_t primary_rays = 0, shadow_rays = 0, hit_pixels = 0, lit_pixels = 0;
  uint64_t max_iterations = 0;    // largest loop count of any ray
  uint64_t primary_iterations = 0;  // loop counts of the primary rays, summed (empty cubes left + 1 per ray)
  // The beam pass, when on: its pyramid's finest and coarsest grids (cells per axis), and
  // the seconds taken once per structure to build it (outside the frame times; the pass
  // itself is inside them).
  bool beam = false;
  bool splat = false;  // the splat pass gave the starts (CPU backend)
  uint32_t beam_cells = 0, beam_coarsest_cells = 0;
  double beam_setup_seconds = 0;
  // The splat pass, when on: the seconds taken once per view to build the boxes of the
  // structure's nodes it fills (raytrace/cpu/splat.h; outside the frame times).
  double splat_setup_seconds = 0;
  // The nodes the splat pass visited (projected) in the last frame, all bands of rows: what
  // its cost grows with. Like the iterations it follows the bands, so the thread count.
  uint64_t splat_visits = 0;
  bool bound_reached = false;     // some ray hit the iteration bound (a bug if ever true)
};

RenderOutput render_cpu(const Structure& s, const RenderRequest& req);

// How much of a frame exercises the structure: the share of pixels whose primary ray hit,
// and the share of those hit pixels the light reaches (none without shadow rays). A view
// that mostly misses, or whose light is walled off, times little traversal work.
double hit_fraction(const RenderOutput& o);
// The beam pass of a run, for records: null when off, else its tile and sub-tile sides in
// pixels and the cells per axis of its finest and coarsest grids (records give beam_setup_seconds
// beside it, as a timing).
nlohmann::json beam_json(const RenderOutput& o);
// Which start pass ran for the primary rays: "splat", "beam" or "none".
const char* start_pass_name(const RenderOutput& o);
double lit_fraction(const RenderOutput& o);

// FNV-1a 64 of the per-pixel hit voxel buffer ((x, y, z) or a miss marker): equal hashes
// mean two backends found the same voxel for every pixel.
uint64_t hit_voxel_hash(const std::vector<SsvHit>& hits);
double median(std::vector<double> v);

}  // namespace ssv
