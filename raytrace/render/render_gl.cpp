#include "raytrace/render/render_gl.h"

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
  GlFrameRenderer frame(s, req.width, req.height, req.beam);
  out.beam = frame.beam();
  out.beam_cells = frame.beam_cells();
  out.beam_coarsest_cells = frame.beam_coarsest_cells();
  out.beam_setup_seconds = frame.beam_setup_seconds();
  frame.upload_rays(req.view);
  frame.prepare(req.view, req.shadows);
  const uint32_t n = frame.pixels();
  // GL timer queries time each frame on the GPU: GL_TIME_ELAPSED, or, where the driver
  // reports it implausibly small (llvmpipe runs compute work outside it: ~1 ns), the
  // GL_TIMESTAMP pair around it. The record says which clock was used.
  bool elapsed_ok = true;
  std::vector<double> elapsed, stamps;
  for (int fr = 0; fr < std::max(1, req.frames); ++fr) {
    const auto start = std::chrono::steady_clock::now();
    gl::TimerQuery q;
    q.begin();
    frame.dispatch();
    q.end();
    elapsed.push_back(double(q.elapsed_ns()) * 1e-9);
    stamps.push_back(double(q.timestamp_ns()) * 1e-9);
    out.wall_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (elapsed.back() < 0.01 * stamps.back()) elapsed_ok = false;
  }
  out.clock = elapsed_ok ? "gl_time_elapsed" : "gl_timestamp";
  out.frame_seconds = elapsed_ok ? elapsed : stamps;
  out.hits = frame.hits();
  out.rgba = frame.rgba();
  out.lit = frame.lit();
  out.lit_pixels = uint64_t(std::count(out.lit.begin(), out.lit.end(), uint8_t(1)));
  out.primary_rays = n;
  for (const SsvHit& h : out.hits) {
    out.hit_pixels += h.hit;
    out.shadow_rays += req.shadows && h.hit && h.axis < 3;
    out.max_iterations = std::max<uint64_t>(out.max_iterations, h.iterations);
    out.primary_iterations += h.iterations;
    out.bound_reached |= h.bound_reached != 0;
  }
  return out;
}

}  // namespace ssv
