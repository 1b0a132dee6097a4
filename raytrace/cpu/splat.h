#pragma once
// The splat pass for primary rays (C++ tracer only): the structure's nodes visited front
// to back from the eye, each projected to the pixels whose rays may enter it; a node small
// on screen (at most kSplatPixels pixels, or kSplatShallowPixels with a box shallow along
// the view) or at the brick level is splatted: each of
// those pixels whose ray enters its box cut by its slab (splat_slab.h; enlarged by a quarter
// voxel, the slab's entry by a sixteenth) keeps the least such entry time, less half a
// voxel, as its start (ssv_trace_from). The box splatted is
// that of the node's present children (of a brick, its non-empty 2^3 blocks): it holds
// all the node holds and lies inside the node, so what follows holds for it as for the
// node's, and rays start nearer their hit (conference 8K^3 `center`: 6.5 iterations a
// primary ray instead of 8.9). A node at least kBoxLevelsAbove levels above the bricks fills
// the box of its voxels instead (splat_boxes, built once per structure before the frames),
// which holds and lies inside the same: 4.6 iterations there, 5.7 instead of 12.2 at 64K^3. A
// pixel whose ray passes the node's box shrunk by a quarter voxel, having entered its
// region before it leaves that shrunk box, is closed: no later node can give it an earlier
// start, so a node whose pixels are all closed is skipped with its subtree.
//
// Why it is safe. Children are visited in the order near ^ j, j = 0..7 (near: the eye's
// side of the node's centre on each axis). A ray from the eye crosses each mid-plane at
// most once, from the eye's side to the other, so the set of far sides it is on only
// grows along it: a ray that meets two nodes meets them in the visit order. A closed
// pixel's ray really passes the interior of its closing box, inside node N (the shrinking
// absorbs the rounding of the float plane times, below 2^-6 voxel at 2^17 voxels), so it
// meets N before any node visited after N: a hit in such a node comes after the ray leaves
// the shrunk box, so after the entry the pixel keeps (at most its entry into N's region,
// which the closing test requires before that). A hit in a node visited before N lies in a
// splatted region (a box, cut by a slab that holds every voxel of its node) whose enlarged
// region the ray enters no later than the hit, and until it closes a pixel keeps the least
// entry over every region it touches. A pixel no region touched hits nothing (start +inf:
// the walk returns a miss at once). Nodes that cannot hold a pixel's ray are only skipped by a
// conservative rectangle (the clipped box's projection).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/cpu/splat_boxes.h"
#include "raytrace/cpu/splat_slab.h"
#include "raytrace/cpu/traversal.h"

namespace ssv::rt {

// A smaller node costs more visits than the walk's steps it saves, a larger one more
// steps. 32 was the fastest of 8 to 128 while a brick's empty voxels each took a pass of
// the walk's loop; with the brick walk (traverse.h, SSV_BRICK_WALK) the steps cost less,
// and 128 with the box table down to the level above the bricks gave the fastest frames
// of 32, 64, 128 and 256 with one or two levels boxed; stop 31 tried 64-256 again with
// the 4-wide fill (raytrace/profile_stops.md, "Stop 29" and "Stop 31"). Stop 34 split it
// by the box's depth: 64 was faster than 128 on the scanned meshes (their curved
// surfaces' boxes are deep: finer ones start the rays nearer) and slower in the
// interiors, where 256 was faster (a wall's box is shallow: its children start its
// pixels hardly later). So a node of at most kSplatShallowPixels pixels whose voxels' box
// is at most kShallowVoxels deep along the camera's axis is splatted too (nodes with a
// box in the table only: raytrace/profile_stops2.md, "Stop 34"). Stop 35 added boxes thin on an
// axis (at most kThinVoxels): a flat patch at any angle to the view, whose children's boxes
// would start its pixels hardly later however deep its box is along the view; such nodes
// are splatted up to kSplatThinPixels (raytrace/profile_stops2.md, "Stop 35").
constexpr int kSplatPixels = 64;
constexpr int kSplatShallowPixels = 512;
constexpr double kShallowVoxels = 16;
constexpr int kSplatThinPixels = 8192;
constexpr int64_t kThinVoxels = 4;
// The band's per-pixel buffers hold this many more, which the 4-wide fill reads past a
// row's last pixel (and masks out).
constexpr size_t kFillPad = 4;
// The closed bytes hold this many more, which the closed test's word reads of a tile's row
// read past the last row (and mask out).
constexpr size_t kClosedPad = 8;
static_assert(kClosedPad >= kFillPad);

// The mask of bytes first .. first + count - 1 (in memory order, 1 <= count, first + count
// <= 8) of a 64-bit word read from memory.
constexpr uint64_t byte_run(int first, int count) {
  const uint64_t run = ~uint64_t(0) >> (64 - 8 * count);
  if constexpr (std::endian::native == std::endian::little) return run << (8 * first);
  return (run << (64 - 8 * count)) >> (8 * first);
}
static_assert(byte_run(0, 8) == ~uint64_t(0) && byte_run(7, 1) != 0 && byte_run(2, 3) != byte_run(3, 3));

// A node's slab as the fill uses it (on: it has one): n the normal; a_lo and a_hi the
// planes n.x = lo and hi for the entry time, enlarged by a sixteenth of a voxel, x_lo and
// x_hi for the exit (whether the ray enters at all), by a quarter as the box; each less
// n.o. A ray whose |n.d| is below `guard` ignores the slab (its times would carry too much
// rounding).
struct FillSlab {
  bool on = false;
  float n[3] = {0, 0, 0};
  float a_lo = 0, a_hi = 0, x_lo = 0, x_hi = 0, guard = 0;
};

#if defined(__SSE2__)
// The splat's fill of pixels x0..x1 of one row, four at a time: the one-pixel fill's
// operations in the same order, its min and max as _mm_min_ps / _mm_max_ps with the
// operands swapped (std::min(a, b) is b < a ? b : a, _mm_min_ps(b, a) the same select,
// NaNs and zeros' signs included), so every start and closure is the one-pixel fill's
// (Splat.FourWideFillGivesTheOnePixelFillsStarts). Groups with a ray that does not move
// on an axis go to `one`, and the row's last group masks the lanes past x1.
template <class One, class Close>
inline void fill_4wide(const float elo[3], const float ehi[3], const float slo[3], const float shi[3], const FillSlab& sl,
                      size_t row, int x0, int x1, int y, float* fst, const uint8_t* cls, const float* vx, const float* vy,
                      const float* vz, const float* const dir[3], One&& one, Close&& close) {
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
  const float* const v[3] = {vx, vy, vz};
  for (int x = x0; x <= x1; x += 4) {
    const size_t p = row + size_t(x);
    // The lanes past x1 (the next pixels of the band, or its padding: the band's buffers
    // hold kFillPad more) are read but count as closed.
    const int in_row = x1 - x >= 3 ? 0xF : (1 << (x1 - x + 1)) - 1;
    uint32_t closed4;
    std::memcpy(&closed4, cls + p, 4);
    const int open4 = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_cvtsi32_si128(int(closed4)), _mm_setzero_si128())) & in_row;
    if (open4 == 0) continue;
    __m128 inv[3];
    int any_inf = 0;
    for (int a = 0; a < 3; ++a) {
      inv[a] = _mm_loadu_ps(v[a] + p);
      any_inf |= _mm_movemask_ps(_mm_cmpeq_ps(_mm_and_ps(inv[a], abs_mask), inf));
    }
    if (any_inf) {
      for (int k = 0; k < 4; ++k)
        if (in_row >> k & 1) one(p + size_t(k), x + k, y);
      continue;
    }
    __m128 tn = _mm_setzero_ps(), tf = inf, sn = _mm_setzero_ps(), sf = inf;
    for (int a = 0; a < 3; ++a) {
      const __m128 t1 = _mm_mul_ps(_mm_set1_ps(elo[a]), inv[a]), t2 = _mm_mul_ps(_mm_set1_ps(ehi[a]), inv[a]);
      tn = _mm_max_ps(_mm_min_ps(t2, t1), tn);
      tf = _mm_min_ps(_mm_max_ps(t2, t1), tf);
      const __m128 u1 = _mm_mul_ps(_mm_set1_ps(slo[a]), inv[a]), u2 = _mm_mul_ps(_mm_set1_ps(shi[a]), inv[a]);
      sn = _mm_max_ps(_mm_min_ps(u2, u1), sn);
      sf = _mm_min_ps(_mm_max_ps(u2, u1), sf);
    }
    if (sl.on) {
      const __m128 nd = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(sl.n[0]), _mm_loadu_ps(dir[0] + p)),
                                              _mm_mul_ps(_mm_set1_ps(sl.n[1]), _mm_loadu_ps(dir[1] + p))),
                                   _mm_mul_ps(_mm_set1_ps(sl.n[2]), _mm_loadu_ps(dir[2] + p)));
      const __m128 guard = _mm_cmpge_ps(_mm_and_ps(nd, abs_mask), _mm_set1_ps(sl.guard));
      const __m128 r = _mm_div_ps(_mm_set1_ps(1.0f), nd);
      const __m128 t1 = _mm_mul_ps(_mm_set1_ps(sl.a_lo), r), t2 = _mm_mul_ps(_mm_set1_ps(sl.a_hi), r);
      const __m128 x1 = _mm_mul_ps(_mm_set1_ps(sl.x_lo), r), x2 = _mm_mul_ps(_mm_set1_ps(sl.x_hi), r);
      tn = _mm_or_ps(_mm_and_ps(guard, _mm_max_ps(_mm_min_ps(t2, t1), tn)), _mm_andnot_ps(guard, tn));
      tf = _mm_or_ps(_mm_and_ps(guard, _mm_min_ps(_mm_max_ps(x2, x1), tf)), _mm_andnot_ps(guard, tf));
    }
    const int enter = _mm_movemask_ps(_mm_cmple_ps(tn, tf)) & open4;
    if (enter == 0) continue;
    alignas(16) float t[4];
    _mm_store_ps(t, _mm_min_ps(tn, _mm_loadu_ps(fst + p)));
    const int shut = enter & _mm_movemask_ps(_mm_and_ps(_mm_cmplt_ps(sn, sf), _mm_cmple_ps(tn, sf)));
    for (int k = 0; k < 4; ++k) {
      if ((enter >> k & 1) == 0) continue;
      fst[p + size_t(k)] = t[k];
      if (shut >> k & 1) close(p + size_t(k), x + k, y);
    }
  }
}
#endif

// Rows [y_begin, y_end) of the image: each band's pixels are its own, so bands may run on
// threads of their own.
template <class F>
void splat_rows(const Structure& s, const SplatCamera& c, std::span<const SsvRay> rays, int y_begin, int y_end,
                SplatScratch& scratch, std::span<float> start) {
  using T = Traversal<F>;
  const ssv_buf_t b{s.words().data()};
  const int levels = s.info().levels;
  const int W = c.width, H = c.height;
  if (W <= 0 || H <= 0 || rays.size() != size_t(W) * size_t(H) || start.size() != rays.size() || y_begin < 0 ||
      y_end > H || y_begin >= y_end)
    throw UsageError("splat: one ray and one start per pixel, and rows inside the image");
  constexpr float kOpen = std::numeric_limits<float>::infinity();
  const size_t p0 = size_t(y_begin) * W, np = size_t(y_end - y_begin) * W;
  // The band's buffers, kept across frames by the caller (fresh pages every frame cost
  // as much as the pass).
  std::vector<float>& first = scratch.first;
  std::vector<float>&ix = scratch.ix, &iy = scratch.iy, &iz = scratch.iz, &half_step = scratch.half_step;
  std::vector<float>&dx = scratch.dx, &dy = scratch.dy, &dz = scratch.dz;
  first.assign(np + kFillPad, kOpen);
  // The band's copies of the rays' reciprocals, which the fill reads pixel after pixel, and
  // each ray's start slack: half a voxel step on its major axis (the last pass below).
  // With fixed rays, made at the first call only: reading the frame's rays (40 bytes each)
  // cost the bunny's 2K^3 splat 2.4 ms of 18.6, the motorbike's 2.0 of 20.2.
  if (!scratch.fixed_rays || scratch.held_begin != y_begin || scratch.held_end != y_end || scratch.held_width != W) {
    scratch.held_end = scratch.held_begin;  // none held while the copies are made (an exception may stop them)
    ix.resize(np + kFillPad), iy.resize(np + kFillPad), iz.resize(np + kFillPad), half_step.resize(np);
    dx.resize(np + kFillPad), dy.resize(np + kFillPad), dz.resize(np + kFillPad);
    for (size_t i = np; i < np + kFillPad; ++i) ix[i] = iy[i] = iz[i] = dx[i] = dy[i] = dz[i] = 0.0f;
    scratch.d_max = 0;
    for (size_t i = 0; i < np; ++i) {
      const SsvRay& r = rays[p0 + i];
      if (r.ox != rays[0].ox || r.oy != rays[0].oy || r.oz != rays[0].oz) throw UsageError("splat: the rays must leave one eye");
      ix[i] = r.ix, iy[i] = r.iy, iz[i] = r.iz;
      dx[i] = r.dx, dy[i] = r.dy, dz[i] = r.dz;
      scratch.d_max = std::max({scratch.d_max, std::abs(r.dx), std::abs(r.dy), std::abs(r.dz)});
      half_step[i] = 0.5f * std::min({std::abs(r.ix), std::abs(r.iy), std::abs(r.iz)});
    }
    scratch.held_begin = y_begin, scratch.held_end = y_end, scratch.held_width = W;
  }
  std::vector<uint8_t>& closed_px = scratch.closed;
  closed_px.assign(np + kClosedPad, 0);
  constexpr int kTile = 8;
  const int tiles_x = (W + kTile - 1) / kTile;
  const int ty_begin = y_begin / kTile, tiles_y = (y_end - 1) / kTile - ty_begin + 1;
  std::vector<int>& open = scratch.open;
  open.resize(size_t(tiles_x) * size_t(tiles_y));
  // Each tile's pixels inside the band, all open.
  for (int ty = 0; ty < tiles_y; ++ty) {
    const int ya = std::max(y_begin, (ty_begin + ty) * kTile), yb = std::min(y_end, (ty_begin + ty + 1) * kTile);
    for (int tx = 0; tx < tiles_x; ++tx) open[size_t(ty) * tiles_x + size_t(tx)] = (yb - ya) * (std::min(W, (tx + 1) * kTile) - tx * kTile);
  }
  const float o[3] = {rays[0].ox, rays[0].oy, rays[0].oz};
  const double* e = c.eye;
  // Points of a pixel ray nearer than one voxel to the eye's plane lie within r_near of
  // the eye; a box that near is projected as the whole band.
  const double eps = 1.0, corner = std::sqrt(1 + c.th * c.th * (1 + c.aspect * c.aspect));
  const double r_near2 = (eps * corner) * (eps * corner);
  const double px_scale = 0.5 * W / (c.th * c.aspect), py_scale = 0.5 * H / c.th;
  // The pixels whose rays may pass the box: its corners in front of the eye's plane and
  // its edges' crossings of it, projected; pixel x's ray passes the image plane at x.
  auto rect = [&](const double lo[3], const double hi[3], int& x0, int& x1, int& y0, int& y1) -> bool {
    double dd = 0;
    for (int a = 0; a < 3; ++a) {
      const double g = std::max({lo[a] - e[a], 0.0, e[a] - hi[a]});
      dd += g * g;
    }
    if (dd <= r_near2) {
      x0 = 0, x1 = W - 1, y0 = y_begin, y1 = y_end - 1;
      return true;
    }
    double X[8], Y[8], Z[8];
    const double q[3] = {lo[0] - e[0], lo[1] - e[1], lo[2] - e[2]};
    X[0] = q[0] * c.r[0] + q[1] * c.r[1] + q[2] * c.r[2];
    Y[0] = q[0] * c.u[0] + q[1] * c.u[1] + q[2] * c.u[2];
    Z[0] = q[0] * c.f[0] + q[1] * c.f[1] + q[2] * c.f[2];
    for (int a = 0; a < 3; ++a) {
      const double w = hi[a] - lo[a];
      const int bit = 1 << a;
      for (int i = 0; i < bit; ++i)
        X[i | bit] = X[i] + w * c.r[a], Y[i | bit] = Y[i] + w * c.u[a], Z[i | bit] = Z[i] + w * c.f[a];
    }
    double sx0 = 1e300, sx1 = -1e300, sy0 = 1e300, sy1 = -1e300;
    bool any = false;
    auto add = [&](double x, double y, double z) {
      // One division a point (the rectangle is rounded out by 0.01 pixel below, far more
      // than the two roundings of x * (1 / z) against x / z).
      const double rz = 1.0 / z;
      sx0 = std::min(sx0, x * rz), sx1 = std::max(sx1, x * rz);
      sy0 = std::min(sy0, y * rz), sy1 = std::max(sy1, y * rz);
      any = true;
    };
    int front = 0;
    for (int i = 0; i < 8; ++i)
      if (Z[i] >= eps) add(X[i], Y[i], Z[i]), ++front;
    // An edge crosses the plane only between a corner in front of it and one behind.
    if (front > 0 && front < 8) {
      for (int i = 0; i < 8; ++i)
        for (int bit = 1; bit < 8; bit <<= 1) {
          const int j = i | bit;
          if (j == i || (Z[i] < eps) == (Z[j] < eps)) continue;
          const double u = (eps - Z[i]) / (Z[j] - Z[i]);
          add(X[i] + u * (X[j] - X[i]), Y[i] + u * (Y[j] - Y[i]), eps);
        }
    }
    if (!any) return false;
    const double fx0 = sx0 * px_scale + 0.5 * W - 0.5, fx1 = sx1 * px_scale + 0.5 * W - 0.5;
    const double fy0 = 0.5 * H - sy1 * py_scale - 0.5, fy1 = 0.5 * H - sy0 * py_scale - 0.5;
    if (fx1 < -1 || fy1 < y_begin - 1 || fx0 > W || fy0 > y_end) return false;
    x0 = int(std::max(0.0, std::ceil(fx0 - 0.01))), x1 = int(std::min(double(W - 1), std::floor(fx1 + 0.01)));
    y0 = int(std::max(double(y_begin), std::ceil(fy0 - 0.01))), y1 = int(std::min(double(y_end - 1), std::floor(fy1 + 0.01)));
    return x0 <= x1 && y0 <= y1;
  };
  // Whether every pixel of the rectangle is closed: tile by tile by their counts of open
  // pixels, pixel by pixel inside a tile that still has some.
  auto closed = [&](int x0, int x1, int y0, int y1) {
    for (int ty = y0 / kTile; ty <= y1 / kTile; ++ty)
      for (int tx = x0 / kTile; tx <= x1 / kTile; ++tx) {
        if (open[size_t(ty - ty_begin) * tiles_x + size_t(tx)] == 0) continue;
        const int ya = std::max(y0, ty * kTile), yb = std::min(y1, ty * kTile + kTile - 1);
        const int xa = std::max(x0, tx * kTile), xb = std::min(x1, tx * kTile + kTile - 1);
        // The tile's row as one word (the buffer holds kClosedPad more bytes), the bytes of
        // xa..xb selected: all closed when each of them is 1.
        const uint64_t sel = byte_run(xa - tx * kTile, xb - xa + 1);
        for (int y = ya; y <= yb; ++y) {
          uint64_t row;
          std::memcpy(&row, closed_px.data() + size_t(y - y_begin) * W + size_t(tx * kTile), 8);
          if ((row & sel) != (0x0101010101010101ull & sel)) return false;
        }
      }
    return true;
  };
  const bool wide = !scratch.one_pixel_fill;
  const float d_max = scratch.d_max;
  // slab: the node's in the walk's frame and world coordinates, or nullptr.
  auto fill = [&](const double lo[3], const double hi[3], const NodeSlab* slab, int x0, int x1, int y0, int y1) {
    float elo[3], ehi[3], slo[3], shi[3];  // the enlarged and shrunk planes, less the origin
    for (int a = 0; a < 3; ++a) {
      elo[a] = float(lo[a] - 0.25) - o[a], ehi[a] = float(hi[a] + 0.25) - o[a];
      slo[a] = float(lo[a] + 0.25) - o[a], shi[a] = float(hi[a] - 0.25) - o[a];
    }
    FillSlab sl;
    if (slab != nullptr && !slab->none()) {
      // Moved out by a margin of m voxels (m |n|_1 is the support along n of a cube of side
      // 2m) and by 2^-14 of the distance, far more than the rounding of n.d (at most
      // 3 u |n|_1 max|d|, so a relative 96 u where |n.d| passes the guard), of its reciprocal
      // and of the product. The entry needs little margin: a voxel of the node lies in the
      // slab, so no ray enters it before it enters the slab, and the start's half voxel
      // (below) takes the walk's own rounding as for the box; it keeps a sixteenth (a
      // quarter cost the bunny 2K^3 0.33 iterations a hit, raytrace/profile_stops2.md, "Stop 37").
      // The exit keeps the box's quarter: it decides whether the ray enters at all.
      const double l1 = double(slab->l1());
      const double no = double(slab->n[0]) * o[0] + double(slab->n[1]) * o[1] + double(slab->n[2]) * o[2];
      // (x 2^-14 and 2^-5: exact, as std::ldexp, without a library call a node.)
      auto out = [&](double a, double m) { return float(a - m * l1 - std::abs(a - m * l1) * 0x1p-14); };
      const double lo_o = double(slab->lo) - no, hi_o = -(double(slab->hi) - no);  // hi as -(-hi) below
      sl.on = true;
      for (int a = 0; a < 3; ++a) sl.n[a] = float(slab->n[a]);
      sl.a_lo = out(lo_o, 1.0 / 16), sl.a_hi = -out(hi_o, 1.0 / 16);
      sl.x_lo = out(lo_o, 0.25), sl.x_hi = -out(hi_o, 0.25);
      sl.guard = float(l1 * double(d_max) * 0x1p-5);
    }
    // The buffers through local pointers: a store to closed_px (bytes) may alias any
    // memory, so the vectors' own pointers, read through the closure, would be loaded again
    // at every pixel.
    float* const fst = first.data();
    uint8_t* const cls = closed_px.data();
    int* const opn = open.data();
    const float *const vx = ix.data(), *const vy = iy.data(), *const vz = iz.data();
    const float* const dir[3] = {dx.data(), dy.data(), dz.data()};
    const int yb = y_begin, w = W, tx_n = tiles_x;
    auto close = [&](size_t p, int x, int y) {
      cls[p] = 1;
      --opn[size_t(y / kTile - ty_begin) * tx_n + size_t(x / kTile)];
    };
    auto one = [&](size_t p, int x, int y) {
      if (cls[p]) return;
      const float inv[3] = {vx[p], vy[p], vz[p]};
      float tn = 0, tf = kOpen, sn = 0, sf = kOpen;
      bool miss = false, inside = true;
      for (int a = 0; a < 3; ++a) {
        if (std::isinf(inv[a])) {  // no motion on this axis: inside its slab or never
          if (elo[a] > 0 || ehi[a] < 0) miss = true;
          if (!(slo[a] < 0 && shi[a] > 0)) inside = false;
          continue;
        }
        const float t1 = elo[a] * inv[a], t2 = ehi[a] * inv[a];
        tn = std::max(tn, std::min(t1, t2));
        tf = std::min(tf, std::max(t1, t2));
        const float u1 = slo[a] * inv[a], u2 = shi[a] * inv[a];
        sn = std::max(sn, std::min(u1, u2));
        sf = std::min(sf, std::max(u1, u2));
      }
      if (sl.on) {
        const float nd = (sl.n[0] * dir[0][p] + sl.n[1] * dir[1][p]) + sl.n[2] * dir[2][p];
        if (std::abs(nd) >= sl.guard) {
          const float r = 1.0f / nd;
          const float t1 = sl.a_lo * r, t2 = sl.a_hi * r, x1 = sl.x_lo * r, x2 = sl.x_hi * r;
          tn = std::max(tn, std::min(t1, t2));
          tf = std::min(tf, std::max(x1, x2));
        }
      }
      if (miss || !(tn <= tf)) return;
      fst[p] = std::min(fst[p], tn);
      if (inside && sn < sf && tn <= sf) close(p, x, y);
    };
    for (int y = y0; y <= y1; ++y) {
      const size_t row = size_t(y - yb) * w;
#if defined(__SSE2__)
      if (wide) {
        fill_4wide(elo, ehi, slo, shi, sl, row, x0, x1, y, fst, cls, vx, vy, vz, dir, one, close);
        continue;
      }
#endif
      for (int x = x0; x <= x1; ++x) one(row + size_t(x), x, y);
    }
  };
  const int finest = levels - 2;
  const SplatBoxes* const boxes = scratch.boxes;
  // The actual slots of the node's present children; of a brick, of its non-empty 2^3 blocks.
  auto present = [&](int d, ssv_uint node, ssv_uint state) {
    ssv_uint stored = 0;  // by stored slot
    if (d == finest) {
      ssv_uint lo, hi;
      F::leaf(b, node, lo, hi);
      for (ssv_uint k = 0; k < 8; ++k) stored |= ssv_uint((((k < 4u ? lo : hi) >> (8u * (k & 3u))) & 0xFFu) != 0u) << k;
    } else {
      stored = F::child_mask(b, ssv_uint(d), node);
    }
    ssv_uint occ = 0;
    for (ssv_uint k = 0; k < 8; ++k) occ |= ((stored >> T::slot_of(state, k)) & 1u) << k;
    return occ;
  };
  uint64_t visits = 0;
  auto visit = [&](auto&& self, int d, ssv_uint node, ssv_uint state, uint32_t x, uint32_t y, uint32_t z) -> void {
    ++visits;
    const int64_t iside = int64_t(1) << (levels - d);
    const double side = double(iside);  // not std::ldexp: a library call a visit
    const double lo[3] = {x * side, y * side, z * side};
    const double hi[3] = {lo[0] + side, lo[1] + side, lo[2] + side};
    // The rectangle of the box a little larger than the one filled, for its rounding.
    const double rlo[3] = {lo[0] - 0.3, lo[1] - 0.3, lo[2] - 0.3}, rhi[3] = {hi[0] + 0.3, hi[1] + 0.3, hi[2] + 0.3};
    int x0, x1, y0, y1;
    if (!rect(rlo, rhi, x0, x1, y0, y1) || closed(x0, x1, y0, y1)) return;
    const double half = 0.5 * side;
    const int pixels = (x1 - x0 + 1) * (y1 - y0 + 1);
    bool splat = d == finest || pixels <= kSplatPixels;
    // Small enough for the shallow or the thin boxes' rule, if its box passes it.
    const bool shallow_size = scratch.shallow && pixels <= kSplatShallowPixels;
    const bool thin_size = scratch.thin && pixels <= kSplatThinPixels;
    if ((splat || shallow_size || thin_size) && d <= finest - kBoxLevelsAbove && boxes != nullptr) {
      // The box of the node's voxels (splat_boxes), through the node's transform.
      if (const SplatBoxes::Slot* v = boxes->find_slot(d, node)) {
        int64_t slo[3], shi[3], tlo[3], thi[3];
        unpack_box(v->box, iside, slo, shi);
        const AxisMap m = axis_map<T>(state);
        transform_box(m, iside, slo, shi, tlo, thi);
        double vlo[3], vhi[3], depth = 0;
        int64_t thin = iside;
        for (int a = 0; a < 3; ++a) {
          vlo[a] = lo[a] + double(tlo[a]), vhi[a] = lo[a] + double(thi[a]);
          depth += std::abs(c.f[a]) * double(thi[a] - tlo[a]);  // the box's extent along the camera's axis
          thin = std::min(thin, thi[a] - tlo[a]);
        }
        if (splat || (shallow_size && depth <= kShallowVoxels) || (thin_size && thin <= kThinVoxels)) {
          if (!scratch.slabs) return fill(vlo, vhi, nullptr, x0, x1, y0, y1);
          const NodeSlab sw = slab_in_walk_frame(v->slab, m, iside, x, y, z);
          return fill(vlo, vhi, &sw, x0, x1, y0, y1);
        }
      }
    }
    if (splat) {
      // Else the box of its present children (no table, or a brick): only then are they read.
      double vlo[3], vhi[3];
      const ssv_uint occ = present(d, node, state);
      for (int a = 0; a < 3; ++a) {
        const ssv_uint low = a == 0 ? 0x55u : (a == 1 ? 0x33u : 0x0Fu);  // slots on the low side of axis a
        vlo[a] = (occ & low) != 0u ? lo[a] : lo[a] + half;
        vhi[a] = (occ & ~low) != 0u ? hi[a] : hi[a] - half;
      }
      return fill(vlo, vhi, nullptr, x0, x1, y0, y1);
    }
    const ssv_uint near = (e[0] >= lo[0] + half ? 1u : 0u) | (e[1] >= lo[1] + half ? 2u : 0u) | (e[2] >= lo[2] + half ? 4u : 0u);
    // The children listed first and the loads of their table entries started, then each
    // visited in that order.
    ssv_uint ca[8], cn[8], cst[8];
    int nc = 0;
    for_each_child<F>(b, d, node, state, near, [&](ssv_uint a, ssv_uint child, ssv_uint cs) {
      ca[nc] = a, cn[nc] = child, cst[nc] = cs, ++nc;
    });
    if (boxes != nullptr && d + 1 <= finest - kBoxLevelsAbove)
      for (int k = 0; k < nc; ++k) boxes->prefetch(cn[k]);
    for (int k = 0; k < nc; ++k)
      self(self, d + 1, cn[k], cst[k], 2 * x + (ca[k] & 1), 2 * y + (ca[k] >> 1 & 1), 2 * z + (ca[k] >> 2));
  };
  visit(visit, 0, F::root(b), T::compose(0, F::root_tag(b)), 0, 0, 0);
  scratch.visits = visits;
  // Half a voxel before the entry (the time of half a step on the ray's major axis): slack
  // beyond the quarter voxel of the enlarged box, which alone absorbs the rounding of both
  // the entry and the walk's times (the splat tests pass without it, from eyes six grid
  // widths from a 2^18 grid, and fail with the start a fifth of a voxel later than the
  // enlarged box's entry). The beam's two voxels cost conference 8K^3 0.6 iterations a ray.
  // From the band's copies, not the rays: a frame's rays (40 bytes each) outgrow the
  // caches, and a pass over them cost the bunny's 2K^3 splat 1 ms of 22.
  for (size_t i = 0; i < np; ++i) start[p0 + i] = first[i] == kOpen ? kOpen : std::max(0.0f, first[i] - half_step[i]);
}

}  // namespace ssv::rt
