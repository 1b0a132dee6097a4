#include "raytrace/render/render_gl.h"

#include <GL/gl.h>

#include <algorithm>
#include <chrono>

#include "common/errors.h"
#include "raytrace/gl/gl_compute.h"
#include "raytrace/gl/gl_context.h"
#include "raytrace/render/gl_frame.h"

namespace ssv {

RenderOutput render_gl(const Structure& s, const RenderRequest& req) {
  check_gl_traceable(s.info().format);  // before any GL work
  gl::GlContext ctx;
  RenderOutput out;
  out.backend = "gl";
  out.device = ctx.renderer();
  out.driver = ctx.version() + " (" + ctx.platform() + ")";
  // Compiled and uploaded once: the structure and the rays stay on the GPU for every frame.
  GlFrameRenderer frame(s, req.width, req.height);
  frame.upload_rays(req.view);
  frame.prepare(req.view, req.shadows);
  const uint32_t n = frame.pixels();
  // GL timer queries time the frame on the GPU. llvmpipe runs compute work inside the
  // dispatch call, outside the query, and reports ~0 ns; there the wall time of the
  // frame (ended by glFinish) is used instead, and the record says which clock it is.
  bool timer_ok = true;
  for (int fr = 0; fr < std::max(1, req.frames); ++fr) {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t ns = gl::gpu_time_ns([&] {
      frame.dispatch();
    });
    glFinish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (double(ns) * 1e-9 < 0.01 * wall) timer_ok = false;
    out.frame_seconds.push_back(double(ns) * 1e-9);
    out.wall_seconds.push_back(wall);
  }
  out.clock = timer_ok ? "gl_timer_query" : "wall_clock_glfinish";
  if (!timer_ok) out.frame_seconds = out.wall_seconds;
  out.hits = frame.hits();
  out.rgba = frame.rgba();
  out.primary_rays = n;
  for (const SsvHit& h : out.hits) {
    out.hit_pixels += h.hit;
    out.shadow_rays += req.shadows && h.hit && h.axis < 3;
    out.max_iterations = std::max<uint64_t>(out.max_iterations, h.iterations);
    out.bound_reached |= h.bound_reached != 0;
  }
  return out;
}

}  // namespace ssv
