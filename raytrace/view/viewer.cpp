#include "raytrace/view/viewer.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"

namespace ssv::view {
namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180; }
double deg(double rad) { return rad * 180 / kPi; }

}  // namespace

CameraController::CameraController(const View& start) { set_view(start); }

void CameraController::set_view(const View& v) {
  view_ = v;
  from_view();
}

void CameraController::from_view() {
  std::array<double, 3> o;
  for (int a = 0; a < 3; ++a) o[a] = view_.eye[a] - view_.target[a];
  const double d = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
  if (!(d > 1e-9)) {
    distance_ = 1;
    yaw_ = pitch_ = 0;
    return;
  }
  distance_ = d;
  pitch_ = std::clamp(deg(std::asin(std::clamp(o[1] / d, -1.0, 1.0))), -kMaxPitch, kMaxPitch);
  yaw_ = deg(std::atan2(o[0], o[2]));
}

std::array<double, 3> CameraController::offset() const {
  const double y = rad(yaw_), p = rad(pitch_);
  return {std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y)};
}

void CameraController::to_view() {
  const auto o = offset();
  if (fly_)  // the eye is the pivot
    for (int a = 0; a < 3; ++a) view_.target[a] = view_.eye[a] - distance_ * o[a];
  else
    for (int a = 0; a < 3; ++a) view_.eye[a] = view_.target[a] + distance_ * o[a];
  view_.up = {0, 1, 0};
  view_.name = fly_ ? "fly" : "orbit";
}

void CameraController::drag(double dx, double dy) {
  // Orbit: dragging right swings the eye left around the target (the scene turns with
  // the mouse), dragging down lifts the eye. Fly: right turns right, down looks down.
  // Both come out as the same change of yaw and pitch of the target-to-eye offset.
  yaw_ = std::remainder(yaw_ - dx * kDegreesPerPixel, 360.0);
  pitch_ = std::clamp(pitch_ + dy * kDegreesPerPixel, -kMaxPitch, kMaxPitch);
  to_view();
}

void CameraController::zoom(double steps) {
  if (fly_) {
    speed_ = std::clamp(speed_ * std::pow(1.25, steps), 0.005, 20.0);
    return;
  }
  distance_ = std::clamp(distance_ * std::pow(kZoomPerStep, steps), kMinDistance, kMaxDistance);
  to_view();
}

void CameraController::move(double forward, double right, double up, double dt, bool fast) {
  if (forward == 0 && right == 0 && up == 0) return;
  const auto o = offset();
  const std::array<double, 3> f{-o[0], -o[1], -o[2]};
  // right = f x (0, 1, 0), never zero since |pitch| <= kMaxPitch.
  std::array<double, 3> r{-f[2], 0, f[0]};
  const double rl = std::hypot(r[0], r[2]);
  r[0] /= rl;
  r[2] /= rl;
  // Orbit pans at half the distance per second, so it feels the same at any zoom.
  const double step = (fly_ ? speed_ : 0.5 * distance_) * dt * (fast ? 4 : 1);
  for (int a = 0; a < 3; ++a) {
    const double d = step * (forward * f[a] + right * r[a] + (a == 1 ? up : 0));
    view_.eye[a] += d;
    view_.target[a] += d;
  }
  to_view();
}

std::string scene_of(const std::filesystem::path& file) {
  const auto rec = file.parent_path() / "build.json";
  std::error_code ec;
  if (!std::filesystem::exists(rec, ec)) return {};
  try {
    return nlohmann::json::parse(read_file(rec)).at("input").value("spec", "");
  } catch (const std::exception&) {
    return {};
  }
}

std::string structure_label(const std::filesystem::path& file) {
  const auto parent = file.parent_path().filename();
  return parent.empty() ? file.filename().string() : (parent / file.filename()).string();
}

std::vector<std::uint8_t> rgba_to_rgb(const std::vector<std::uint32_t>& rgba) {
  std::vector<std::uint8_t> rgb(rgba.size() * 3);
  for (size_t i = 0; i < rgba.size(); ++i)
    for (int k = 0; k < 3; ++k) rgb[3 * i + size_t(k)] = std::uint8_t(rgba[i] >> (8 * k));
  return rgb;
}

}  // namespace ssv::view
