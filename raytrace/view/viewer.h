#pragma once
// The window-independent part of `ssvdag view`: the interactive camera (orbit and fly)
// that turns mouse and keyboard input into a View, and the naming of structure files.
// No windowing here (the GLFW window lives in cmd/cmd_view.cpp), so the library stays
// headless and this logic is testable without a display.
#include <array>
#include <filesystem>
#include <string>

#include "raytrace/render/camera.h"
#include "structures/structure.h"

namespace ssv::view {

// Orbit: the eye circles a target at some distance (yaw and pitch as in orbit_view: the
// eye sits at target + distance * (cos p sin y, sin p, cos p cos y)); dragging turns it,
// the wheel zooms. Fly: the eye moves (WASD, up/down) and the mouse turns the view about
// the eye. The light stays where the last named view put it, in root-cube units. All
// positions are in root-cube units ([0,1]^3, y up), so one camera fits every structure.
class CameraController {
 public:
  static constexpr double kDegreesPerPixel = 0.25;  // drag and mouse-look sensitivity
  static constexpr double kMaxPitch = 89.0;         // keeps the view off the up axis
  static constexpr double kZoomPerStep = 0.88;      // distance factor per wheel step
  static constexpr double kMinDistance = 0.02, kMaxDistance = 50.0;

  explicit CameraController(const View& start = orbit_view(30, 25, 1.6));

  // Jumps to v exactly (its up vector included, so a named view looks exactly as
  // `ssvdag render --camera` renders it); the next drag or move continues from it.
  void set_view(const View& v);
  const View& view() const { return view_; }

  bool fly() const { return fly_; }
  void set_fly(bool on) { fly_ = on; }
  void toggle_fly() { fly_ = !fly_; }

  // Mouse motion by (dx, dy) pixels (y down). Orbit: turns the eye around the target,
  // as if dragging the scene; fly: turns the view about the eye.
  void drag(double dx, double dy);
  // Wheel steps (positive: away from the user). Orbit: moves the eye toward the target
  // (kZoomPerStep per step); fly: multiplies the flying speed by 1.25 per step.
  void zoom(double steps);
  // Fly: moves the eye for dt seconds along the view (forward), its right vector (right)
  // and the world up (up), each in [-1, 1]; fast multiplies the speed by 4. Orbit: moves
  // the target and the eye together the same way (a pan).
  void move(double forward, double right, double up, double dt, bool fast = false);

  double yaw() const { return yaw_; }
  double pitch() const { return pitch_; }
  double distance() const { return distance_; }
  double speed() const { return speed_; }  // fly speed, root-cube units per second

 private:
  void from_view();  // yaw, pitch, distance from view_
  void to_view();    // view_ from the target, yaw, pitch, distance
  std::array<double, 3> offset() const;  // unit vector from the target to the eye

  View view_;
  double yaw_ = 0, pitch_ = 0, distance_ = 1;
  double speed_ = 0.3;
  bool fly_ = false;
};

// The scene a structure file was built from ("proc:plant", a mesh path), from the
// build.json next to it; empty when there is none or it does not say.
std::string scene_of(const std::filesystem::path& structure_file);

// A short name for the window title: "<parent dir>/<file name>".
std::string structure_label(const std::filesystem::path& structure_file);

// 8-bit RGB (for write_png) from packed RGBA8 (R in the low byte).
std::vector<std::uint8_t> rgba_to_rgb(const std::vector<std::uint32_t>& rgba);

}  // namespace ssv::view
