// ssvdag view: an interactive window that ray-traces structure files every frame with
// the GL compute programs of the headless backend (raytrace/render/gl_frame.h).
//
// The window and its GL 4.5 core context come from GLFW. The context is created through
// EGL (GLFW_EGL_CONTEXT_API) rather than GLX, because the GL helpers of raytrace/gl ask
// EGL whether a context is current; under X (Xvfb included) Mesa's EGL gives llvmpipe
// there as GLX does. The traced RGBA buffer goes to a texture on the GPU (a pixel unpack
// from the storage buffer, no read-back) and is blitted to the window.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cmd/commands.h"
#include "structures/registry.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "raytrace/gl/gl_compute.h"
#include "raytrace/gl/gl_context.h"
#include "raytrace/image/png_write.h"
#include "raytrace/render/gl_frame.h"
#include "raytrace/view/viewer.h"
#include "structures/structure_file.h"

namespace ssv::cmd {
namespace {

namespace fs = std::filesystem;

struct ViewOpts {
  std::vector<std::string> files;
  std::string camera = "overview", views, screenshot;
  int width = 960, height = 540, frames = 0;
  bool no_vsync = false, no_shadows = false, check_display = false;
};

std::string g_glfw_error;  // the last GLFW error message

void on_glfw_error(int code, const char* what) noexcept {
  try {
    g_glfw_error = what ? what : "GLFW error " + std::to_string(code);
  } catch (...) {
  }
}

std::string glfw_error() { return g_glfw_error.empty() ? std::string("unknown GLFW error") : g_glfw_error; }

struct GlfwSession {
  GlfwSession() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
      throw gl::GpuError("cannot open a window: " + glfw_error() +
                         " (with no display, run it under xvfb-run -a -s \"-screen 0 1280x1024x24\")");
  }
  ~GlfwSession() { glfwTerminate(); }
  GlfwSession(const GlfwSession&) = delete;
  GlfwSession& operator=(const GlfwSession&) = delete;
};

struct Window {
  GLFWwindow* w = nullptr;
  Window(int width, int height) {
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 0);  // a blit into a multisampled window would fail
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_STENCIL_BITS, 0);
    w = glfwCreateWindow(width, height, "ssvdag view", nullptr, nullptr);
    if (!w)
      throw gl::GpuError("cannot open a window with an OpenGL 4.5 core context through EGL: " + glfw_error());
    glfwMakeContextCurrent(w);
    if (!gl::has_current_context()) {
      glfwDestroyWindow(w);
      throw gl::GpuError("the window's GL context is not current through EGL");
    }
  }
  ~Window() {
    if (w) glfwDestroyWindow(w);
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
};

// The image on screen: a texture filled from the renderer's RGBA storage buffer on the GPU,
// blitted flipped (the image is y down, GL y up) and letterboxed to keep its aspect.
class Blitter {
 public:
  Blitter() = default;
  ~Blitter() { release(); }
  Blitter(const Blitter&) = delete;
  Blitter& operator=(const Blitter&) = delete;

  void show(const gl::StorageBuffer& rgba, int w, int h, int fb_w, int fb_h) {
    if (w != w_ || h != h_) allocate(w, h);
    // The shading pass wrote the buffer: make those writes visible to the pixel unpack.
    glMemoryBarrier(GL_PIXEL_BUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, rgba.id());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glTextureSubImage2D(tex_, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    // Letterbox: the largest rectangle of the image's aspect inside the framebuffer.
    int dw = fb_w, dh = int(double(fb_w) * h / w + 0.5);
    if (dh > fb_h) {
      dh = fb_h;
      dw = int(double(fb_h) * w / h + 0.5);
    }
    const int x0 = (fb_w - dw) / 2, y0 = (fb_h - dh) / 2;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glViewport(0, 0, fb_w, fb_h);
    if (dw != fb_w || dh != fb_h) {
      glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    glBlitNamedFramebuffer(fbo_, 0, 0, 0, w, h, x0, y0 + dh, x0 + dw, y0, GL_COLOR_BUFFER_BIT,
                           dw == w && dh == h ? GL_NEAREST : GL_LINEAR);
    gl::check_error("showing the frame");
  }

 private:
  void allocate(int w, int h) {
    release();
    glCreateTextures(GL_TEXTURE_2D, 1, &tex_);
    glTextureStorage2D(tex_, 1, GL_RGBA8, w, h);
    glCreateFramebuffers(1, &fbo_);
    glNamedFramebufferTexture(fbo_, GL_COLOR_ATTACHMENT0, tex_, 0);
    if (glCheckNamedFramebufferStatus(fbo_, GL_READ_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw gl::GpuError("the display framebuffer of " + std::to_string(w) + "x" + std::to_string(h) + " is incomplete");
    gl::check_error("allocating the display texture");
    w_ = w;
    h_ = h;
  }
  void release() {
    if (!gl::has_current_context()) return;
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (tex_) glDeleteTextures(1, &tex_);
    fbo_ = tex_ = 0;
    w_ = h_ = 0;
  }
  GLuint tex_ = 0, fbo_ = 0;
  int w_ = 0, h_ = 0;
};

struct Entry {
  fs::path path;
  Structure structure;
  std::string scene, label;
};

class Viewer {
 public:
  Viewer(const ViewOpts& o, std::vector<Entry>& entries, GLFWwindow* w)
      : o_(o),
        entries_(entries),
        w_(w),
        views_json_(o.views.empty() ? std::string() : read_file(o.views)),
        renderers_(entries.size()) {
    start_view_ = named_view(entries_[0].scene, o_.camera, views_json_);
    camera_.set_view(start_view_);
    shadows_ = !o_.no_shadows;
    image_w_ = o_.width;
    image_h_ = o_.height;
    glfwSetWindowUserPointer(w_, this);
    glfwSetKeyCallback(w_, [](GLFWwindow* w, int key, int, int action, int mods) {
      if (action == GLFW_PRESS || action == GLFW_REPEAT) self(w)->keys_.push_back({key, mods, action == GLFW_REPEAT});
    });
    glfwSetMouseButtonCallback(w_, [](GLFWwindow* w, int button, int action, int) {
      if (button == GLFW_MOUSE_BUTTON_LEFT) self(w)->dragging_ = action == GLFW_PRESS;
      self(w)->have_cursor_ = false;
    });
    glfwSetCursorPosCallback(w_, [](GLFWwindow* w, double x, double y) {
      Viewer* v = self(w);
      if (v->have_cursor_ && (v->dragging_ || v->camera_.fly())) {
        v->dx_ += x - v->cx_;
        v->dy_ += y - v->cy_;
      }
      v->cx_ = x;
      v->cy_ = y;
      v->have_cursor_ = true;
    });
    glfwSetScrollCallback(w_, [](GLFWwindow* w, double, double dy) { self(w)->wheel_ += dy; });
    glfwSwapInterval(o_.no_vsync || o_.frames > 0 ? 0 : 1);
  }

  int run() {
    if (o_.frames == 0) print_controls();
    double last = glfwGetTime(), title_at = last;
    int title_frames = 0, frames = 0, last_fb_w = 0, last_fb_h = 0;
    while (!glfwWindowShouldClose(w_)) {
      glfwPollEvents();
      const double now = glfwGetTime(), dt = std::min(now - last, 0.25);
      last = now;
      handle_input(dt);
      int fb_w = 0, fb_h = 0;
      glfwGetFramebufferSize(w_, &fb_w, &fb_h);
      if (fb_w <= 0 || fb_h <= 0) {  // minimised
        glfwWaitEvents();
        continue;
      }
      // The image starts at --width x --height and follows the window once it is resized
      // (not in --frames mode, whose screenshot has the requested size).
      if (fb_w != last_fb_w || fb_h != last_fb_h) {
        if (last_fb_w != 0 && o_.frames == 0) {
          image_w_ = fb_w;
          image_h_ = fb_h;
        }
        last_fb_w = fb_w;
        last_fb_h = fb_h;
      }
      GlFrameRenderer& r = renderer();
      r.resize(image_w_, image_h_);
      r.render(camera_.view(), shadows_);
      blitter_.show(r.rgba_buffer(), r.width(), r.height(), fb_w, fb_h);
      ++frames;
      ++title_frames;
      const bool last_frame = o_.frames > 0 && frames >= o_.frames;
      if (last_frame && o_.check_display && !display_matches(r, fb_w, fb_h)) return int(kOther);
      glfwSwapBuffers(w_);
      const double shown_at = glfwGetTime();  // fps: frames swapped per second
      if (last_frame) {
        save_screenshot(o_.screenshot.empty() ? next_screenshot_path() : fs::path(o_.screenshot));
        fps_ = title_frames / std::max(shown_at - title_at, 1e-9);
        update_title();
        std::printf("title: %s\n", title_.c_str());
        break;
      }
      if (want_screenshot_) {
        want_screenshot_ = false;
        save_screenshot(o_.screenshot.empty() ? next_screenshot_path() : fs::path(o_.screenshot));
      }
      if (shown_at - title_at >= 0.5 || frames == 1) {  // twice a second, and at once
        fps_ = title_frames / std::max(shown_at - title_at, 1e-9);
        update_title();
        title_at = shown_at;
        title_frames = 0;
      }
    }
    return int(kOk);
  }

 private:
  struct Key {
    int key, mods;
    bool repeat;
  };
  static Viewer* self(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

  Entry& entry() { return entries_[current_]; }

  GlFrameRenderer& renderer() {
    auto& r = renderers_[current_];
    if (!r) {
      glfwSetWindowTitle(w_, ("ssvdag view - compiling the programs of " + entry().label + " ...").c_str());
      r = std::make_unique<GlFrameRenderer>(entry().structure, image_w_, image_h_);
    }
    return *r;
  }

  void select_structure(size_t i) {
    if (i >= entries_.size() || i == current_) return;
    current_ = i;
    update_title();
  }

  void select_view(size_t i) {
    const auto names = view_names(entry().scene, views_json_);
    if (i >= names.size()) return;
    camera_.set_view(named_view(entry().scene, names[i], views_json_));
  }

  void set_fly(bool on) {
    camera_.set_fly(on);
    glfwSetInputMode(w_, GLFW_CURSOR, on ? GLFW_CURSOR_DISABLED : GLFW_CURSOR_NORMAL);
    if (glfwRawMouseMotionSupported()) glfwSetInputMode(w_, GLFW_RAW_MOUSE_MOTION, on ? GLFW_TRUE : GLFW_FALSE);
    have_cursor_ = false;
    dx_ = dy_ = 0;
  }

  void handle_input(double dt) {
    for (const Key& k : keys_) {
      const bool shift = k.mods & GLFW_MOD_SHIFT;
      if (k.repeat && k.key != GLFW_KEY_TAB) continue;
      if (k.key == GLFW_KEY_ESCAPE) {
        glfwSetWindowShouldClose(w_, GLFW_TRUE);
      } else if (k.key == GLFW_KEY_TAB) {
        const size_t n = entries_.size();
        select_structure(shift ? (current_ + n - 1) % n : (current_ + 1) % n);
      } else if (k.key >= GLFW_KEY_0 && k.key <= GLFW_KEY_9) {
        const size_t i = k.key == GLFW_KEY_0 ? 9 : size_t(k.key - GLFW_KEY_1);
        if (shift)
          select_structure(i);
        else
          select_view(i);
      } else if (k.key == GLFW_KEY_F) {
        set_fly(!camera_.fly());
      } else if (k.key == GLFW_KEY_H) {
        shadows_ = !shadows_;
      } else if (k.key == GLFW_KEY_P) {
        want_screenshot_ = true;
      } else if (k.key == GLFW_KEY_R) {
        camera_.set_view(start_view_);
      }
    }
    keys_.clear();
    if (dx_ != 0 || dy_ != 0) camera_.drag(dx_, dy_);
    dx_ = dy_ = 0;
    if (wheel_ != 0) camera_.zoom(wheel_);
    wheel_ = 0;
    auto down = [&](int key) { return glfwGetKey(w_, key) == GLFW_PRESS ? 1.0 : 0.0; };
    const double fwd = down(GLFW_KEY_W) - down(GLFW_KEY_S), right = down(GLFW_KEY_D) - down(GLFW_KEY_A),
                 up = down(GLFW_KEY_E) + down(GLFW_KEY_SPACE) - down(GLFW_KEY_Q) - down(GLFW_KEY_LEFT_CONTROL);
    const bool fast = down(GLFW_KEY_LEFT_SHIFT) + down(GLFW_KEY_RIGHT_SHIFT) > 0;
    camera_.move(fwd, right, up, dt, fast);
  }

  // The window's back buffer after the blit against the traced image, pixel by pixel
  // (RGB; the window's rows are bottom-up). Needs the image to fill the window 1:1.
  bool display_matches(const GlFrameRenderer& r, int fb_w, int fb_h) {
    if (fb_w != r.width() || fb_h != r.height()) {
      std::fprintf(stderr, "ssvdag: display check: the window is %dx%d, the image %dx%d\n", fb_w, fb_h, r.width(),
                   r.height());
      return false;
    }
    std::vector<std::uint32_t> shown(size_t(fb_w) * size_t(fb_h));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, fb_w, fb_h, GL_RGBA, GL_UNSIGNED_BYTE, shown.data());
    gl::check_error("reading the window back");
    const std::vector<std::uint32_t> traced = r.rgba();
    size_t differ = 0;
    for (int y = 0; y < fb_h; ++y)
      for (int x = 0; x < fb_w; ++x) {
        const std::uint32_t a = shown[size_t(fb_h - 1 - y) * size_t(fb_w) + size_t(x)];
        const std::uint32_t b = traced[size_t(y) * size_t(fb_w) + size_t(x)];
        differ += (a & 0xFFFFFFu) != (b & 0xFFFFFFu);
      }
    std::printf("display check: %zu of %zu window pixels differ from the traced image\n", differ, traced.size());
    return differ == 0;
  }

  void update_title() {
    const Entry& e = entry();
    char buf[512];
    std::snprintf(buf, sizeof buf, "ssvdag view - %s [%zu/%zu] %s L%d - %.1f fps (%.1f ms) - %dx%d - %s - shadows %s%s",
                  e.label.c_str(), current_ + 1, entries_.size(), format_name(e.structure.info().format),
                  e.structure.info().levels, fps_, fps_ > 0 ? 1e3 / fps_ : 0.0, image_w_, image_h_,
                  camera_.view().name.c_str(), shadows_ ? "on" : "off", camera_.fly() ? " - fly" : "");
    title_ = buf;
    glfwSetWindowTitle(w_, buf);
  }

  fs::path next_screenshot_path() {
    for (int i = 1;; ++i) {
      char num[16];
      std::snprintf(num, sizeof num, "%03d", i);
      fs::path p = std::string("ssvdag_view_") + entry().path.stem().string() + "_" + num + ".png";
      std::error_code ec;
      if (!fs::exists(p, ec)) return p;
    }
  }

  void save_screenshot(const fs::path& p) {
    GlFrameRenderer& r = renderer();
    write_png(p, uint32_t(r.width()), uint32_t(r.height()), view::rgba_to_rgb(r.rgba()));
    std::printf("screenshot %dx%d (%s, %s) -> %s\n", r.width(), r.height(), entry().label.c_str(),
                camera_.view().name.c_str(), p.string().c_str());
    std::fflush(stdout);
  }

  void print_controls() {
    std::printf("ssvdag view: %zu structure(s) on %s\n", entries_.size(),
                reinterpret_cast<const char*>(glGetString(GL_RENDERER)));
    std::printf(
        "  left drag: orbit   wheel: zoom   WASD, Q/E: pan   F: fly mode (mouse look, WASD, Q/E down/up,\n"
        "  Shift fast, wheel speed)   Tab / Shift+Tab / Shift+1..9: structure   H: shadows   P: screenshot\n"
        "  R: back to --camera   Esc: quit\n  views of %s:", entries_[0].label.c_str());
    const auto names = view_names(entries_[0].scene, views_json_);
    for (size_t i = 0; i < names.size() && i < 10; ++i) std::printf(" %zu %s", (i + 1) % 10, names[i].c_str());
    std::printf("\n");
    std::fflush(stdout);
  }

  const ViewOpts& o_;
  std::vector<Entry>& entries_;
  GLFWwindow* w_;
  std::string views_json_;
  View start_view_;
  view::CameraController camera_;
  // Destroyed before the window: GL objects go while its context is current.
  std::vector<std::unique_ptr<GlFrameRenderer>> renderers_;  // one per entry, made when first shown
  Blitter blitter_;
  size_t current_ = 0;
  bool shadows_ = true, want_screenshot_ = false;
  int image_w_ = 0, image_h_ = 0;
  double fps_ = 0;
  std::string title_;
  // Input gathered by the callbacks (which must not throw through GLFW's C frames) and
  // acted on in the frame loop.
  std::vector<Key> keys_;
  bool dragging_ = false, have_cursor_ = false;
  double cx_ = 0, cy_ = 0, dx_ = 0, dy_ = 0, wheel_ = 0;
};

}  // namespace

Action add_view(CLI::App& app) {
  auto* sub = app.add_subcommand("view", "Interactive window: ray-trace structure files with the GL backend every frame");
  auto o = std::make_shared<ViewOpts>();
  sub->add_option("files", o->files, "One or more .ssv structure files (" + traversable_format_names() + ")")->required();
  sub->add_option("--width", o->width, "Window and image width")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o->height, "Window and image height")->check(CLI::Range(1, 16384));
  sub->add_option("--camera", o->camera, "Named view to start from (overview, front, top, closeup, per-scene ones)");
  sub->add_option("--views", o->views, "JSON file of named views (default: the built-in ones)");
  sub->add_option("--screenshot", o->screenshot, "PNG that P (and --frames) writes (default: ssvdag_view_<name>_NNN.png)");
  sub->add_option("--frames", o->frames, "Render N frames, save a screenshot of the last one and exit")
      ->check(CLI::Range(1, 100000000));
  sub->add_flag("--no-shadows", o->no_shadows, "Start with shadows off (H toggles)");
  sub->add_flag("--check-display", o->check_display,
                "With --frames: read the window back after the last frame and fail unless it shows the traced image");
  sub->add_flag("--no-vsync", o->no_vsync, "Do not wait for the display's refresh (fps then measures the tracer)");
  sub->footer(
      "Controls: left drag orbits, the wheel zooms, WASD/Q/E pan; F toggles fly mode (mouse look, WASD, Q/E or\n"
      "Space/Ctrl down/up, Shift fast, wheel speed); Tab / Shift+Tab / Shift+1..9 switch structures; 1..9, 0 jump\n"
      "to the named views of the scene; H toggles shadows; P saves a screenshot; R resets the camera; Esc quits.\n"
      "Needs a display (X11); without one run it under xvfb-run.");
  return [o]() {
    std::vector<Entry> entries;
    for (const std::string& f : o->files) {
      Structure s = load_structure(f);
      check_gl_traceable(s.info().format);
      entries.push_back(Entry{f, std::move(s), view::scene_of(f), view::structure_label(f)});
    }
    // Named views are checked before a window opens.
    const std::string views = o->views.empty() ? std::string() : read_file(o->views);
    named_view(entries[0].scene, o->camera, views);
    GlfwSession glfw;
    Window window(o->width, o->height);
    Viewer v(*o, entries, window.w);
    return v.run();
  };
}

}  // namespace ssv::cmd
