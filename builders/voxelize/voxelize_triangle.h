#pragma once
// Internal: one triangle against the voxel lattice. The predicate is the 13-axis
// separating-axis test (sat_overlaps). The scan enumerates exactly the voxels the predicate
// accepts, without testing every voxel of the bounding box:
//
// Every SAT axis a_k (computed once per triangle, the same vectors the SAT uses) gives a
// slab constraint on the voxel centre c:  lo_k - r_k <= a_k.c <= hi_k + r_k, where
// [lo_k, hi_k] is the triangle's projection and r_k = |a_k|_1 / 2 the cube's radius. The
// SAT is these 13 constraints evaluated in floating point, with an error below E_k =
// 8u|a_k|_1 M (M bounds every coordinate magnitude involved). The scan works with margins
// tau_k = 256u|a_k|_1 M >> E_k + its own rounding:
//  * candidates: all constraints hold widened by tau_k (a superset of the SAT's voxels);
//  * certain: all constraints hold narrowed by tau_k (the SAT accepts them for sure);
//  * the rest (within tau_k of some face of the constraint polytope) go to the SAT.
// Interior columns (the column's square lies inside the projected triangle with margin)
// use the plane alone: their w range is the plane's, and certainty follows from the
// shrunk cube (half side 1/2 - delta) meeting the exact triangle, which implies every SAT
// axis passes with margin delta*|a|_1 > E_k. The plane's own rounding (alpha, beta from
// the computed normal) is bounded per triangle; ill-conditioned triangles (slivers) skip
// this shortcut and use the general per-column constraint intersection everywhere.
// Two exact simplifications: an axis parallel to w gives the very slab of the box-w axis
// (dropped); for a triangle with all three w coordinates equal, a doubtful voxel of an
// interior column is decided by the box-w test alone, once per row (see resolve()).
// The error bounds, and so the exactness, hold while coordinates stay far below 2^50.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "builders/voxelize/voxelize.h"

namespace ssv::vox {

// Vertices, edges and normal exactly as the SAT uses them.
struct TriCore {
  double V[3][3];
  double e[3][3];  // e[i] = V[(i+1)%3] - V[i]
  double n[3];     // e[0] x e[1]
};

TriCore make_core(const GridTriangle& t);
// The SAT of `t` against the closed cube [x,x+1]x[y,y+1]x[z,z+1].
bool sat_overlaps(const TriCore& t, int64_t x, int64_t y, int64_t z);

// Per-triangle scan data. `extent` is the lattice size (all clip boxes lie in
// [0, extent)^3); it only enters the error bounds.
struct ScanSetup {
  TriCore core;
  bool valid = false;  // false: non-finite input, nothing to scan
  int u = 0, v = 1, w = 2;
  // Constraints depending on c_v only, folded into real intervals of c_v.
  double rowO[2], rowI[2], rowX[2];
  // Column constraints (a_w == 0, a_u != 0).
  int ncol = 0;
  double col_inv[13], col_av[13], col_Lo[13], col_Ho[13], col_Li[13], col_Hi[13];
  // Interior (square-inside-triangle) column constraints: the three edge x w axes.
  int nxcol = 0;
  double xcol_inv[3], xcol_av[3], xcol_L[3], xcol_H[3];
  // W constraints (a_w != 0), padded to 8 with vacuous ones; numerators pre-ordered so
  // that lower = (lo - t) * inv, upper = (hi - t) * inv with t = au*cu + av*cv.
  int nw = 0, nwc = 0;  // all; those with a_u != 0 (the first nwc)
  double w_au[8], w_av[8], w_inv[8], w_loO[8], w_hiO[8], w_loI[8], w_hiI[8];
  // Interior plane shortcut: w(c) = V0w + alpha (cu - V0u) + beta (cv - V0v).
  bool interior = false;
  // Ro: candidate half-range; a voxel within `band` of the candidate range's ends is
  // doubtful (band = 4F is twice the proven certain margin 2F).
  double alpha = 0, beta = 0, V0u = 0, V0v = 0, V0w = 0, Ro = 0, band = 0;
  bool planar_w = false;  // interior and V[0][w] == V[1][w] == V[2][w] exactly
};

void prepare_scan(const TriCore& core, double extent, ScanSetup& s);

inline int64_t ifloor(double x) {
  int64_t i = static_cast<int64_t>(x);
  return i - (x < static_cast<double>(i));
}
inline int64_t iceil(double x) {
  int64_t i = static_cast<int64_t>(x);
  return i + (x > static_cast<double>(i));
}
// Index range of lattice centres i + 0.5 inside [lo, hi], clipped to [c0, c1]. NaN-safe:
// a NaN bound widens the range (superset).
inline void centre_range(double lo, double hi, int64_t c0, int64_t c1, int64_t& i0, int64_t& i1) {
  const double f0 = static_cast<double>(c0) - 1.0, f1 = static_cast<double>(c1) + 1.0;
  if (!(lo >= f0)) lo = f0;
  if (!(lo <= f1)) lo = f1;
  if (!(hi <= f1)) hi = f1;
  if (!(hi >= f0)) hi = f0;
  i0 = std::max(c0, iceil(lo - 0.5));
  i1 = std::min(c1, ifloor(hi - 0.5));
}

// Clip box: inclusive voxel index ranges per axis (x, y, z).
struct ClipBox {
  int64_t lo[3], hi[3];
};

// Enumerates the voxels of the triangle inside `clip` as runs, through two callbacks:
// run.col(iu, iv, k0, k1): voxels with index iu on axis s.u, iv on s.v and k0..k1 on s.w;
// run.urun(iu0, iu1, iv, k0, k1): the same for every iu in iu0..iu1.
// kExact: the runs are exactly the SAT's voxels (doubtful ones tested). !kExact: the runs
// are a superset (all candidates, no SAT), used for binning.
template <bool kExact, class Run>
void scan_triangle(const ScanSetup& s, const ClipBox& clip, Run&& run) {
  if (!s.valid) return;
  const int U = s.u, Vx = s.v, W = s.w;
  const int64_t cu0 = clip.lo[U], cu1 = clip.hi[U], cw0 = clip.lo[W], cw1 = clip.hi[W];
  int64_t r0, r1;
  centre_range(s.rowO[0], s.rowO[1], clip.lo[Vx], clip.hi[Vx], r0, r1);
  int64_t xyz[3];
  auto test = [&](int64_t iu, int64_t iv, int64_t k) {
    xyz[U] = iu;
    xyz[Vx] = iv;
    xyz[W] = k;
    return sat_overlaps(s.core, xyz[0], xyz[1], xyz[2]);
  };
  // Emits candidates [o0,o1] of which [i0,i1] are certain (when col_cert).
  auto emit = [&](int64_t iu, int64_t iv, int64_t o0, int64_t o1, int64_t i0, int64_t i1, bool cert) {
    if (o0 > o1) return;
    if constexpr (!kExact) {
      (void)i0, (void)i1, (void)cert;
      run.col(iu, iv, o0, o1);
    } else {
      if (!cert) {
        i0 = o1 + 1;
        i1 = o1;
      } else {
        i0 = std::max(i0, o0);
        i1 = std::min(i1, o1);
        if (i0 > i1) i0 = o1 + 1, i1 = o1;
      }
      // doubtful before i0
      for (int64_t k = o0; k < i0; ++k)
        if (test(iu, iv, k)) run.col(iu, iv, k, k);
      if (i0 <= i1) run.col(iu, iv, i0, i1);
      for (int64_t k = std::max(i1 + 1, i0); k <= o1; ++k)
        if (test(iu, iv, k)) run.col(iu, iv, k, k);
    }
  };
  double tv[8];
  for (int64_t iv = r0; iv <= r1; ++iv) {
    const double cv = static_cast<double>(iv) + 0.5;
    const bool rin = cv >= s.rowI[0] && cv <= s.rowI[1];
    const bool rx = s.interior && cv >= s.rowX[0] && cv <= s.rowX[1];
    double ulo = -1e300, uhi = 1e300, uilo = -1e300, uihi = 1e300;
    for (int k = 0; k < s.ncol; ++k) {
      const double t = s.col_av[k] * cv, inv = s.col_inv[k];
      double a = (s.col_Lo[k] - t) * inv, b = (s.col_Ho[k] - t) * inv;
      if (inv < 0) std::swap(a, b);
      ulo = std::max(ulo, a);
      uhi = std::min(uhi, b);
      if constexpr (kExact) {
        double ai = (s.col_Li[k] - t) * inv, bi = (s.col_Hi[k] - t) * inv;
        if (inv < 0) std::swap(ai, bi);
        uilo = std::max(uilo, ai);
        uihi = std::min(uihi, bi);
      }
    }
    int64_t uo0, uo1;
    centre_range(ulo, uhi, cu0, cu1, uo0, uo1);
    if (uo0 > uo1) continue;
    int64_t ui0 = 1, ui1 = 0;
    if (kExact && rin) centre_range(uilo, uihi, cu0, cu1, ui0, ui1);
    int64_t ux0 = uo1 + 1, ux1 = uo1;
    if (rx) {
      double xlo = -1e300, xhi = 1e300;
      for (int k = 0; k < s.nxcol; ++k) {
        const double t = s.xcol_av[k] * cv, inv = s.xcol_inv[k];
        double a = (s.xcol_L[k] - t) * inv, b = (s.xcol_H[k] - t) * inv;
        if (inv < 0) std::swap(a, b);
        xlo = std::max(xlo, a);
        xhi = std::min(xhi, b);
      }
      centre_range(xlo, xhi, uo0, uo1, ux0, ux1);
      if (ux0 > ux1) ux0 = uo1 + 1, ux1 = uo1;
    }
    for (int k = 0; k < 8; ++k) tv[k] = s.w_av[k] * cv;
    // W constraints constant along the row (a_u == 0), folded once.
    double rlo = -1e300, rhi = 1e300, rli = -1e300, rhii = 1e300;
    for (int k = s.nwc; k < s.nw; ++k) {
      const double t = tv[k];
      rlo = std::max(rlo, (s.w_loO[k] - t) * s.w_inv[k]);
      rhi = std::min(rhi, (s.w_hiO[k] - t) * s.w_inv[k]);
      rli = std::max(rli, (s.w_loI[k] - t) * s.w_inv[k]);
      rhii = std::min(rhii, (s.w_hiI[k] - t) * s.w_inv[k]);
    }
    auto general = [&](int64_t iu) {
      const double cu = static_cast<double>(iu) + 0.5;
      const bool cert = kExact && iu >= ui0 && iu <= ui1;
      double lo = rlo, hi = rhi, li = rli, hii = rhii;
      if (cert) {
        for (int k = 0; k < s.nwc; ++k) {
          const double t = s.w_au[k] * cu + tv[k];
          lo = std::max(lo, (s.w_loO[k] - t) * s.w_inv[k]);
          hi = std::min(hi, (s.w_hiO[k] - t) * s.w_inv[k]);
          li = std::max(li, (s.w_loI[k] - t) * s.w_inv[k]);
          hii = std::min(hii, (s.w_hiI[k] - t) * s.w_inv[k]);
        }
      } else {
        for (int k = 0; k < s.nwc; ++k) {
          const double t = s.w_au[k] * cu + tv[k];
          lo = std::max(lo, (s.w_loO[k] - t) * s.w_inv[k]);
          hi = std::min(hi, (s.w_hiO[k] - t) * s.w_inv[k]);
        }
      }
      int64_t o0, o1, i0 = 1, i1 = 0;
      centre_range(lo, hi, cw0, cw1, o0, o1);
      if (o0 > o1) return;
      if (cert) centre_range(li, hii, cw0, cw1, i0, i1);
      emit(iu, iv, o0, o1, i0, i1, cert);
    };
    const int64_t left_end = std::min(uo1, ux0 - 1);
    for (int64_t iu = uo0; iu <= left_end; ++iu) general(iu);
    if (ux0 <= ux1) {
      // Interior: w range from the plane alone. Columns with the same certain range are
      // merged into u-runs; at most one voxel per end lies in the doubt band (width < 1).
      const double base = s.V0w + s.beta * (cv - s.V0v) - s.alpha * s.V0u;
      const double lo_off = -s.Ro - 0.5, hi_off = s.Ro - 0.5, band = s.band;
      int64_t ru0 = ux0, rk0 = 0, rk1 = -1;
      // alpha == 0: every column of the row has the same range; the first one stands for all.
      const int64_t ux_eval = s.alpha == 0 ? ux0 : ux1;
      for (int64_t iu = ux0; iu <= ux_eval; ++iu) {
        const double wc = base + s.alpha * (static_cast<double>(iu) + 0.5);
        const double lo = wc + lo_off, hi = wc + hi_off;
        const int64_t o0 = iceil(lo), o1 = ifloor(hi);
        int64_t c0 = std::max(o0, cw0), c1 = std::min(o1, cw1);
        if constexpr (kExact) {
          // A doubtful voxel k of column iu (of all columns iu..ux1 when alpha == 0).
          auto resolve = [&](int64_t k) {
            const int64_t last = s.alpha == 0 ? ux1 : iu;
            if (s.planar_w) {
              // All V_w equal: in an interior column the SAT reduces to the box-w axis
              // (the normal and the edge x u, edge x v axes are parallel to w and decide
              // the same; the in-plane axes pass by the interior margin).
              const double q = s.core.V[0][W] - (static_cast<double>(k) + 0.5);
              if (!(q > 0.5 || q < -0.5)) run.urun(iu, last, iv, k, k);
              return;
            }
            for (int64_t ju = iu; ju <= last; ++ju)
              if (test(ju, iv, k)) run.col(ju, iv, k, k);
          };
          if (static_cast<double>(o0) - lo < band) {
            if (o0 == c0 && o0 <= c1) resolve(o0);
            if (o0 == c0) ++c0;
          }
          if (hi - static_cast<double>(o1) < band && o1 >= c0) {
            if (o1 == c1) resolve(o1);
            if (o1 == c1) --c1;
          }
        }
        if (c0 > c1) c0 = 0, c1 = -1;
        if (c0 != rk0 || c1 != rk1) {
          if (rk0 <= rk1) run.urun(ru0, iu - 1, iv, rk0, rk1);
          ru0 = iu, rk0 = c0, rk1 = c1;
        }
      }
      if (rk0 <= rk1) run.urun(ru0, ux1, iv, rk0, rk1);
      for (int64_t iu = std::max(uo0, ux1 + 1); iu <= uo1; ++iu) general(iu);
    }
  }
}

}  // namespace ssv::vox
