#pragma once
// Cameras and lights for rendering, and the primary rays they generate. Named views are
// JSON, in units of the root cube ([0,1]^3, y up), so they fit any resolution; each
// scene may have its own, with generic ones for the rest.
#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/grid.h"
#include "raytrace/cpu/cpu_tracer.h"

namespace ssv {

struct View {
  std::string name;
  std::array<double, 3> eye{}, target{}, up{0, 1, 0};  // root-cube units
  double fov_y_deg = 50;
  std::array<double, 3> light{};                       // point light, root-cube units
  bool interior = false;  // seen from inside the building: its light is inside too
};

// A views document is {scene: {name: {"eye", "target", "up", "fov", "light", "interior",
// "note"}}}. The built-in one holds generic views ("*") and the procedural scenes' own;
// each shipped mesh has its own file, raytrace/views/<scene>.json, keyed by the folder it
// ships in (conference, crytek-sponza, ...), compiled into the binary.
//
// The named view `name` for a scene spec (e.g. "proc:plant" or
// "conference/conference.obj.gz"), from the built-in views or from views_json when given
// (which then replaces them). Throws UsageError listing the known names.
View named_view(const std::string& scene, const std::string& name, const std::string& views_json = {});
// Every view name the scene can use (its own first, then the generic ones), and only the
// ones it defines itself.
std::vector<std::string> view_names(const std::string& scene, const std::string& views_json = {});
std::vector<std::string> own_view_names(const std::string& scene, const std::string& views_json = {});
// An orbit around the cube centre: yaw and pitch in degrees, distance in cube sides.
View orbit_view(double yaw_deg, double pitch_deg, double distance);

// One primary ray per pixel (row-major, y down), in grid space, reciprocals computed
// here once so every backend traces bit-identical rays.
std::vector<SsvRay> primary_rays(const View& v, const GridSpec& g, int width, int height);
// The beam pass (raytrace/shaders/beam.h) in two rounds: the image in tiles of
// kBeamTile^2 pixels, then each tile in sub-tiles of kBeamSubTile^2 pixels whose walks
// start at their tile's start (a sub-tile's rays are some of its tile's). One ray per tile
// or sub-tile through its centre, with its cap at the beam's finest level (the time past
// which its rays may be farther than side / 2 voxels from it) in tmax.
constexpr int kBeamTile = 8;
constexpr int kBeamSubTile = 4;
static_assert(kBeamTile % kBeamSubTile == 0);
struct BeamTiles {
  int x = 0, y = 0;
};
BeamTiles beam_tiles(int width, int height, int tile);
struct BeamRays {
  std::vector<SsvRay> tiles, subtiles;
};
BeamRays beam_rays(const View& v, const GridSpec& g, int width, int height, float side);
// Both rounds on the CPU tracer's threads, and every pixel's start (its sub-tile's) into
// `out` (width x height, kept across frames by the frame loops).
void beam_pixel_starts_into(const BeamGrid& g, const BeamRays& r, int width, int height, int threads, std::span<float> out);
// The camera of primary_rays as the splat pass (raytrace/cpu/splat.h) projects with.
SplatCamera splat_camera(const View& v, const GridSpec& g, int width, int height);
// What a start pass builds from the structure alone, before any frame and for any view:
// the splat's node boxes, or the beam's pyramid. A caller that renders one structure many
// times (the sweep's interleaved rounds, one render a frame) builds it once and hands it
// to each render, so that neither the frames nor their CPU time pay for it again.
struct StartPassSetup {
  const Structure* structure = nullptr;     // what it was built from
  bool splat = false;                       // else the beam's
  std::shared_ptr<const SplatBoxes> boxes;  // splat
  std::shared_ptr<const BeamGrid> beam;     // beam
  double seconds = 0;                       // the build's time (steady clock)
};
// The setup of the pass that PrimaryTrace(s, ..., start_pass, splat) runs; empty (no
// structure) when start_pass is false.
StartPassSetup start_pass_setup(const Structure& s, bool start_pass, bool splat);
// A view's primary rays traced frame after frame from one start pass, chosen once
// (render_cpu and accuracy): the splat when `splat`, else the beam, or none when
// `start_pass` is false; with `setup` (start_pass_setup of the same structure and pass)
// the pass uses it, else it builds its own, timed apart.
class PrimaryTrace {
 public:
  PrimaryTrace(const Structure& s, const View& v, int width, int height, int threads, bool start_pass, bool splat,
               const StartPassSetup* setup = nullptr);
  // One frame: the pass's starts, then the walk of every ray. `rays` are primary_rays(v,
  // ...) of the view and size given at construction, the same at every frame: the splat
  // keeps what it reads of them (SplatPass::set_fixed_rays) from the first frame on.
  void trace_into(const Structure& s, std::span<const SsvRay> rays, std::span<SsvHit> out);
  bool splat() const { return splat_; }
  bool beam() const { return beam_on_; }
  const char* start_pass_name() const { return splat_ ? "splat" : beam_on_ ? "beam" : "none"; }
  const BeamGrid& beam_grid() const { return *setup_.beam; }
  double beam_setup_seconds() const { return beam_on_ ? setup_.seconds : 0.0; }
  double splat_setup_seconds() const { return splat_ ? setup_.seconds : 0.0; }  // its node boxes
  uint64_t splat_visits() const { return splat_ ? splats_.visits() : 0; }  // the last frame's (SplatPass::visits)

 private:
  int width_, height_, threads_;
  bool beam_on_, splat_;
  SplatPass splats_;
  StartPassSetup setup_;
  BeamRays tile_rays_;
  std::vector<float> starts_;  // kept across frames
};
// The camera origin and light position in grid space.
std::array<float, 3> view_origin_grid(const View& v, const GridSpec& g);
std::array<float, 3> view_light_grid(const View& v, const GridSpec& g);

}  // namespace ssv
