#include "raytrace/cpu/cpu_tracer.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <exception>
#include <mutex>
#include <thread>

#include "common/errors.h"
#include "raytrace/cpu/traversal.h"
#include "structures/registry.h"

namespace ssv {
namespace {

const FormatEntry& traced(const Structure& s) {
  const FormatEntry& e = format_entry(s.info().format);
  if (!e.traversable()) throw UsageError(std::string("the ") + e.name + " structure is storage-only and cannot be traced");
  return e;
}

void dispatch(const Structure& s, std::span<const SsvRay> rays, SsvHit* out, const float* tstart = nullptr) {
  traced(s).trace.rays(s, rays, out, tstart);
}

// Runs fn(begin, count) over [0, n) in chunks on `threads` threads.
template <class Fn>
void parallel_chunks(size_t n, int threads, Fn&& fn) {
  const size_t chunk = 1024;
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(chunk)) < n;) fn(i, std::min(chunk, n - i));
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace

SsvHit trace_ray(const Structure& s, const SsvRay& ray) {
  SsvHit h;
  dispatch(s, std::span<const SsvRay>(&ray, 1), &h);
  return h;
}

void trace_rays_into(const Structure& s, std::span<const SsvRay> rays, int threads, std::span<const float> tstart,
                     std::span<SsvHit> out) {
  if (!tstart.empty() && tstart.size() != rays.size()) throw UsageError("trace_rays: one start time per ray");
  if (out.size() != rays.size()) throw UsageError("trace_rays: one result per ray");
  traced(s);
  parallel_chunks(rays.size(), threads, [&](size_t i, size_t k) {
    dispatch(s, rays.subspan(i, k), out.data() + i, tstart.empty() ? nullptr : tstart.data() + i);
  });
}

std::vector<SsvHit> trace_rays(const Structure& s, std::span<const SsvRay> rays, int threads, std::span<const float> tstart) {
  std::vector<SsvHit> out(rays.size());
  trace_rays_into(s, rays, threads, tstart, out);
  return out;
}

BeamGrid beam_grid(const Structure& s) {
  BeamGrid g;
  const int levels = s.info().levels;
  g.depth = std::clamp(levels - 2, 0, BeamGrid::kMaxDepth);
  g.first = std::min(g.depth, BeamGrid::kFirstDepth);
  g.m = 1u << g.depth;
  g.side = float(uint64_t(1) << (levels - g.depth));
  for (int k = g.first; k <= g.depth; ++k) {
    const std::vector<uint32_t> level = traced(s).trace.occupancy(s, k);
    g.marked.insert(g.marked.end(), level.begin(), level.end());
  }
  return g;
}

std::vector<float> beam_starts(const BeamGrid& g, std::span<const SsvRay> tile_rays, int threads, const float* t0) {
  std::vector<float> out(tile_rays.size());
  rt::Beam::occ = g.marked.data();
  parallel_chunks(tile_rays.size(), threads, [&](size_t i, size_t k) {
    for (size_t j = i; j < i + k; ++j) out[j] = rt::Beam::ssv_beam(tile_rays[j], uint32_t(g.first), uint32_t(g.depth), g.side, t0 ? t0[j] : 0.0f);
  });
  return out;
}

SplatPass::SplatPass(const SplatCamera& c, int threads)
    : cam_(c), bands_(size_t(std::clamp(threads, 1, std::max(1, c.height)))) {}

const SplatBoxes::Slot* SplatBoxes::find_hashed(int depth, uint32_t node) const {
  const uint64_t k = key(depth, node);
  if (slots.empty()) return nullptr;
  const uint64_t mask = slots.size() - 1;
  for (uint64_t i = (k * 0x9E3779B97F4A7C15ull) >> 20 & mask;; i = (i + 1) & mask) {
    if (slots[i].key == k) return &slots[i];
    if (slots[i].key == 0) return nullptr;
  }
}

const uint64_t* SplatBoxes::find(int depth, uint32_t node) const {
  const Slot* e = find_slot(depth, node);
  return e ? &e->box : nullptr;
}

void SplatBoxes::reserve(size_t n) {
  if (count != 0 || !bucket.empty()) throw UsageError("splat boxes: reserve() before the first insert only");
  slots.assign(std::max<size_t>(1024, std::bit_ceil(2 * n + 2)), Slot{});
}

void SplatBoxes::insert(int depth, uint32_t node, uint64_t box, uint64_t slab) {
  if (!bucket.empty()) throw UsageError("splat boxes: an insert after finish()");
  if (2 * (count + 1) > slots.size()) {  // at most half full
    SplatBoxes bigger;
    bigger.slots.assign(std::max<size_t>(1024, 2 * slots.size()), Slot{});
    for (const Slot& e : slots)
      if (e.key) bigger.insert(int((e.key - 1) >> 32), uint32_t(e.key - 1), e.box);
    *this = std::move(bigger);
  }
  const uint64_t k = key(depth, node), mask = slots.size() - 1;
  uint64_t i = (k * 0x9E3779B97F4A7C15ull) >> 20 & mask;
  while (slots[i].key != 0 && slots[i].key != k) i = (i + 1) & mask;
  if (slots[i].key == 0) ++count;
  slots[i] = Slot{k, box, slab};
}

void SplatBoxes::finish() {
  if (!bucket.empty() || count == 0) return;
  auto node_of = [](const Slot& e) { return uint32_t(e.key - 1); };
  uint32_t top = 0;
  for (const Slot& e : slots)
    if (e.key) top = std::max(top, node_of(e));
  // About one entry a bucket: the least shift that gives at most `count` buckets. The
  // entries are placed by a counting sort on their bucket (order within one is free: a
  // lookup compares the whole key).
  shift = 0;
  while (shift < 31 && (uint64_t(top) >> shift) >= count) ++shift;  // 31 at most: a defined shift of 32 bits
  bucket.assign(size_t(top >> shift) + 2, 0);
  for (const Slot& e : slots)
    if (e.key) ++bucket[size_t(node_of(e) >> shift) + 1];
  for (size_t b = 1; b < bucket.size(); ++b) bucket[b] += bucket[b - 1];
  std::vector<Slot> placed(count);
  std::vector<uint32_t> next(bucket.begin(), bucket.end() - 1);
  for (const Slot& e : slots)
    if (e.key) placed[next[node_of(e) >> shift]++] = e;
  slots = std::move(placed);
}

std::shared_ptr<const SplatBoxes> splat_boxes_of(const Structure& s) {
  return std::make_shared<const SplatBoxes>(traced(s).trace.splat_boxes(s));
}

void SplatPass::prepare(const Structure& s, std::shared_ptr<const SplatBoxes> boxes) {
  boxes_ = std::move(boxes);
  prepared_ = boxes_ ? &s : nullptr;
}

void SplatPass::starts_into(const Structure& s, std::span<const SsvRay> rays, std::span<float> out) {
  if (bands_.empty()) throw UsageError("splat: a pass without a camera");
  for (SplatScratch& b : bands_) b.boxes = prepared_ == &s ? boxes_.get() : nullptr;
  const auto splat = traced(s).trace.splat;
  const int n = int(bands_.size()), h = cam_.height;
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::mutex m;
  auto band = [&](int k) {
    try {
      splat(s, cam_, rays, h * k / n, h * (k + 1) / n, bands_[size_t(k)], out);
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = std::current_exception();
    }
  };
  for (int k = 1; k < n; ++k) pool.emplace_back(band, k);
  band(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

SsvRay make_grid_ray(const GridSpec& g, const double origin[3], const double dir[3], double tmax) {
  const double k = double(g.resolution()) / g.size;
  SsvRay r;
  float o[3], d[3], inv[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = float((origin[a] - g.origin[a]) * k);
    d[a] = float(dir[a] * k);
    inv[a] = 1.0f / d[a];
  }
  r.ox = o[0], r.oy = o[1], r.oz = o[2];
  r.dx = d[0], r.dy = d[1], r.dz = d[2];
  r.ix = inv[0], r.iy = inv[1], r.iz = inv[2];
  r.tmax = float(tmax);
  return r;
}

}  // namespace ssv
