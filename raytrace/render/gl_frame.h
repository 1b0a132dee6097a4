#pragma once
// The GL frame of a structure, reusable across frames and cameras: the traversal and
// shading sources compiled as two compute programs (primary rays; shadow rays and
// deferred shading), the structure and the per-pixel buffers kept on the GPU. The
// headless backend (render_gl) and the interactive viewer (ssvdag view) both trace
// through it, so they run the same programs on the same rays.
//
// Everything acts on the GL context current on the calling thread when the object is
// made (a headless EGL GlContext, or a window's context); keep that context current while
// using it and destroy the renderer before the context.
#include <cstdint>
#include <optional>
#include <vector>

#include "raytrace/gl/gl_compute.h"
#include "raytrace/render/camera.h"
#include "structures/structure.h"

namespace ssv {

// The GL tracer handles every format but the storage-only SVO: throws UsageError for it.
void check_gl_traceable(Format f);

class GlFrameRenderer {
 public:
  static constexpr uint32_t kGroup = 64;  // compute work-group size

  // Compiles both programs for s's format, uploads s's words and allocates the ray, hit
  // and RGBA buffers of a width x height image. Throws UsageError for a format that is
  // not traced and GpuError for what the GPU cannot do (a structure over the driver's
  // storage block limit, a shader that does not compile).
  // With `beam`, primary rays start where the beam pass (raytrace/shaders/beam.h) says:
  // the same hits, fewer steps; its coarse grid is built here, once.
  GlFrameRenderer(const Structure& s, int width, int height, bool beam = true);
  GlFrameRenderer(const GlFrameRenderer&) = delete;
  GlFrameRenderer& operator=(const GlFrameRenderer&) = delete;

  // Re-allocates the per-pixel buffers for a new image size (a no-op for the same size);
  // the next upload_rays then uploads.
  void resize(int width, int height);
  // Computes and uploads the primary rays of v unless the rays on the GPU already are v's
  // (same eye, target, up and field of view, same image size). Returns whether it did.
  bool upload_rays(const View& v);
  // Everything before the dispatches: upload_rays(v), the camera origin, the light and
  // the shadow switch, and this renderer's buffers bound at bindings 0..3 and 7.
  void prepare(const View& v, bool shadows);
  // The frame's GPU work on what prepare() set: the primary-ray dispatch, then shadows and
  // shading. Does not wait for the GPU.
  void dispatch() const;
  // prepare(v, shadows) then dispatch().
  void render(const View& v, bool shadows);

  // Read-backs of the last frame (they wait for it): packed RGBA8 (R in the low byte),
  // row-major, y down; and the primary hit of every pixel.
  std::vector<uint32_t> rgba() const;
  std::vector<SsvHit> hits() const;
  // Per pixel: 1 where a shadow ray was traced and reached the light (binding 7).
  std::vector<uint8_t> lit() const;
  // The RGBA buffer itself, for a display that copies it on the GPU.
  const gl::StorageBuffer& rgba_buffer() const { return rgba_; }

  int width() const { return width_; }
  int height() const { return height_; }
  uint32_t pixels() const { return uint32_t(width_) * uint32_t(height_); }
  Format format() const { return format_; }
  int levels() const { return levels_; }
  const GridSpec& grid() const { return grid_; }
  bool beam() const { return beam_on_; }
  uint32_t beam_cells() const { return beam_cells_; }
  uint32_t beam_coarsest_cells() const { return beam_coarsest_cells_; }
  double beam_setup_seconds() const { return beam_setup_seconds_; }

 private:
  void set_tile_uniforms();
  Format format_;
  bool beam_on_;
  int levels_;
  GridSpec grid_;
  int width_ = 0, height_ = 0;
  int chunk_shift_;  // words per structure buffer: 2^chunk_shift_ (before the programs)
  gl::ComputeProgram trace_, shade_;
  std::vector<gl::StorageBuffer> words_;  // the structure, split when over the driver's limit
  gl::StorageBuffer rays_, hits_, rgba_, lit_;
  // The beam pass: its programs (tiles, then sub-tiles), marked cells (binding 8), tile
  // rays (9) and starts (10), sub-tile rays (11) and starts (12).
  std::optional<gl::ComputeProgram> beam_[2];
  gl::StorageBuffer beam_occ_ = gl::StorageBuffer::zeros(1), tile_rays_ = gl::StorageBuffer::zeros(1),
                    tile_start_ = gl::StorageBuffer::zeros(1), sub_rays_ = gl::StorageBuffer::zeros(1),
                    sub_start_ = gl::StorageBuffer::zeros(1);
  uint32_t tiles_ = 0, subtiles_ = 0, beam_cells_ = 0, beam_coarsest_cells_ = 0;
  float beam_side_ = 1;
  double beam_setup_seconds_ = 0;
  bool rays_valid_ = false;
  View rays_view_;  // the camera of the rays on the GPU, when rays_valid_
};

}  // namespace ssv
