#pragma once
// A headless OpenGL 4.5 core context through EGL, with no window and no pbuffer
// (EGL_KHR_surfaceless_context). Displays are tried in this order:
//   1. the EGL device platform (EGL_EXT_platform_device) on each NVIDIA device
//      (EGL_NV_device_cuda), when the NVIDIA EGL driver is installed;
//   2. Mesa's surfaceless platform (EGL_PLATFORM_SURFACELESS_MESA): a render node's
//      hardware driver when one is usable, else llvmpipe;
//   3. the default display (eglGetDisplay(EGL_DEFAULT_DISPLAY)).
// SSVDAG_EGL_PLATFORM=device|surfaceless|default restricts the search to one of them.
//
// GL entry points are called directly: the library links GLVND's libOpenGL.so (every
// GL 4.5 core function, dispatched to the vendor of the current context), so there is no
// loader. Functions beyond 4.5 core (4.6, extensions) come from proc_address().
//
// The context is made current on the thread that creates it; GL calls (gl_compute.h)
// act on the context current on the calling thread.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "common/errors.h"

namespace ssv::gl {

// Anything the GPU side cannot do: no context, a shader that does not compile, a buffer
// over the driver's limits, a GL error.
struct GpuError : Error {
  using Error::Error;
};

struct GlLimits {
  std::int64_t max_shader_storage_block_size = 0;  // bytes (GL_MAX_SHADER_STORAGE_BLOCK_SIZE)
  std::int64_t max_texture_buffer_size = 0;        // texels (GL_MAX_TEXTURE_BUFFER_SIZE)
  std::int32_t max_compute_work_group_invocations = 0;
  std::array<std::int32_t, 3> max_compute_work_group_count{};
  std::array<std::int32_t, 3> max_compute_work_group_size{};
  std::int32_t max_shader_storage_buffer_bindings = 0;
  std::int32_t max_compute_shared_memory_size = 0;  // bytes
};

class GlContext {
 public:
  // Creates the context and makes it current on this thread. Throws GpuError naming
  // every display tried and why it failed ("no EGL display with OpenGL 4.5 core: ...").
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Whether a context can be created here. Never throws; the first call creates and
  // destroys one context, later calls return the cached answer. `why` gets the reason
  // when the answer is false.
  static bool available(std::string* why = nullptr);

  void make_current() const;  // on the calling thread
  void release_current() const;
  bool is_current() const;

  const std::string& vendor() const;        // GL_VENDOR
  const std::string& renderer() const;      // GL_RENDERER
  const std::string& version() const;       // GL_VERSION
  const std::string& glsl_version() const;  // GL_SHADING_LANGUAGE_VERSION
  const std::string& platform() const;      // which EGL display was used, in words
  bool software() const;                    // llvmpipe / softpipe / swrast
  double creation_seconds() const;          // wall time the constructor took
  const GlLimits& limits() const;
  std::int64_t max_shader_storage_block_size() const { return limits().max_shader_storage_block_size; }
  std::int64_t max_texture_buffer_size() const { return limits().max_texture_buffer_size; }
  std::int32_t max_compute_work_group_invocations() const { return limits().max_compute_work_group_invocations; }

  void finish() const;  // glFinish
  static void* proc_address(const char* name);  // eglGetProcAddress

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// True when some EGL context is current on the calling thread.
bool has_current_context();
// Throws GpuError("<what>: no OpenGL context is current on this thread") if none is.
void require_current(std::string_view what);
// Throws GpuError("<what>: GL_INVALID_OPERATION ...") when glGetError reports errors.
void check_error(std::string_view what);

}  // namespace ssv::gl
