#pragma once
// The C++ reference tracer: raytrace/shaders/traverse.h compiled as C++, once per
// format, over the same layout headers the GLSL tracer includes.
#include <cstdint>
#include <span>
#include <memory>
#include <vector>

#include "structures/structure.h"

namespace ssv::rt {
using uint = uint32_t;
#include "raytrace/shaders/trace_types.h"
}  // namespace ssv::rt

namespace ssv {

using rt::SsvHit;
using rt::SsvRay;
using rt::SsvWalk;

SsvHit trace_ray(const Structure& s, const SsvRay& ray);

// Traces many rays on `threads` threads; results in ray order. With tstart (one per
// ray), ray i starts at tstart[i], a time before which it is known to hit nothing.
std::vector<SsvHit> trace_rays(const Structure& s, std::span<const SsvRay> rays, int threads,
                               std::span<const float> tstart = {});
// The same into `out` (one per ray), which a caller tracing frame after frame keeps: a
// fresh result vector per frame costs its page faults and zeroing in every frame (a fifth
// of a 1280x720 frame of the bunny at 2K^3).
void trace_rays_into(const Structure& s, std::span<const SsvRay> rays, int threads, std::span<const float> tstart,
                     std::span<SsvHit> out);

// The beam pass (raytrace/shaders/beam.h): the structure's coarse cells at depths
// min(levels - 2, kFirstDepth) to min(levels - 2, kMaxDepth), each dilated, built once per
// structure; and the start time of each tile from its tile ray (raytrace/render/camera.h,
// beam_rays).
struct BeamGrid {
  static constexpr int kMaxDepth = 9;    // the finest level: 512^3 cells (17 MB)
  static constexpr int kFirstDepth = 4;  // where the walk starts (16^3)
  int first = 0;       // the coarsest level
  int depth = 0;       // the finest level
  uint32_t m = 1;      // cells per axis at the finest level
  float side = 1;      // voxels per cell side at the finest level
  std::vector<uint32_t> marked;  // levels first .. depth, in beam.h's layout
};
BeamGrid beam_grid(const Structure& s);
// t0: per tile ray, a time before which its rays are known to hit nothing (0 when null).
std::vector<float> beam_starts(const BeamGrid& g, std::span<const SsvRay> tile_rays, int threads, const float* t0 = nullptr);

// The splat pass for primary rays (raytrace/cpu/splat.h): their pinhole camera in grid
// space: eye, unit forward f, right r and up u; pixel (x, y)'s ray has the direction
// f + sx r + sy u, sx = (2 (x + 0.5) / width - 1) th aspect, sy = (1 - 2 (y + 0.5) / height) th.
struct SplatCamera {
  double eye[3] = {}, f[3] = {}, r[3] = {}, u[3] = {};
  double th = 1, aspect = 1;
  int width = 0, height = 0;
};
// The box of the voxels of the nodes some levels above the bricks, in the node's stored
// frame, by (depth, node): built before the frames (raytrace/cpu/splat.h, splat_boxes).
// A box packs its low and high corners per axis in units of max(1, side / 1024), rounded
// outwards (10 bits a low, 11 a high coordinate). Built in a hash table (the build looks
// up the nodes the DAG shares); finish() then groups the entries by node >> shift, in node
// order, with an index of the groups, so the splat's lookups, which follow the image and hence the nodes'
// storage order (ids in Morton order), read neighbouring entries: a hashed lookup was a
// cache miss each (the bunny's 8K^3 `overview` splat 23-24 ms with it, 18-19 without).
struct SplatBoxes {
  struct Slot {
    uint64_t key = 0;  // 0: empty
    uint64_t box = 0;
    uint64_t slab = 0;  // splat_slab.h's packed slab (0: none)
  };
  std::vector<Slot> slots;  // open addressing while built; then grouped by node >> shift
  std::vector<uint32_t> bucket;  // once finished: slots[bucket[b], bucket[b + 1]) have node >> shift == b
  int shift = 0;
  size_t count = 0;
  // The packed box of the node, or nullptr.
  const uint64_t* find(int depth, uint32_t node) const;
  const Slot* find_slot(int depth, uint32_t node) const {  // its box and slab, or nullptr
    if (bucket.empty()) return find_hashed(depth, node);
    const uint64_t k = key(depth, node);
    const size_t b = node >> shift;
    if (b + 1 >= bucket.size()) return nullptr;
    for (uint32_t i = bucket[b]; i < bucket[b + 1]; ++i)
      if (slots[i].key == k) return &slots[i];
    return nullptr;
  }
  // Starts the loads of find_slot(., node) once finished: the splat calls it for a node's
  // children before it visits them, so that their lookups (on a large table each a cache
  // miss) overlap instead of following one another.
  void prefetch(uint32_t node) const {
    const size_t b = node >> shift;
    if (b + 1 < bucket.size()) __builtin_prefetch(slots.data() + bucket[b]);
  }
  void reserve(size_t n);  // room for n entries without growing
  void insert(int depth, uint32_t node, uint64_t box, uint64_t slab = 0);  // before finish() only
  void finish();
  static uint64_t key(int depth, uint32_t node) { return ((uint64_t(depth) << 32) | node) + 1; }

 private:
  const Slot* find_hashed(int depth, uint32_t node) const;  // while built
};
// The node boxes of `s` (raytrace/cpu/splat.h, splat_boxes): from the structure alone, so
// one table serves every view of it.
std::shared_ptr<const SplatBoxes> splat_boxes_of(const Structure& s);
// What one band of rows of the splat pass works in, kept across frames.
struct SplatScratch {
  // first: each pixel's least entry; ix, iy, iz, half_step: copies of the band's rays'
  // reciprocals and start slacks (half a voxel step on the major axis).
  std::vector<float> first, ix, iy, iz, dx, dy, dz, half_step;
  float d_max = 0;  // the band's largest |direction component| (the slab's guard, splat.h)
  std::vector<uint8_t> closed;
  std::vector<int> open;
  const SplatBoxes* boxes = nullptr;  // the pass's, or none
  bool one_pixel_fill = false;         // the fill without its 4-wide path (tests compare the two)
  bool shallow = true;                 // nodes with shallow boxes splatted up to kSplatShallowPixels (splat.h)
  bool thin = true;                    // nodes with boxes thin on an axis splatted up to kSplatThinPixels
  bool slabs = true;                   // each boxed node's entry taken into its box and its slab (splat_slab.h)
  uint64_t visits = 0;                 // the nodes the last pass visited (projected)
  // The rays are the same at every call (SplatPass::set_fixed_rays): their copies above,
  // once made for rows [held_begin, held_end) of an image `held_width` wide, are kept.
  bool fixed_rays = false;
  int held_begin = 0, held_end = 0, held_width = 0;
};
// The splat pass of one camera: per pixel of its primary rays `rays` (row-major), a time
// before which the ray hits nothing, +inf where it hits nothing at all, into `out`; the
// image in `threads` bands of rows, each on a thread of its own.
class SplatPass {
 public:
  SplatPass() = default;
  SplatPass(const SplatCamera& c, int threads);
  // Uses the structure's node boxes (splat_boxes_of, built apart and timed by the caller,
  // shareable between the passes of several views); without them the pass fills each
  // node's present children's box.
  void prepare(const Structure& s, std::shared_ptr<const SplatBoxes> boxes);
  void starts_into(const Structure& s, std::span<const SsvRay> rays, std::span<float> out);
  // The fill one pixel at a time only (what the 4-wide fill is tested against).
  void set_one_pixel_fill(bool on) {
    for (SplatScratch& b : bands_) b.one_pixel_fill = on;
  }
  // Without the shallow boxes' rule (splat.h, kSplatShallowPixels): a node of more than
  // kSplatPixels pixels is splatted only by the thin boxes' rule (the same hits, other
  // starts; for comparisons).
  void set_shallow_rule(bool on) {
    for (SplatScratch& b : bands_) b.shallow = on;
  }
  // Without the thin boxes' rule (splat.h, kSplatThinPixels), likewise.
  void set_thin_rule(bool on) {
    for (SplatScratch& b : bands_) b.thin = on;
  }
  // Without the nodes' slabs (splat_slab.h): a boxed node's pixels enter its box alone,
  // likewise.
  void set_slab_rule(bool on) {
    for (SplatScratch& b : bands_) b.slabs = on;
  }
  // The nodes the last pass visited, all bands: what a visit's cost is counted against.
  uint64_t visits() const {
    uint64_t n = 0;
    for (const SplatScratch& b : bands_) n += b.visits;
    return n;
  }
  // The caller passes the same rays at every call (a view's primary rays, frame after
  // frame): the pass copies what it reads of them (the reciprocals, checked to leave one
  // eye) at the first call only; later calls read rays[0] and the count alone.
  void set_fixed_rays(bool on) {
    for (SplatScratch& b : bands_) b.fixed_rays = on, b.held_end = b.held_begin;
  }

 private:
  SplatCamera cam_;
  std::vector<SplatScratch> bands_;
  std::shared_ptr<const SplatBoxes> boxes_;
  const Structure* prepared_ = nullptr;
};

// A ray from world space into the structure's grid space, with its reciprocal direction.
SsvRay make_grid_ray(const GridSpec& g, const double origin[3], const double dir[3], double tmax);

}  // namespace ssv
