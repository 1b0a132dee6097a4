// `ssvdag view`: the camera controller on its own, and the real executable in a window
// under Xvfb (Mesa llvmpipe through EGL on X11), whose screenshot must be the very image
// `ssvdag render --backend gl` writes for the same view: same programs, same rays.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "tests/test_exe.h"
#include "common/grid.h"
#include "raytrace/render/camera.h"
#include "raytrace/view/viewer.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// CameraController

double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

std::array<double, 3> unit_dir(const View& v) {  // eye to target
  const double d = dist(v.eye, v.target);
  return {(v.target[0] - v.eye[0]) / d, (v.target[1] - v.eye[1]) / d, (v.target[2] - v.eye[2]) / d};
}

TEST(ViewCamera, NamedViewIsKeptExactlyUntilTheUserMoves) {
  const View top = named_view("proc:plant", "top");
  view::CameraController c;
  c.set_view(top);
  EXPECT_EQ(c.view().eye, top.eye);
  EXPECT_EQ(c.view().target, top.target);
  EXPECT_EQ(c.view().up, top.up);  // (0, 0, -1): the image equals `render --camera top`
  EXPECT_EQ(c.view().name, "top");
  EXPECT_NEAR(c.distance(), dist(top.eye, top.target), 1e-12);
}

TEST(ViewCamera, OrbitDragTurnsAroundTheTargetAtTheSameDistance) {
  const View start = named_view("proc:plant", "overview");
  view::CameraController c(start);
  const double d0 = c.distance(), yaw0 = c.yaw(), pitch0 = c.pitch();
  c.drag(40, 0);  // right: the eye swings left (yaw decreases)
  EXPECT_NEAR(c.yaw(), yaw0 - 40 * view::CameraController::kDegreesPerPixel, 1e-9);
  c.drag(0, 20);  // down: the eye rises
  EXPECT_NEAR(c.pitch(), pitch0 + 20 * view::CameraController::kDegreesPerPixel, 1e-9);
  EXPECT_EQ(c.view().target, start.target);
  EXPECT_NEAR(dist(c.view().eye, c.view().target), d0, 1e-12);
  EXPECT_EQ(c.view().light, start.light);  // the light stays in the scene
  EXPECT_EQ(c.view().name, "orbit");
  // Far past the pole: the pitch is clamped and the camera stays valid.
  c.drag(0, 1e6);
  EXPECT_DOUBLE_EQ(c.pitch(), view::CameraController::kMaxPitch);
  EXPECT_NO_THROW(primary_rays(c.view(), GridSpec{5, {0, 0, 0}, 1}, 8, 6));
  c.drag(0, -1e7);
  EXPECT_DOUBLE_EQ(c.pitch(), -view::CameraController::kMaxPitch);
  EXPECT_NO_THROW(primary_rays(c.view(), GridSpec{5, {0, 0, 0}, 1}, 8, 6));
}

TEST(ViewCamera, WheelZoomsTowardTheTargetWithinLimits) {
  view::CameraController c(orbit_view(30, 20, 2.0));
  c.zoom(1);
  EXPECT_NEAR(c.distance(), 2.0 * view::CameraController::kZoomPerStep, 1e-12);
  c.zoom(-2);
  EXPECT_NEAR(c.distance(), 2.0 / view::CameraController::kZoomPerStep, 1e-12);
  c.zoom(1000);
  EXPECT_DOUBLE_EQ(c.distance(), view::CameraController::kMinDistance);
  EXPECT_NEAR(dist(c.view().eye, c.view().target), view::CameraController::kMinDistance, 1e-12);
}

TEST(ViewCamera, FlyMovesTheEyeAndLooksAroundIt) {
  view::CameraController c(named_view("proc:plant", "inside"));
  c.toggle_fly();
  ASSERT_TRUE(c.fly());
  const View v0 = c.view();
  const auto f = unit_dir(v0);
  c.move(1, 0, 0, 0.5);  // W for half a second
  const double step = c.speed() * 0.5;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(c.view().eye[a], v0.eye[a] + step * f[a], 1e-9) << a;
  EXPECT_NEAR(dist(c.view().eye, c.view().target), dist(v0.eye, v0.target), 1e-9);
  const View v1 = c.view();
  c.move(0, 0, 1, 1.0, true);  // up, fast
  EXPECT_NEAR(c.view().eye[1] - v1.eye[1], 4 * c.speed(), 1e-9);
  // Mouse look turns the view about the eye.
  const View v2 = c.view();
  c.drag(100, 0);
  EXPECT_EQ(c.view().eye, v2.eye);
  EXPECT_NE(c.view().target, v2.target);
  // Turning right: the new direction has a positive component along the old right vector.
  const auto f2 = unit_dir(v2), f3 = unit_dir(c.view());
  const std::array<double, 3> right{-f2[2], 0, f2[0]};
  EXPECT_GT(f3[0] * right[0] + f3[2] * right[2], 0.1);
  // The wheel sets the speed in fly mode, not the distance.
  const double d = c.distance(), s = c.speed();
  c.zoom(2);
  EXPECT_DOUBLE_EQ(c.distance(), d);
  EXPECT_NEAR(c.speed(), s * 1.5625, 1e-12);
  // Back to orbit around the point the fly camera looked at.
  c.toggle_fly();
  const View v4 = c.view();
  c.drag(10, 5);
  EXPECT_EQ(c.view().target, v4.target);
}

TEST(ViewCamera, RgbaToRgbTakesTheLowThreeBytes) {
  EXPECT_EQ(view::rgba_to_rgb({0xFF332211u, 0x00ABCDEFu}), (std::vector<std::uint8_t>{0x11, 0x22, 0x33, 0xEF, 0xCD, 0xAB}));
}

// ---------------------------------------------------------------------------------------
// The executable

std::string exe() { return ssv::test::ssvdag_exe(); }
using Proc = ssv::test::ExeRun;
Proc sh(const std::string& cmd) { return ssv::test::run_shell(cmd); }

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

bool have_xvfb_run() { return sh("command -v xvfb-run").code == 0; }

// `xvfb-run -a` takes the first display number without a lock file, so two test processes
// started together (ctest -j) can race for it: each starts its search at a number of its
// own, and a server that still fails to start is retried once.
Proc xvfb(const std::string& args) {
  const std::string cmd = "xvfb-run -a -n " + std::to_string(100 + ::getpid() % 800) +
                          " -s \"-screen 0 800x600x24\" " + exe() + " " + args;
  Proc p = sh(cmd);
  if (p.code != 0 && p.out.find("Xvfb failed to start") != std::string::npos) p = sh(cmd);
  return p;
}

std::uint32_t be32(const unsigned char* p) { return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3]; }

struct Image {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

// An 8-bit RGB, non-interlaced PNG (what write_png writes), decoded with zlib.
Image decode_png(const std::string& file) {
  Image im;
  const auto* p = reinterpret_cast<const unsigned char*>(file.data());
  if (file.size() < 8 || std::memcmp(p, "\x89PNG\r\n\x1a\n", 8) != 0) {
    ADD_FAILURE() << "not a PNG";
    return im;
  }
  std::vector<unsigned char> idat;
  for (size_t at = 8; at + 12 <= file.size();) {
    const std::uint32_t len = be32(p + at);
    if (at + 12 + len > file.size()) break;
    const std::string type(reinterpret_cast<const char*>(p + at + 4), 4);
    if (type == "IHDR") {
      im.width = be32(p + at + 8);
      im.height = be32(p + at + 12);
      EXPECT_EQ(p[at + 16], 8) << "bit depth";
      EXPECT_EQ(p[at + 17], 2) << "colour type";
      EXPECT_EQ(p[at + 20], 0) << "interlace";
    } else if (type == "IDAT") {
      idat.insert(idat.end(), p + at + 8, p + at + 8 + len);
    }
    at += 12 + len;
  }
  const size_t row = size_t(im.width) * 3;
  std::vector<unsigned char> raw((row + 1) * im.height);
  uLongf n = uLongf(raw.size());
  if (uncompress(raw.data(), &n, idat.data(), uLong(idat.size())) != Z_OK || n != raw.size()) {
    ADD_FAILURE() << "IDAT does not inflate to " << raw.size() << " bytes";
    return im;
  }
  im.rgb.resize(row * im.height);
  for (size_t y = 0; y < im.height; ++y) {
    const unsigned f = raw[y * (row + 1)];
    const unsigned char* src = &raw[y * (row + 1) + 1];
    std::uint8_t* cur = &im.rgb[y * row];
    const std::uint8_t* prev = y ? cur - row : nullptr;
    for (size_t i = 0; i < row; ++i) {
      const int a = i >= 3 ? cur[i - 3] : 0, b = prev ? prev[i] : 0, c = prev && i >= 3 ? prev[i - 3] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      if (f == 2) pred = b;
      if (f == 3) pred = (a + b) / 2;
      if (f == 4) {
        const int q = a + b - c, pa = std::abs(q - a), pb = std::abs(q - b), pc = std::abs(q - c);
        pred = pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
      }
      cur[i] = std::uint8_t(src[i] + pred);
    }
  }
  return im;
}

size_t distinct_colours(const Image& im) {
  std::set<std::uint32_t> s;
  for (size_t i = 0; i + 2 < im.rgb.size(); i += 3) s.insert(im.rgb[i] | im.rgb[i + 1] << 8 | im.rgb[i + 2] << 16);
  return s.size();
}

class ViewCmd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_view_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void build_plant() {
    const Proc b = sh(exe() + " build proc:plant -L 7 --structures svo,svdag,ssvdag -o " + (dir_ / "b").string());
    ASSERT_EQ(b.code, 0) << b.out;
  }
  fs::path dir_;
};

TEST_F(ViewCmd, ScreenshotUnderXvfbIsTheImageTheGlRenderWrites) {
  if (!have_xvfb_run()) GTEST_SKIP() << "xvfb-run is not installed (scripts/setup.sh installs it)";
  build_plant();
  const std::string file = (dir_ / "b" / "ssvdag.ssv").string();
  for (const std::string cam : {std::string("overview"), std::string("inside")}) {
    const fs::path shot = dir_ / ("view_" + cam + ".png"), ref = dir_ / ("render_" + cam + ".png");
    const std::string common = " --camera " + cam + " --width 320 --height 200";
    const Proc v = xvfb("view " + file + common + " --frames 3 --check-display --screenshot " + shot.string());
    ASSERT_EQ(v.code, 0) << v.out;
    ASSERT_TRUE(fs::exists(shot)) << v.out;
    EXPECT_NE(v.out.find("screenshot 320x200"), std::string::npos) << v.out;
    // The window showed exactly the traced image (read back before the swap).
    EXPECT_NE(v.out.find("display check: 0 of 64000 window pixels differ"), std::string::npos) << v.out;
    // The title names the structure and the frame rate.
    EXPECT_NE(v.out.find("title: ssvdag view - b/ssvdag.ssv [1/1] ssvdag L7 - "), std::string::npos) << v.out;
    EXPECT_NE(v.out.find(" fps ("), std::string::npos) << v.out;
    const Image im = decode_png(slurp(shot));
    EXPECT_EQ(im.width, 320u);
    EXPECT_EQ(im.height, 200u);
    EXPECT_GT(distinct_colours(im), 50u) << cam << ": the screenshot is (nearly) one colour";
    // The same programs on the same rays: render --backend gl writes the very same pixels.
    const Proc r = sh(exe() + " render " + file + common + " --backend gl -o " + ref.string());
    ASSERT_EQ(r.code, 0) << r.out;
    const Image want = decode_png(slurp(ref));
    ASSERT_EQ(want.rgb.size(), im.rgb.size());
    size_t differ = 0;
    for (size_t i = 0; i < im.rgb.size(); ++i) differ += im.rgb[i] != want.rgb[i];
    EXPECT_EQ(differ, 0u) << cam << ": bytes differing from render --backend gl";
  }
}

TEST_F(ViewCmd, SeveralStructuresAndNoShadows) {
  if (!have_xvfb_run()) GTEST_SKIP() << "xvfb-run is not installed (scripts/setup.sh installs it)";
  build_plant();
  const fs::path shot = dir_ / "shot.png", ref = dir_ / "ref.png";
  const std::string b = (dir_ / "b").string();
  // The first file is the one shown; the screenshot is its image, shadows off.
  const std::string common = " --camera front --no-shadows --width 200 --height 150";
  const Proc v = xvfb("view " + b + "/svdag.ssv " + b + "/ssvdag.ssv" + common + " --frames 2 --screenshot " + shot.string());
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_NE(v.out.find("[1/2] svdag L7"), std::string::npos) << v.out;
  const Proc r = sh(exe() + " render " + b + "/svdag.ssv" + common + " -o " + ref.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(shot), slurp(ref));  // write_png is deterministic: equal pixels, equal bytes
}

TEST_F(ViewCmd, BadArgumentsFailBeforeAnyWindowOpens) {
  build_plant();
  const std::string b = (dir_ / "b").string();
  const Proc svo = sh(exe() + " view " + b + "/svo.ssv --frames 1");
  EXPECT_EQ(svo.code, 2) << svo.out;
  EXPECT_NE(svo.out.find("not traced"), std::string::npos) << svo.out;
  const Proc missing = sh(exe() + " view " + (dir_ / "nope.ssv").string() + " --frames 1");
  EXPECT_EQ(missing.code, 3) << missing.out;
  const Proc cam = sh(exe() + " view " + b + "/ssvdag.ssv --camera nowhere --frames 1");
  EXPECT_EQ(cam.code, 2) << cam.out;
  EXPECT_NE(cam.out.find("known:"), std::string::npos) << cam.out;
  const Proc none = sh(exe() + " view");
  EXPECT_EQ(none.code, 2) << none.out;
}

TEST_F(ViewCmd, NoDisplayIsACleanError) {
  build_plant();
  const Proc v = sh("env -u DISPLAY -u WAYLAND_DISPLAY " + exe() + " view " + (dir_ / "b" / "ssvdag.ssv").string() +
                   " --frames 1 --screenshot " + (dir_ / "x.png").string());
  EXPECT_EQ(v.code, 6) << v.out;
  EXPECT_NE(v.out.find("cannot open a window"), std::string::npos) << v.out;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

}  // namespace
}  // namespace ssv
