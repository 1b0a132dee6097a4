#include "raytrace/gl/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

namespace ssv::gl {
namespace {

const char* egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
    default: return "unknown EGL error";
  }
}

std::string egl_failure(const char* call) {
  return std::string(call) + " failed (" + egl_error_name(eglGetError()) + ")";
}

bool has_extension(const char* list, std::string_view name) {
  if (!list) return false;
  std::string_view s(list);
  size_t pos = 0;
  while (pos < s.size()) {
    while (pos < s.size() && s[pos] == ' ') ++pos;
    size_t end = s.find(' ', pos);
    if (end == std::string_view::npos) end = s.size();
    if (s.substr(pos, end - pos) == name) return true;
    pos = end;
  }
  return false;
}

// eglInitialize/eglTerminate are not reference counted (without EGL_KHR_display_reference),
// and eglGetPlatformDisplay returns the same handle for the same arguments: count the
// contexts per display so that destroying one does not terminate another's display.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

bool acquire_display(EGLDisplay dpy, std::string& why) {
  std::lock_guard lock(g_display_mutex);
  int& users = g_display_users[dpy];
  if (users == 0) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy, &major, &minor)) {
      why = egl_failure("eglInitialize");
      g_display_users.erase(dpy);
      return false;
    }
  }
  ++users;
  return true;
}

void release_display(EGLDisplay dpy) {
  std::lock_guard lock(g_display_mutex);
  auto it = g_display_users.find(dpy);
  if (it == g_display_users.end()) return;
  if (--it->second == 0) {
    eglTerminate(dpy);
    g_display_users.erase(it);
  }
}

struct Candidate {
  std::string label;
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;  // set when no display could even be obtained
};

std::string requested_platform() {
  const char* env = std::getenv("SSVDAG_EGL_PLATFORM");
  return env ? std::string(env) : std::string();
}

std::vector<Candidate> candidates(std::vector<std::string>& notes) {
  std::vector<Candidate> out;
  const std::string only = requested_platform();
  if (!only.empty() && only != "device" && only != "surfaceless" && only != "default")
    throw GpuError("SSVDAG_EGL_PLATFORM=" + only + ": expected device, surfaceless or default");
  // Client extensions; NULL (with EGL_BAD_DISPLAY) on an EGL without EGL_EXT_client_extensions.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client) eglGetError();
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));

  if (only.empty() || only == "device") {
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto device_string =
        reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
    const bool ok = has_extension(client, "EGL_EXT_platform_device") && query_devices && device_string &&
                    get_platform_display;
    if (!ok) {
      notes.push_back("EGL device platform: not supported (no EGL_EXT_platform_device)");
    } else {
      EGLint n = 0;
      std::vector<EGLDeviceEXT> devices;
      if (query_devices(0, nullptr, &n) && n > 0) {
        devices.resize(size_t(n));
        if (!query_devices(n, devices.data(), &n)) n = 0;
        devices.resize(size_t(n));
      }
      int nvidia = 0;
      for (size_t i = 0; i < devices.size(); ++i) {
        const char* ext = device_string(devices[i], EGL_EXTENSIONS);
        if (!has_extension(ext, "EGL_NV_device_cuda")) continue;
        ++nvidia;
        Candidate c;
        c.label = "EGL device " + std::to_string(i) + " (NVIDIA)";
        c.display = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (c.display == EGL_NO_DISPLAY) c.error = egl_failure("eglGetPlatformDisplayEXT");
        out.push_back(std::move(c));
      }
      if (nvidia == 0)
        notes.push_back("EGL device platform: no NVIDIA device among " + std::to_string(devices.size()) +
                        " EGL device(s)");
    }
  }
  if (only.empty() || only == "surfaceless") {
    Candidate c;
    c.label = "EGL surfaceless (Mesa)";
    if (!has_extension(client, "EGL_MESA_platform_surfaceless") || !get_platform_display) {
      notes.push_back("EGL surfaceless platform: not supported (no EGL_MESA_platform_surfaceless)");
    } else {
      c.display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (c.display == EGL_NO_DISPLAY) c.error = egl_failure("eglGetPlatformDisplayEXT");
      out.push_back(std::move(c));
    }
  }
  if (only.empty() || only == "default") {
    Candidate c;
    c.label = "EGL default display";
    c.display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (c.display == EGL_NO_DISPLAY) c.error = egl_failure("eglGetDisplay");
    out.push_back(std::move(c));
  }
  return out;
}

bool contains_ci(std::string s, std::string_view what) {
  for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return s.find(what) != std::string::npos;
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
}

}  // namespace

struct GlContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string vendor, renderer, version, glsl_version, platform;
  bool software = false;
  double seconds = 0;
  GlLimits limits;

  // Tries one display; on failure leaves nothing behind and returns the reason.
  bool try_display(EGLDisplay dpy, std::string& why) {
    if (!acquire_display(dpy, why)) return false;
    auto fail = [&](std::string reason) {
      if (context != EGL_NO_CONTEXT) {
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(dpy, context);
        context = EGL_NO_CONTEXT;
      }
      release_display(dpy);
      why = std::move(reason);
      return false;
    };
    const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!has_extension(ext, "EGL_KHR_surfaceless_context"))
      return fail("no EGL_KHR_surfaceless_context");
    if (!eglBindAPI(EGL_OPENGL_API)) return fail(egl_failure("eglBindAPI(EGL_OPENGL_API)"));
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!has_extension(ext, "EGL_KHR_no_config_context") && !has_extension(ext, "EGL_MESA_configless_context")) {
      // EGL_SURFACE_TYPE 0: no surface is ever created (its default, EGL_WINDOW_BIT,
      // matches nothing on the device and surfaceless platforms).
      const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
      EGLint n = 0;
      if (!eglChooseConfig(dpy, attribs, &config, 1, &n)) return fail(egl_failure("eglChooseConfig"));
      if (n < 1) return fail("no EGLConfig with EGL_OPENGL_BIT");
    }
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                  EGL_NONE};
    context = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctx_attribs);
    if (context == EGL_NO_CONTEXT) return fail(egl_failure("eglCreateContext(OpenGL 4.5 core)"));
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      return fail(egl_failure("eglMakeCurrent(surfaceless)"));
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
      return fail("context reports OpenGL " + std::to_string(major) + "." + std::to_string(minor) + " (" +
                  gl_string(GL_VERSION) + ")");
    display = dpy;
    return true;
  }

  void query() {
    vendor = gl_string(GL_VENDOR);
    renderer = gl_string(GL_RENDERER);
    version = gl_string(GL_VERSION);
    glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
    software = contains_ci(renderer, "llvmpipe") || contains_ci(renderer, "softpipe") ||
               contains_ci(renderer, "swrast") || contains_ci(renderer, "software");
    GLint64 v64 = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &v64);
    limits.max_shader_storage_block_size = v64;
    v64 = 0;
    glGetInteger64v(GL_MAX_TEXTURE_BUFFER_SIZE, &v64);
    limits.max_texture_buffer_size = v64;
    glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &limits.max_compute_work_group_invocations);
    for (GLuint i = 0; i < 3; ++i) {
      glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, i, &limits.max_compute_work_group_count[i]);
      glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_SIZE, i, &limits.max_compute_work_group_size[i]);
    }
    glGetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &limits.max_shader_storage_buffer_bindings);
    glGetIntegerv(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE, &limits.max_compute_shared_memory_size);
    while (glGetError() != GL_NO_ERROR) {
    }
  }
};

GlContext::GlContext() : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> notes;
  std::vector<Candidate> list = candidates(notes);
  for (Candidate& c : list) {
    if (c.display == EGL_NO_DISPLAY) {
      notes.push_back(c.label + ": " + c.error);
      continue;
    }
    std::string why;
    if (impl_->try_display(c.display, why)) {
      impl_->platform = c.label;
      impl_->query();
      impl_->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return;
    }
    notes.push_back(c.label + ": " + why);
  }
  std::ostringstream msg;
  msg << "no EGL display with OpenGL 4.5 core:";
  for (const std::string& n : notes) msg << "\n  " << n;
  if (list.empty() && notes.empty()) msg << " no EGL display to try";
  if (requested_platform().empty())
    msg << "\n(install libegl-mesa0 and libgl1-mesa-dri for llvmpipe, or the NVIDIA EGL driver)";
  throw GpuError(msg.str());
}

GlContext::~GlContext() {
  if (!impl_ || impl_->display == EGL_NO_DISPLAY) return;
  if (eglGetCurrentContext() == impl_->context)
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(impl_->display, impl_->context);
  release_display(impl_->display);
}

bool GlContext::available(std::string* why) {
  static std::once_flag once;
  static bool ok = false;
  static std::string reason;
  std::call_once(once, [] {
    try {
      GlContext probe;
      ok = true;
    } catch (const std::exception& e) {
      reason = e.what();
    } catch (...) {
      reason = "unknown error while creating an OpenGL context";
    }
  });
  if (!ok && why) *why = reason;
  return ok;
}

void GlContext::make_current() const {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
    throw GpuError(egl_failure("eglMakeCurrent"));
}

void GlContext::release_current() const {
  if (is_current()) eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

bool GlContext::is_current() const { return eglGetCurrentContext() == impl_->context; }

const std::string& GlContext::vendor() const { return impl_->vendor; }
const std::string& GlContext::renderer() const { return impl_->renderer; }
const std::string& GlContext::version() const { return impl_->version; }
const std::string& GlContext::glsl_version() const { return impl_->glsl_version; }
const std::string& GlContext::platform() const { return impl_->platform; }
bool GlContext::software() const { return impl_->software; }
double GlContext::creation_seconds() const { return impl_->seconds; }
const GlLimits& GlContext::limits() const { return impl_->limits; }

void GlContext::finish() const {
  require_current("glFinish");
  glFinish();
}

void* GlContext::proc_address(const char* name) {
  return reinterpret_cast<void*>(eglGetProcAddress(name));
}

bool has_current_context() { return eglGetCurrentContext() != EGL_NO_CONTEXT; }

void require_current(std::string_view what) {
  if (!has_current_context())
    throw GpuError(std::string(what) + ": no OpenGL context is current on this thread");
}

void check_error(std::string_view what) {
  std::string names;
  for (int i = 0; i < 8; ++i) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    if (!names.empty()) names += ", ";
    switch (e) {
      case GL_INVALID_ENUM: names += "GL_INVALID_ENUM"; break;
      case GL_INVALID_VALUE: names += "GL_INVALID_VALUE"; break;
      case GL_INVALID_OPERATION: names += "GL_INVALID_OPERATION"; break;
      case GL_INVALID_FRAMEBUFFER_OPERATION: names += "GL_INVALID_FRAMEBUFFER_OPERATION"; break;
      case GL_OUT_OF_MEMORY: names += "GL_OUT_OF_MEMORY"; break;
      case GL_STACK_UNDERFLOW: names += "GL_STACK_UNDERFLOW"; break;
      case GL_STACK_OVERFLOW: names += "GL_STACK_OVERFLOW"; break;
      case GL_CONTEXT_LOST: names += "GL_CONTEXT_LOST"; break;
      default: names += "GL error 0x" + [&] { std::ostringstream s; s << std::hex << e; return s.str(); }();
    }
    if (e == GL_CONTEXT_LOST) break;
  }
  if (!names.empty()) throw GpuError(std::string(what) + ": " + names);
}

}  // namespace ssv::gl
