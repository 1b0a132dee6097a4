#include "raytrace/render/camera.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "structures/common/glsl_source.h"

namespace ssv {
namespace {

// Built-in views: "*" applies to every scene, and the procedural scenes' own entries
// live here beside their generator's names. Each shipped mesh's views are data, one file
// per scene (raytrace/views/<scene>.json, embedded in the binary by CMakeLists.txt).
// A scene's own entries come first. The generic overview is framed tightly enough that the
// procedural scenes fill at least 30 % of a 16:9 frame (the sweep refuses less).
constexpr const char* kViews = R"json({
  "*": {
    "overview": {"eye": [1.45, 1.10, 1.65], "target": [0.5, 0.42, 0.5], "fov": 30, "light": [1.6, 2.2, 0.9]},
    "front":    {"eye": [0.5, 0.45, 2.2],   "target": [0.5, 0.45, 0.5], "fov": 40, "light": [1.2, 2.0, 2.0]},
    "top":      {"eye": [0.52, 2.3, 0.55],  "target": [0.5, 0.3, 0.5],  "up": [0, 0, -1], "fov": 40, "light": [0.9, 2.5, 1.3]},
    "closeup":  {"eye": [0.95, 0.55, 1.05], "target": [0.5, 0.35, 0.5], "fov": 40, "light": [1.5, 2.0, 1.2]}
  },
  "proc:atrium": {
    "inside": {"eye": [0.3, 0.36, 0.47], "target": [0.8, 0.39, 0.55], "fov": 70, "light": [0.5, 0.5, 0.5], "interior": true}
  },
  "proc:plant": {
    "inside": {"eye": [0.22, 0.33, 0.2], "target": [0.6, 0.31, 0.6], "fov": 65, "light": [0.5, 0.9, 0.4]}
  },
  "proc:statue": {
    "overview": {"eye": [1.2, 0.8, 1.3], "target": [0.5, 0.48, 0.5], "fov": 40, "light": [1.6, 2.2, 0.9]}
  }
})json";

constexpr const char* kViewFilesDir = "raytrace/views/";

nlohmann::json parse_views(const std::string& text, const std::string& origin) {
  try {
    auto doc = nlohmann::json::parse(text);
    if (!doc.is_object()) throw UsageError(origin + ": a views document is an object of scenes");
    for (auto& [scene, views] : doc.items())
      if (!views.is_object()) throw UsageError(origin + ": the views of '" + scene + "' are not an object");
    return doc;
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(origin + " does not parse: " + e.what());
  }
}

// The built-in document and every embedded views file, as one {scene: {name: view}}.
nlohmann::json builtin_views() {
  nlohmann::json doc = parse_views(kViews, "the built-in views");
  for (const EmbeddedSource* e = kEmbeddedSources; e->path; ++e) {
    const std::string path = e->path;
    if (path.rfind(kViewFilesDir, 0) != 0) continue;
    const nlohmann::json file = parse_views(e->text, path);
    for (auto& [scene, views] : file.items()) {
      if (doc.contains(scene)) throw UsageError(path + ": the views of '" + scene + "' are defined twice");
      doc[scene] = views;
    }
  }
  return doc;
}

nlohmann::json views_doc(const std::string& views_json) {
  if (!views_json.empty()) return parse_views(views_json, "views JSON");
  static const nlohmann::json doc = builtin_views();
  return doc;
}

// Where a scene's views are looked up, in order: the scene spec itself, then the folder
// its mesh ships in (meshes/<scene>/<file>), so a mesh found by a path relative to the
// data root, an absolute one or under another compression gets the same views; then "*".
std::vector<std::string> scene_keys(const std::string& scene) {
  std::vector<std::string> keys;
  if (!scene.empty()) keys.push_back(scene);
  const std::string dir = std::filesystem::path(scene).parent_path().filename().string();
  if (!dir.empty() && dir != scene) keys.push_back(dir);
  keys.push_back("*");
  return keys;
}

std::array<double, 3> vec3(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

std::array<double, 3> world(const GridSpec& g, const std::array<double, 3>& u) {
  return {g.origin[0] + u[0] * g.size, g.origin[1] + u[1] * g.size, g.origin[2] + u[2] * g.size};
}

}  // namespace

std::vector<std::string> view_names(const std::string& scene, const std::string& views_json) {
  const auto doc = views_doc(views_json);
  std::vector<std::string> names;
  for (const std::string& key : scene_keys(scene))
    if (doc.contains(key))
      for (auto& [k, v] : doc[key].items())
        if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  return names;
}

std::vector<std::string> own_view_names(const std::string& scene, const std::string& views_json) {
  const auto doc = views_doc(views_json);
  std::vector<std::string> names;
  for (const std::string& key : scene_keys(scene))
    if (key != "*" && doc.contains(key))
      for (auto& [k, v] : doc[key].items())
        if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  return names;
}

View named_view(const std::string& scene, const std::string& name, const std::string& views_json) {
  const auto doc = views_doc(views_json);
  for (const std::string& key : scene_keys(scene)) {
    if (!doc.contains(key) || !doc[key].contains(name)) continue;
    const auto& j = doc[key][name];
    const std::string what = "view '" + name + "' of '" + key + "'";
    // A misspelt key would otherwise silently fall back to a default.
    for (auto& [k, v] : j.items())
      if (k != "eye" && k != "target" && k != "up" && k != "fov" && k != "light" && k != "interior" && k != "note")
        throw UsageError(what + ": unknown field '" + k + "' (eye, target, up, fov, light, interior, note)");
    try {
      View v;
      v.name = name;
      v.eye = vec3(j.at("eye"));
      v.target = vec3(j.at("target"));
      if (j.contains("up")) v.up = vec3(j["up"]);
      v.fov_y_deg = j.value("fov", 50.0);
      v.light = j.contains("light") ? vec3(j["light"]) : v.eye;
      v.interior = j.value("interior", false);
      return v;
    } catch (const nlohmann::json::exception& e) {
      throw UsageError(what + ": " + e.what());
    }
  }
  std::string known;
  for (const auto& n : view_names(scene, views_json)) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("no view named '" + name + "' for " + (scene.empty() ? "this scene" : scene) + " (known: " + known + ")");
}

View orbit_view(double yaw_deg, double pitch_deg, double distance) {
  const double y = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180;
  View v;
  v.name = "orbit";
  v.target = {0.5, 0.5, 0.5};
  v.eye = {0.5 + distance * std::cos(p) * std::sin(y), 0.5 + distance * std::sin(p), 0.5 + distance * std::cos(p) * std::cos(y)};
  v.light = {0.5 + 1.5 * std::cos(p + 0.6) * std::sin(y + 0.7), 0.5 + 1.5 * std::sin(p + 0.6), 0.5 + 1.5 * std::cos(p + 0.6) * std::cos(y + 0.7)};
  return v;
}

std::array<float, 3> view_origin_grid(const View& v, const GridSpec& g) {
  const double k = double(g.resolution());
  return {float(v.eye[0] * k), float(v.eye[1] * k), float(v.eye[2] * k)};
}

std::array<float, 3> view_light_grid(const View& v, const GridSpec& g) {
  const double k = double(g.resolution());
  return {float(v.light[0] * k), float(v.light[1] * k), float(v.light[2] * k)};
}

namespace {

// The camera's frame in world space: forward f, right r, up u (unit), and the half
// extents of the image plane at distance 1.
struct CameraBasis {
  std::array<double, 3> eye{};
  double f[3], r[3], u[3];
  double th = 0, aspect = 1;
  // Pixel (x, y)'s ray direction is f + sx(x) r + sy(y) u.
  double sx(double x, int width) const { return (2 * (x + 0.5) / width - 1) * th * aspect; }
  double sy(double y, int height) const { return (1 - 2 * (y + 0.5) / height) * th; }
  void dir(double sxv, double syv, double* d) const {
    for (int a = 0; a < 3; ++a) d[a] = f[a] + sxv * r[a] + syv * u[a];
  }
};

CameraBasis camera_basis(const View& v, const GridSpec& g, int width, int height) {
  if (width <= 0 || height <= 0) throw UsageError("image size must be positive");
  CameraBasis c;
  c.eye = world(g, v.eye);
  const auto target = world(g, v.target);
  auto normalize = [](double* x) {
    const double l = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    if (!(l > 0)) throw UsageError("degenerate camera (eye equals target, or up parallel to the view)");
    for (int a = 0; a < 3; ++a) x[a] /= l;
  };
  for (int a = 0; a < 3; ++a) c.f[a] = target[a] - c.eye[a];
  normalize(c.f);
  c.r[0] = c.f[1] * v.up[2] - c.f[2] * v.up[1];
  c.r[1] = c.f[2] * v.up[0] - c.f[0] * v.up[2];
  c.r[2] = c.f[0] * v.up[1] - c.f[1] * v.up[0];
  normalize(c.r);
  c.u[0] = c.r[1] * c.f[2] - c.r[2] * c.f[1];
  c.u[1] = c.r[2] * c.f[0] - c.r[0] * c.f[2];
  c.u[2] = c.r[0] * c.f[1] - c.r[1] * c.f[0];
  c.th = std::tan(v.fov_y_deg * M_PI / 360);
  c.aspect = double(width) / height;
  return c;
}

}  // namespace

std::vector<SsvRay> primary_rays(const View& v, const GridSpec& g, int width, int height) {
  const CameraBasis c = camera_basis(v, g, width, height);
  std::vector<SsvRay> rays(size_t(width) * size_t(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double d[3];
      c.dir(c.sx(x, width), c.sy(y, height), d);
      rays[size_t(y) * size_t(width) + size_t(x)] = make_grid_ray(g, c.eye.data(), d, std::numeric_limits<double>::infinity());
    }
  return rays;
}

SplatCamera splat_camera(const View& v, const GridSpec& g, int width, int height) {
  const CameraBasis c = camera_basis(v, g, width, height);
  const double k = double(g.resolution()) / g.size;
  SplatCamera s;
  for (int a = 0; a < 3; ++a) {
    s.eye[a] = (c.eye[a] - g.origin[a]) * k;
    s.f[a] = c.f[a], s.r[a] = c.r[a], s.u[a] = c.u[a];
  }
  s.th = c.th, s.aspect = c.aspect;
  s.width = width, s.height = height;
  return s;
}

StartPassSetup start_pass_setup(const Structure& s, bool start_pass, bool splat) {
  StartPassSetup out;
  if (!start_pass) return out;
  const auto t0 = std::chrono::steady_clock::now();
  out.structure = &s;
  out.splat = splat;
  if (splat)
    out.boxes = splat_boxes_of(s);
  else
    out.beam = std::make_shared<const BeamGrid>(ssv::beam_grid(s));
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PrimaryTrace::PrimaryTrace(const Structure& s, const View& v, int width, int height, int threads, bool start_pass,
                           bool splat, const StartPassSetup* setup)
    : width_(width), height_(height), threads_(threads), beam_on_(start_pass && !splat), splat_(start_pass && splat) {
  if (setup && start_pass && (setup->structure != &s || setup->splat != splat))
    throw UsageError("PrimaryTrace: a start pass setup of another structure or pass");
  setup_ = setup && start_pass ? *setup : start_pass_setup(s, start_pass, splat);
  const GridSpec& g = s.info().grid;
  if (splat_) {
    splats_ = SplatPass(splat_camera(v, g, width, height), threads);
    splats_.prepare(s, setup_.boxes);
    splats_.set_fixed_rays(true);
  }
  if (beam_on_) tile_rays_ = beam_rays(v, g, width, height, setup_.beam->side);
  if (start_pass) starts_.resize(size_t(width) * size_t(height));
}

void PrimaryTrace::trace_into(const Structure& s, std::span<const SsvRay> rays, std::span<SsvHit> out) {
  if (splat_) splats_.starts_into(s, rays, starts_);
  if (beam_on_) beam_pixel_starts_into(*setup_.beam, tile_rays_, width_, height_, threads_, starts_);
  trace_rays_into(s, rays, threads_, starts_, out);
}

BeamTiles beam_tiles(int width, int height, int tile) {
  return {(width + tile - 1) / tile, (height + tile - 1) / tile};
}

namespace {

std::vector<SsvRay> tile_rays(const CameraBasis& c, const GridSpec& g, int width, int height, float side, int tile) {
  const BeamTiles tiles = beam_tiles(width, height, tile);
  const double k = double(g.resolution()) / g.size;
  std::vector<SsvRay> rays(size_t(tiles.x) * size_t(tiles.y));
  for (int ty = 0; ty < tiles.y; ++ty)
    for (int tx = 0; tx < tiles.x; ++tx) {
      const int x0 = tx * tile, x1 = std::min(width, x0 + tile) - 1;
      const int y0 = ty * tile, y1 = std::min(height, y0 + tile) - 1;
      double dc[3];
      c.dir(0.5 * (c.sx(x0, width) + c.sx(x1, width)), 0.5 * (c.sy(y0, height) + c.sy(y1, height)), dc);
      // The tile's rays are in the rectangle of its four corner pixels' rays: the
      // largest L-inf distance from the centre direction is at one of those corners.
      double delta = 0, dmax = 0;
      for (int cx : {x0, x1})
        for (int cy : {y0, y1}) {
          double d[3];
          c.dir(c.sx(cx, width), c.sy(cy, height), d);
          for (int a = 0; a < 3; ++a) {
            delta = std::max(delta, std::fabs(d[a] - dc[a]) * k);
            dmax = std::max(dmax, std::fabs(d[a]) * k);
          }
        }
      // Float rounding of every ray's direction moves it by at most 2^-24 of a component.
      delta = delta * 1.001 + dmax * 0x1p-20;
      const double cap = delta > 0 ? 0.5 * double(side) / delta : std::numeric_limits<double>::infinity();
      rays[size_t(ty) * size_t(tiles.x) + size_t(tx)] = make_grid_ray(g, c.eye.data(), dc, cap);
    }
  return rays;
}

}  // namespace

BeamRays beam_rays(const View& v, const GridSpec& g, int width, int height, float side) {
  const CameraBasis c = camera_basis(v, g, width, height);
  return {tile_rays(c, g, width, height, side, kBeamTile), tile_rays(c, g, width, height, side, kBeamSubTile)};
}

void beam_pixel_starts_into(const BeamGrid& g, const BeamRays& r, int width, int height, int threads, std::span<float> out) {
  const BeamTiles t = beam_tiles(width, height, kBeamTile), u = beam_tiles(width, height, kBeamSubTile);
  if (r.tiles.size() != size_t(t.x) * size_t(t.y) || r.subtiles.size() != size_t(u.x) * size_t(u.y))
    throw UsageError("beam_pixel_starts: beam rays of another image size");
  if (out.size() != size_t(width) * size_t(height)) throw UsageError("beam_pixel_starts: one start per pixel");
  const std::vector<float> first = beam_starts(g, r.tiles, threads);
  constexpr int k = kBeamTile / kBeamSubTile;
  std::vector<float> from(r.subtiles.size());
  for (int y = 0; y < u.y; ++y)
    for (int x = 0; x < u.x; ++x) from[size_t(y) * size_t(u.x) + size_t(x)] = first[size_t(y / k) * size_t(t.x) + size_t(x / k)];
  const std::vector<float> second = beam_starts(g, r.subtiles, threads, from.data());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      out[size_t(y) * size_t(width) + size_t(x)] = second[size_t(y / kBeamSubTile) * size_t(u.x) + size_t(x / kBeamSubTile)];
}

}  // namespace ssv
