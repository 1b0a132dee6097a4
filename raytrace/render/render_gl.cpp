#include "raytrace/render/render_gl.h"

#include <GL/gl.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "common/errors.h"
#include "raytrace/gl/gl_compute.h"
#include "raytrace/gl/gl_context.h"
#include "structures/common/glsl_source.h"

namespace ssv {
namespace {

constexpr uint32_t kGroup = 64;

const char* layout_prefix(Format f) {
  switch (f) {
    case Format::kSvdag: return "svdag";
    case Format::kUssvdag: return "ussvdag";
    case Format::kEsvdag: return "esvdag";
    case Format::kSsvdag: return "ssvdag";
    case Format::kSvo: break;
  }
  throw UsageError("the pointerless SVO is storage-only and is not traced");
}

// #version, the shims, the buffers, the format's layout header and its bindings to the
// format interface, then the generic traversal (and, for the shading pass, shade.h).
std::string program_source(Format f, bool shading) {
  const std::string p = layout_prefix(f);
  std::string s =
      "#version 450 core\n"
      "layout(local_size_x = " + std::to_string(kGroup) + ") in;\n"
      "#define SSV_PRECISE precise\n"
      "#define SSV_INF uintBitsToFloat(0x7F800000u)\n"
      "#define SSV_TFUNC\n"
      "layout(std430, binding = 0) readonly buffer SsvWords { uint ssv_words[]; };\n";
  s += inline_embedded("raytrace/shaders/trace_types.h");
  s += "layout(std430, binding = 1) readonly buffer SsvRays { SsvRay ssv_rays[]; };\n"
       "layout(std430, binding = 2) buffer SsvHits { SsvHit ssv_hits[]; };\n"
       "layout(std430, binding = 3) buffer SsvRgba { uint ssv_rgba[]; };\n"
       "uniform uint u_levels;\n"
       "uniform uint u_count;\n";
  s += inline_embedded("structures/" + p + "/" + p + "_layout.h");
  s += "#define FMT_ROOT(b) " + p + "_root(b)\n"
       "#define FMT_ROOT_TAG(b) " + p + "_root_tag(b)\n"
       "#define FMT_CHILD_MASK(b, l, n) " + p + "_child_mask(b, l, n)\n"
       "#define FMT_CHILD(b, l, n, s, t) " + p + "_child(b, l, n, s, t)\n"
       "#define FMT_LEAF(b, n, lo, hi) " + p + "_leaf(b, n, lo, hi)\n";
  s += inline_embedded("raytrace/shaders/traverse.h");
  if (!shading) {
    s += "void main() {\n"
         "  uint i = gl_GlobalInvocationID.x;\n"
         "  if (i >= u_count) return;\n"
         "  ssv_hits[i] = ssv_trace(0u, u_levels, ssv_rays[i]);\n"
         "}\n";
    return s;
  }
  s += "uniform uint u_width;\n"
       "uniform uint u_height;\n"
       "uniform uint u_shadows;\n"
       "uniform vec3 u_origin;\n"
       "uniform vec3 u_light;\n"
       "uint g_lit;\n"
       "#define SSV_T(i) (ssv_hits[i].hit != 0u ? ssv_hits[i].t : -1.0)\n"
       "#define SSV_D(i, a) ((a) == 0 ? ssv_rays[i].dx : ((a) == 1 ? ssv_rays[i].dy : ssv_rays[i].dz))\n"
       "#define SSV_AXIS(i) ssv_hits[i].axis\n"
       "#define SSV_LIT(i) g_lit\n";
  s += inline_embedded("raytrace/shaders/shade.h");
  s += "void main() {\n"
       "  uint i = gl_GlobalInvocationID.x;\n"
       "  if (i >= u_count) return;\n"
       "  SsvHit h = ssv_hits[i];\n"
       "  g_lit = 1u;\n"
       "  if (u_shadows != 0u && h.hit != 0u && h.axis < 3u) {\n"
       "    SsvRay r = ssv_shadow_ray(ssv_rays[i], h.t, h.axis, u_light.x, u_light.y, u_light.z);\n"
       "    g_lit = ssv_trace(0u, u_levels, r).hit != 0u ? 0u : 1u;\n"
       "  }\n"
       "  ssv_rgba[i] = ssv_shade(i % u_width, i / u_width, u_width, u_height, u_origin.x, u_origin.y, u_origin.z,\n"
       "                         u_light.x, u_light.y, u_light.z);\n"
       "}\n";
  return s;
}

template <class T>
std::span<const uint32_t> as_words(const std::vector<T>& v) {
  static_assert(sizeof(T) % 4 == 0);
  return {reinterpret_cast<const uint32_t*>(v.data()), v.size() * sizeof(T) / 4};
}

}  // namespace

RenderOutput render_gl(const Structure& s, const RenderRequest& req) {
  const Format f = s.info().format;
  layout_prefix(f);
  gl::GlContext ctx;
  RenderOutput out;
  out.backend = "gl";
  out.device = ctx.renderer();
  out.driver = ctx.version() + " (" + ctx.platform() + ")";
  const GridSpec& g = s.info().grid;
  const auto rays = primary_rays(req.view, g, req.width, req.height);
  const auto light = view_light_grid(req.view, g);
  const auto origin = view_origin_grid(req.view, g);
  const uint32_t n = uint32_t(rays.size());
  static_assert(sizeof(SsvRay) == 40 && sizeof(SsvHit) == 32, "std430 layouts of SsvRay/SsvHit");

  gl::ComputeProgram trace(program_source(f, false), std::string(format_name(f)) + " primary rays");
  gl::ComputeProgram shade(program_source(f, true), std::string(format_name(f)) + " shadows and shading");
  // Uploaded once: the structure and the rays stay on the GPU for every frame.
  gl::StorageBuffer words(s.words());
  gl::StorageBuffer ray_buf(as_words(rays));
  auto hit_buf = gl::StorageBuffer::zeros(size_t(n) * sizeof(SsvHit) / 4);
  auto rgba_buf = gl::StorageBuffer::zeros(n);
  words.bind(0);
  ray_buf.bind(1);
  hit_buf.bind(2);
  rgba_buf.bind(3);
  for (auto* p : {&trace, &shade}) {
    p->set("u_levels", uint32_t(s.info().levels));
    p->set("u_count", n);
  }
  shade.set("u_width", uint32_t(req.width));
  shade.set("u_height", uint32_t(req.height));
  shade.set("u_shadows", uint32_t(req.shadows));
  shade.set("u_origin", glm::vec3(origin[0], origin[1], origin[2]));
  shade.set("u_light", glm::vec3(light[0], light[1], light[2]));
  const uint32_t groups = (n + kGroup - 1) / kGroup;
  // GL timer queries time the frame on the GPU. llvmpipe runs compute work inside the
  // dispatch call, outside the query, and reports ~0 ns; there the wall time of the
  // frame (ended by glFinish) is used instead, and the record says which clock it is.
  bool timer_ok = true;
  for (int fr = 0; fr < std::max(1, req.frames); ++fr) {
    const auto start = std::chrono::steady_clock::now();
    const uint64_t ns = gl::gpu_time_ns([&] {
      trace.dispatch(groups);
      shade.dispatch(groups);
    });
    glFinish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (double(ns) * 1e-9 < 0.01 * wall) timer_ok = false;
    out.frame_seconds.push_back(double(ns) * 1e-9);
    out.wall_seconds.push_back(wall);
  }
  out.clock = timer_ok ? "gl_timer_query" : "wall_clock_glfinish";
  if (!timer_ok) out.frame_seconds = out.wall_seconds;
  const auto hw = hit_buf.read();
  out.hits.resize(n);
  std::memcpy(out.hits.data(), hw.data(), size_t(n) * sizeof(SsvHit));
  out.rgba = rgba_buf.read();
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
