#pragma once
// Cameras and lights for rendering, and the primary rays they generate. Named views are
// JSON, in units of the root cube ([0,1]^3, y up), so they fit any resolution; each
// scene may have its own, with generic ones for the rest.
#include <array>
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
// The beam pass (raytrace/shaders/beam.h): the image in tiles of kBeamTile^2 pixels,
// one ray per tile through its centre with its cap (the time past which the tile's rays
// may be farther than side / 2 voxels from it) in tmax; and the per-pixel start times
// from the per-tile ones (the CPU tracer's; the GL program reads the tile's directly).
constexpr int kBeamTile = 8;
struct BeamTiles {
  int x = 0, y = 0;
};
BeamTiles beam_tiles(int width, int height);
std::vector<SsvRay> beam_rays(const View& v, const GridSpec& g, int width, int height, float side);
std::vector<float> pixel_starts(std::span<const float> tile_starts, int width, int height);
// The same into `out` (width x height), kept across frames by the frame loops.
void pixel_starts_into(std::span<const float> tile_starts, int width, int height, std::span<float> out);
// The camera origin and light position in grid space.
std::array<float, 3> view_origin_grid(const View& v, const GridSpec& g);
std::array<float, 3> view_light_grid(const View& v, const GridSpec& g);

}  // namespace ssv
