#include "raytrace/render/camera.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/errors.h"

namespace ssv {
namespace {

// Built-in views. "*" applies to every scene; a scene's own entries come first.
constexpr const char* kViews = R"json({
  "*": {
    "overview": {"eye": [1.45, 1.10, 1.65], "target": [0.5, 0.42, 0.5], "fov": 45, "light": [1.6, 2.2, 0.9]},
    "front":    {"eye": [0.5, 0.45, 2.2],   "target": [0.5, 0.45, 0.5], "fov": 40, "light": [1.2, 2.0, 2.0]},
    "top":      {"eye": [0.52, 2.3, 0.55],  "target": [0.5, 0.3, 0.5],  "up": [0, 0, -1], "fov": 40, "light": [0.9, 2.5, 1.3]},
    "closeup":  {"eye": [0.95, 0.55, 1.05], "target": [0.5, 0.35, 0.5], "fov": 40, "light": [1.5, 2.0, 1.2]}
  },
  "proc:atrium": {
    "inside": {"eye": [0.3, 0.36, 0.47], "target": [0.8, 0.39, 0.55], "fov": 70, "light": [0.5, 0.5, 0.5]}
  },
  "proc:plant": {
    "inside": {"eye": [0.22, 0.33, 0.2], "target": [0.6, 0.31, 0.6], "fov": 65, "light": [0.5, 0.9, 0.4]}
  }
})json";

nlohmann::json views_doc(const std::string& views_json) {
  try {
    return nlohmann::json::parse(views_json.empty() ? std::string(kViews) : views_json);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(std::string("views JSON does not parse: ") + e.what());
  }
}

std::array<double, 3> vec3(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

std::array<double, 3> world(const GridSpec& g, const std::array<double, 3>& u) {
  return {g.origin[0] + u[0] * g.size, g.origin[1] + u[1] * g.size, g.origin[2] + u[2] * g.size};
}

}  // namespace

std::vector<std::string> view_names(const std::string& scene, const std::string& views_json) {
  const auto doc = views_doc(views_json);
  std::vector<std::string> names;
  for (const std::string& key : {scene, std::string("*")})
    if (doc.contains(key))
      for (auto& [k, v] : doc[key].items()) names.push_back(k);
  return names;
}

View named_view(const std::string& scene, const std::string& name, const std::string& views_json) {
  const auto doc = views_doc(views_json);
  for (const std::string& key : {scene, std::string("*")}) {
    if (!doc.contains(key) || !doc[key].contains(name)) continue;
    const auto& j = doc[key][name];
    View v;
    v.name = name;
    v.eye = vec3(j.at("eye"));
    v.target = vec3(j.at("target"));
    if (j.contains("up")) v.up = vec3(j["up"]);
    v.fov_y_deg = j.value("fov", 50.0);
    v.light = j.contains("light") ? vec3(j["light"]) : v.eye;
    return v;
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

std::vector<SsvRay> primary_rays(const View& v, const GridSpec& g, int width, int height) {
  if (width <= 0 || height <= 0) throw UsageError("image size must be positive");
  const auto eye = world(g, v.eye), target = world(g, v.target);
  double f[3], r[3], u[3];
  for (int a = 0; a < 3; ++a) f[a] = target[a] - eye[a];
  auto normalize = [](double* x) {
    const double l = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    if (!(l > 0)) throw UsageError("degenerate camera (eye equals target, or up parallel to the view)");
    for (int a = 0; a < 3; ++a) x[a] /= l;
  };
  normalize(f);
  r[0] = f[1] * v.up[2] - f[2] * v.up[1];
  r[1] = f[2] * v.up[0] - f[0] * v.up[2];
  r[2] = f[0] * v.up[1] - f[1] * v.up[0];
  normalize(r);
  u[0] = r[1] * f[2] - r[2] * f[1];
  u[1] = r[2] * f[0] - r[0] * f[2];
  u[2] = r[0] * f[1] - r[1] * f[0];
  const double th = std::tan(v.fov_y_deg * M_PI / 360), aspect = double(width) / height;
  std::vector<SsvRay> rays(size_t(width) * size_t(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double sx = (2 * (x + 0.5) / width - 1) * th * aspect, sy = (1 - 2 * (y + 0.5) / height) * th;
      double d[3];
      for (int a = 0; a < 3; ++a) d[a] = f[a] + sx * r[a] + sy * u[a];
      rays[size_t(y) * size_t(width) + size_t(x)] = make_grid_ray(g, eye.data(), d, std::numeric_limits<double>::infinity());
    }
  return rays;
}

}  // namespace ssv
