#include "raytrace/render/gl_frame.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include <cstring>
#include <string>

#include "common/errors.h"
#include "common/grid.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "structures/common/glsl_source.h"
#include "structures/common/layout_shim.h"
#include "structures/registry.h"

namespace ssv {
namespace {

constexpr uint32_t kGroup = GlFrameRenderer::kGroup;

// The registered layout header and its function prefix: what binds a format to the
// generic traversal in GLSL, as trace_with<F> does in C++.
const FormatEntry& traced_entry(Format f) {
  const FormatEntry& e = format_entry(f);
  if (!e.traversable()) throw UsageError(std::string("the ") + e.name + " structure is storage-only and is not traced");
  return e;
}

// #version, the shims, the buffers, the format's layout header and its bindings to the
// format interface, then the generic traversal (and, for the shading pass, shade.h).
// A structure larger than one storage buffer is split into up to kMaxChunks buffers of
// 2^chunk_shift words (bindings 0, 4, 5, 6), read through SSV_WORDS.
std::string words_source(size_t chunks, int chunk_shift) {
  if (chunks <= 1) return "layout(std430, binding = 0) readonly buffer SsvWords { uint ssv_words[]; };\n";
  std::string s;
  for (size_t c = 0; c < chunks; ++c)
    s += "layout(std430, binding = " + std::to_string(c == 0 ? 0 : 3 + c) + ") readonly buffer SsvWords" +
         std::to_string(c) + " { uint ssv_words" + std::to_string(c) + "[]; };\n";
  s += "uint ssv_words_at(uint i) {\n"
       "  uint c = i >> " + std::to_string(chunk_shift) + "u;\n"
       "  uint o = i & " + std::to_string((1u << chunk_shift) - 1) + "u;\n";
  for (size_t c = 0; c + 1 < chunks; ++c) s += "  if (c == " + std::to_string(c) + "u) return ssv_words" + std::to_string(c) + "[o];\n";
  s += "  return ssv_words" + std::to_string(chunks - 1) + "[o];\n}\n#define SSV_WORDS(i) ssv_words_at(i)\n";
  return s;
}

// The beam pass (raytrace/shaders/beam.h): one invocation per tile ray, writing the
// tile's start time (round 0), then one per sub-tile ray, starting at its tile's start and
// writing its own (round 1). It reads no structure words, only the marked coarse cells.
std::string beam_source(int round) {
  std::string s =
      "#version 450 core\n"
      "layout(local_size_x = " + std::to_string(kGroup) + ") in;\n"
      "#define SSV_PRECISE precise\n"
      "#define SSV_INF uintBitsToFloat(0x7F800000u)\n"
      "#define SSV_TFUNC\n";
  s += inline_embedded("raytrace/shaders/trace_types.h");
  s += "layout(std430, binding = 8) readonly buffer SsvBeamOcc { uint ssv_beam_occ[]; };\n"
       "layout(std430, binding = 9) readonly buffer SsvTileRays { SsvRay ssv_tile_rays[]; };\n"
       "layout(std430, binding = 10) buffer SsvTileStart { float ssv_tile_start[]; };\n"
       "layout(std430, binding = 11) readonly buffer SsvSubRays { SsvRay ssv_sub_rays[]; };\n"
       "layout(std430, binding = 12) buffer SsvSubStart { float ssv_sub_start[]; };\n"
       "uniform uint u_tiles;\n"
       "uniform uint u_tiles_x;\n"
       "uniform uint u_subtiles_x;\n"
       "uniform uint u_first;\n"
       "uniform uint u_depth;\n"
       "uniform float u_side;\n"
       "#define SSV_BEAM_OCC(i) ssv_beam_occ[i]\n";
  s += inline_embedded("raytrace/shaders/beam.h");
  const std::string k = std::to_string(kBeamTile / kBeamSubTile) + "u";
  s += "void main() {\n"
       "  uint i = gl_GlobalInvocationID.x;\n"
       "  if (i >= u_tiles) return;\n";
  if (round == 0)
    s += "  ssv_tile_start[i] = ssv_beam(ssv_tile_rays[i], u_first, u_depth, u_side, 0.0);\n";
  else
    s += "  uint tile = (i / u_subtiles_x / " + k + ") * u_tiles_x + (i % u_subtiles_x) / " + k + ";\n"
         "  ssv_sub_start[i] = ssv_beam(ssv_sub_rays[i], u_first, u_depth, u_side, ssv_tile_start[tile]);\n";
  s += "}\n";
  return s;
}

static_assert(SSV_HEAD_WORDS >= 2u + 4u * unsigned(kMaxLevels), "the head holds every layout's level table");

// The structure's head (layout_shim.h) as constants of the program, zero past a buffer
// shorter than it (the layouts read only words the buffer has, so both tracers see the
// same values). The program is compiled for one structure anyway; as constants, the
// compiler folds the level count and the flags into the format's code (Mesa llvmpipe,
// conference 8K^3: SSVDAG's frames 0.82 of their time with the head as a uniform array,
// raytrace/README.md).
std::string head_source(std::span<const uint32_t> words) {
  std::string s = "const uint ssv_head[" + std::to_string(SSV_HEAD_WORDS) + "] = uint[](";
  for (size_t i = 0; i < SSV_HEAD_WORDS; ++i) s += (i ? ", " : "") + std::to_string(i < words.size() ? words[i] : 0u) + "u";
  return s + ");\n#define SSV_HEAD(i) ssv_head[i]\n";
}

std::string program_source(const Structure& st, Format f, bool shading, size_t chunks, int chunk_shift, bool beam = false) {
  const FormatEntry& e = traced_entry(f);
  const std::string p = e.layout_prefix;
  std::string s =
      "#version 450 core\n"
      "layout(local_size_x = " + std::to_string(kGroup) + ") in;\n"
      "#define SSV_PRECISE precise\n"
      "#define SSV_INF uintBitsToFloat(0x7F800000u)\n"
      "#define SSV_TFUNC\n"
      "#define SSV_INOUT(T) inout T\n" + words_source(chunks, chunk_shift);
  s += inline_embedded("raytrace/shaders/trace_types.h");
  s += "layout(std430, binding = 1) readonly buffer SsvRays { SsvRay ssv_rays[]; };\n"
       "layout(std430, binding = 2) buffer SsvHits { SsvHit ssv_hits[]; };\n"
       "layout(std430, binding = 3) buffer SsvRgba { uint ssv_rgba[]; };\n"
       "uniform uint u_levels;\n"
       "uniform uint u_count;\n" +
       head_source(st.words());
  s += inline_embedded(e.layout_header);
  s += "#define FMT_ROOT(b) " + p + "_root(b)\n"
       "#define FMT_ROOT_TAG(b) " + p + "_root_tag(b)\n"
       "#define FMT_HAS_CHILD(b, l, n, s) " + p + "_has_child(b, l, n, s)\n"
       "#define FMT_CHILD(b, l, n, s, t) " + p + "_child(b, l, n, s, t)\n"
       "#define FMT_LEAF(b, n, lo, hi) " + p + "_leaf(b, n, lo, hi)\n";
  if (e.transforms)
    s += "#define FMT_COMPOSE(state, tag) " + p + "_compose(state, tag)\n"
         "#define FMT_SLOT(state, a) " + p + "_slot(state, a)\n";
  s += inline_embedded("raytrace/shaders/traverse.h");
  if (!shading && beam) {
    s += "layout(std430, binding = 12) readonly buffer SsvSubStart { float ssv_sub_start[]; };\n"
         "uniform uint u_width;\n"
         "uniform uint u_subtiles_x;\n"
         "void main() {\n"
         "  uint i = gl_GlobalInvocationID.x;\n"
         "  if (i >= u_count) return;\n"
         "  uint tile = (i / u_width / " + std::to_string(kBeamSubTile) + "u) * u_subtiles_x + (i % u_width) / " +
         std::to_string(kBeamSubTile) + "u;\n"
         "  ssv_hits[i] = ssv_trace_from(0u, u_levels, ssv_rays[i], ssv_sub_start[tile]);\n"
         "}\n";
    return s;
  }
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
       "layout(std430, binding = 7) buffer SsvLit { uint ssv_lit[]; };\n"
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
       "    ssv_lit[i] = g_lit;\n"
       "  } else {\n"
       "    ssv_lit[i] = 0u;\n"
       "  }\n"
       "  ssv_rgba[i] = ssv_shade(i % u_width, i / u_width, u_width, u_height, u_origin.x, u_origin.y, u_origin.z,\n"
       "                         u_light.x, u_light.y, u_light.z);\n"
       "}\n";
  return s;
}

static_assert(sizeof(SsvRay) == 40 && sizeof(SsvHit) == 32, "std430 layouts of SsvRay/SsvHit");
constexpr size_t kRayWords = sizeof(SsvRay) / 4, kHitWords = sizeof(SsvHit) / 4;

uint32_t checked_pixels(int width, int height) {
  if (width <= 0 || height <= 0) throw UsageError("image size must be positive");
  const uint64_t n = uint64_t(width) * uint64_t(height);
  if (n > uint64_t(UINT32_MAX) - kGroup) throw UsageError("image of " + std::to_string(n) + " pixels: too large");
  return uint32_t(n);
}

// Validates the format before any GL work, so an untraced format is a usage error.
Format traced_format(const Structure& s) {
  traced_entry(s.info().format);
  return s.info().format;
}

constexpr size_t kMaxChunks = 4;

// The chunk size: the largest power of two of words under the driver's storage block
// limit (or under $SSVDAG_GL_MAX_BUFFER_WORDS, to exercise splitting on small scenes).
int chunk_shift_for() {
  uint64_t limit = uint64_t(gl::max_storage_block_bytes()) / 4;
  if (const char* e = std::getenv("SSVDAG_GL_MAX_BUFFER_WORDS")) limit = std::min<uint64_t>(limit, std::strtoull(e, nullptr, 10));
  int shift = 0;
  while (shift < 31 && (uint64_t(2) << shift) <= limit) ++shift;
  return shift;
}

size_t chunk_count(const Structure& s, int shift) {
  const size_t words = s.words().size();
  const size_t chunks = (words + (size_t(1) << shift) - 1) >> shift;
  if (chunks > kMaxChunks)
    throw gl::GpuError("structure of " + std::to_string(words * 4) + " bytes does not fit " + std::to_string(kMaxChunks) +
                       " storage buffers of " + std::to_string((uint64_t(4) << shift)) + " bytes (the driver's limit)");
  return std::max<size_t>(chunks, 1);
}

std::vector<gl::StorageBuffer> upload_chunks(const Structure& s, int shift) {
  std::vector<gl::StorageBuffer> out;
  const auto w = s.words();
  const size_t n = chunk_count(s, shift), size = size_t(1) << shift;
  for (size_t c = 0; c < n; ++c) out.emplace_back(w.subspan(c * size, std::min(size, w.size() - c * size)));
  return out;
}

bool same_rays(const View& a, const View& b) {
  return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fov_y_deg == b.fov_y_deg;
}

}  // namespace

void check_gl_traceable(Format f) { traced_entry(f); }

GlFrameRenderer::GlFrameRenderer(const Structure& s, int width, int height, bool beam)
    : format_(traced_format(s)),
      beam_on_(beam),
      levels_(s.info().levels),
      grid_(s.info().grid),
      width_(width),
      height_(height),
      chunk_shift_(chunk_shift_for()),
      trace_(program_source(s, format_, false, chunk_count(s, chunk_shift_), chunk_shift_, beam),
             std::string(format_name(format_)) + " primary rays"),
      shade_(program_source(s, format_, true, chunk_count(s, chunk_shift_), chunk_shift_),
             std::string(format_name(format_)) + " shadows and shading"),
      // Uploaded once: the structure stays on the GPU for every frame.
      words_(upload_chunks(s, chunk_shift_)),
      rays_(gl::StorageBuffer::zeros(size_t(checked_pixels(width, height)) * kRayWords)),
      hits_(gl::StorageBuffer::zeros(size_t(pixels()) * kHitWords)),
      rgba_(gl::StorageBuffer::zeros(pixels())),
      lit_(gl::StorageBuffer::zeros(pixels())) {
  for (auto* p : {&trace_, &shade_}) {
    p->set("u_levels", uint32_t(levels_));
    p->set("u_count", pixels());
  }
  shade_.set("u_width", uint32_t(width_));
  shade_.set("u_height", uint32_t(height_));
  if (beam_on_) {
    // Built once per structure, on the CPU through the same format interface, as the
    // structure's words are uploaded once.
    const auto t0 = std::chrono::steady_clock::now();
    const BeamGrid g = beam_grid(s);
    beam_setup_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    beam_cells_ = g.m;
    beam_coarsest_cells_ = 1u << g.first;
    beam_side_ = g.side;
    beam_occ_ = gl::StorageBuffer(g.marked);
    for (int round = 0; round < 2; ++round) {
      auto& p = beam_[round];
      p.emplace(beam_source(round), std::string(format_name(format_)) + " beam pass, round " + std::to_string(round));
      p->set("u_first", uint32_t(g.first));
      p->set("u_depth", uint32_t(g.depth));
      p->set("u_side", g.side);
    }
    set_tile_uniforms();
  }
}

void GlFrameRenderer::set_tile_uniforms() {
  const BeamTiles t = beam_tiles(width_, height_, kBeamTile), u = beam_tiles(width_, height_, kBeamSubTile);
  tiles_ = uint32_t(t.x) * uint32_t(t.y);
  subtiles_ = uint32_t(u.x) * uint32_t(u.y);
  trace_.set("u_width", uint32_t(width_));
  trace_.set("u_subtiles_x", uint32_t(u.x));
  beam_[0]->set("u_tiles", tiles_);
  beam_[1]->set("u_tiles", subtiles_);
  beam_[1]->set("u_tiles_x", uint32_t(t.x));
  beam_[1]->set("u_subtiles_x", uint32_t(u.x));
  tile_rays_ = gl::StorageBuffer::zeros(size_t(tiles_) * kRayWords);
  tile_start_ = gl::StorageBuffer::zeros(tiles_);
  sub_rays_ = gl::StorageBuffer::zeros(size_t(subtiles_) * kRayWords);
  sub_start_ = gl::StorageBuffer::zeros(subtiles_);
}

void GlFrameRenderer::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  const uint32_t n = checked_pixels(width, height);
  // Allocate first: on failure the renderer keeps its old size.
  auto rays = gl::StorageBuffer::zeros(size_t(n) * kRayWords);
  auto hits = gl::StorageBuffer::zeros(size_t(n) * kHitWords);
  auto rgba = gl::StorageBuffer::zeros(n);
  auto lit = gl::StorageBuffer::zeros(n);
  rays_ = std::move(rays);
  hits_ = std::move(hits);
  rgba_ = std::move(rgba);
  lit_ = std::move(lit);
  width_ = width;
  height_ = height;
  rays_valid_ = false;
  for (auto* p : {&trace_, &shade_}) p->set("u_count", n);
  shade_.set("u_width", uint32_t(width_));
  shade_.set("u_height", uint32_t(height_));
  if (beam_on_) set_tile_uniforms();
}

bool GlFrameRenderer::upload_rays(const View& v) {
  if (rays_valid_ && same_rays(v, rays_view_)) return false;
  const auto rays = primary_rays(v, grid_, width_, height_);
  rays_.upload({reinterpret_cast<const uint32_t*>(rays.data()), rays.size() * kRayWords});
  if (beam_on_) {
    const BeamRays b = beam_rays(v, grid_, width_, height_, beam_side_);
    tile_rays_.upload({reinterpret_cast<const uint32_t*>(b.tiles.data()), b.tiles.size() * kRayWords});
    sub_rays_.upload({reinterpret_cast<const uint32_t*>(b.subtiles.data()), b.subtiles.size() * kRayWords});
  }
  rays_view_ = v;
  rays_valid_ = true;
  return true;
}

void GlFrameRenderer::prepare(const View& v, bool shadows) {
  upload_rays(v);
  const auto origin = view_origin_grid(v, grid_);
  const auto light = view_light_grid(v, grid_);
  shade_.set("u_shadows", uint32_t(shadows));
  shade_.set("u_origin", glm::vec3(origin[0], origin[1], origin[2]));
  shade_.set("u_light", glm::vec3(light[0], light[1], light[2]));
  for (size_t c = 0; c < words_.size(); ++c) words_[c].bind(c == 0 ? 0 : uint32_t(3 + c));
  rays_.bind(1);
  hits_.bind(2);
  rgba_.bind(3);
  lit_.bind(7);
  if (beam_on_) {
    beam_occ_.bind(8);
    tile_rays_.bind(9);
    tile_start_.bind(10);
    sub_rays_.bind(11);
    sub_start_.bind(12);
  }
}

void GlFrameRenderer::dispatch() const {
  const uint32_t groups = (pixels() + kGroup - 1) / kGroup;
  if (beam_on_) {
    beam_[0]->dispatch((tiles_ + kGroup - 1) / kGroup);
    beam_[1]->dispatch((subtiles_ + kGroup - 1) / kGroup);
  }
  trace_.dispatch(groups);
  shade_.dispatch(groups);
}

void GlFrameRenderer::render(const View& v, bool shadows) {
  prepare(v, shadows);
  dispatch();
}

std::vector<uint32_t> GlFrameRenderer::rgba() const { return rgba_.read(); }

std::vector<uint8_t> GlFrameRenderer::lit() const {
  const auto w = lit_.read();
  return std::vector<uint8_t>(w.begin(), w.begin() + pixels());
}

std::vector<SsvHit> GlFrameRenderer::hits() const {
  const auto w = hits_.read();
  std::vector<SsvHit> out(pixels());
  std::memcpy(out.data(), w.data(), size_t(pixels()) * sizeof(SsvHit));
  return out;
}

}  // namespace ssv
