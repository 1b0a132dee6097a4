#include "builders/voxelize/voxelize_triangle.h"

#include <cmath>

namespace ssv {

GridTriangle to_grid_space(const TriangleSoup& soup, size_t triangle, const GridSpec& grid) {
  const double scale = static_cast<double>(grid.resolution()) / grid.size;
  GridTriangle t;
  for (int i = 0; i < 3; ++i) {
    const auto& p = soup.vertices[soup.triangles[triangle][i]];
    for (int a = 0; a < 3; ++a) t.v[i][a] = (static_cast<double>(p[a]) - grid.origin[a]) * scale;
  }
  return t;
}

bool triangle_overlaps_voxel(const GridTriangle& t, int64_t x, int64_t y, int64_t z) {
  return vox::sat_overlaps(vox::make_core(t), x, y, z);
}

}  // namespace ssv

namespace ssv::vox {

TriCore make_core(const GridTriangle& t) {
  TriCore c;
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) c.V[i][a] = t.v[i][a];
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) c.e[i][a] = c.V[(i + 1) % 3][a] - c.V[i][a];
  c.n[0] = c.e[0][1] * c.e[1][2] - c.e[0][2] * c.e[1][1];
  c.n[1] = c.e[0][2] * c.e[1][0] - c.e[0][0] * c.e[1][2];
  c.n[2] = c.e[0][0] * c.e[1][1] - c.e[0][1] * c.e[1][0];
  return c;
}

namespace {

// Projections p0..p2 against the radius: separated iff the interval [min, max] lies
// strictly outside [-r, r]. A zero axis gives 0 against 0: never separates.
inline bool separated(double p0, double p1, double p2, double r) {
  const double mn = std::min(p0, std::min(p1, p2)), mx = std::max(p0, std::max(p1, p2));
  return mn > r || mx < -r;
}

}  // namespace

bool sat_overlaps(const TriCore& t, int64_t x, int64_t y, int64_t z) {
  const double c[3] = {static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5,
                       static_cast<double>(z) + 0.5};
  double q[3][3];  // vertices relative to the voxel centre
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) q[i][a] = t.V[i][a] - c[a];
  // Box normals.
  for (int a = 0; a < 3; ++a)
    if (separated(q[0][a], q[1][a], q[2][a], 0.5)) return false;
  // Triangle normal.
  {
    const double* n = t.n;
    const double r = 0.5 * (std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]));
    double p[3];
    for (int i = 0; i < 3; ++i) p[i] = n[0] * q[i][0] + n[1] * q[i][1] + n[2] * q[i][2];
    if (separated(p[0], p[1], p[2], r)) return false;
  }
  // Edge x box axis. e x X = (0, ez, -ey); e x Y = (-ez, 0, ex); e x Z = (ey, -ex, 0).
  for (int k = 0; k < 3; ++k) {
    const double ex = t.e[k][0], ey = t.e[k][1], ez = t.e[k][2];
    const double ax = std::fabs(ex), ay = std::fabs(ey), az = std::fabs(ez);
    {
      const double r = 0.5 * (az + ay);
      double p[3];
      for (int i = 0; i < 3; ++i) p[i] = ez * q[i][1] - ey * q[i][2];
      if (separated(p[0], p[1], p[2], r)) return false;
    }
    {
      const double r = 0.5 * (az + ax);
      double p[3];
      for (int i = 0; i < 3; ++i) p[i] = ex * q[i][2] - ez * q[i][0];
      if (separated(p[0], p[1], p[2], r)) return false;
    }
    {
      const double r = 0.5 * (ay + ax);
      double p[3];
      for (int i = 0; i < 3; ++i) p[i] = ey * q[i][0] - ex * q[i][1];
      if (separated(p[0], p[1], p[2], r)) return false;
    }
  }
  return true;
}

namespace {

constexpr double kU = 0x1p-53;  // unit roundoff

// A constraint a.c in [L, H], in the scan's (u, v, w) frame: outer (candidate) bounds
// Lo/Ho, inner (certain) bounds Li/Hi, interior (square inside the slab) bounds Lx/Hx.
struct Con {
  double au, av, aw;
  double Lo, Ho, Li, Hi, Lx, Hx;
};

struct Axis {
  double a[3];
  bool edge_w;  // an edge x (scan w) axis: bounds the projected triangle
};

inline void intersect(double* iv, double a, double b) {
  iv[0] = std::max(iv[0], a);
  iv[1] = std::min(iv[1], b);
}

}  // namespace

void prepare_scan(const TriCore& core, double extent, ScanSetup& s) {
  s.core = core;
  const auto& V = core.V;
  double vmax = 0;
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(V[i][a])) {
        s.valid = false;
        return;
      }
      vmax = std::max(vmax, std::fabs(V[i][a]));
    }
  s.valid = true;
  const double M = vmax + extent + 2.0;
  const double Tm = 256.0 * kU * M;  // margin per unit |a|_1
  const double* n = core.n;

  double ext[3];
  for (int a = 0; a < 3; ++a)
    ext[a] = std::max({V[0][a], V[1][a], V[2][a]}) - std::min({V[0][a], V[1][a], V[2][a]});
  int w = 0;
  if (n[0] != 0 || n[1] != 0 || n[2] != 0) {
    for (int a = 1; a < 3; ++a)
      if (std::fabs(n[a]) > std::fabs(n[w])) w = a;
  } else {
    for (int a = 1; a < 3; ++a)
      if (ext[a] > ext[w]) w = a;
  }
  // u: the axis along rows; the one with the smaller normal component, so the plane's
  // slope along rows is the smaller one and interior u-runs are long.
  int u = (w + 1) % 3, v = (w + 2) % 3;
  if (std::fabs(n[u]) > std::fabs(n[v])) std::swap(u, v);
  s.u = u, s.v = v, s.w = w;

  // The 13 axes, as the SAT forms them.
  Axis axes[13];
  int na = 0;
  for (int j = 0; j < 3; ++j) {
    axes[na] = {{0, 0, 0}, false};
    axes[na++].a[j] = 1;
  }
  axes[na++] = {{n[0], n[1], n[2]}, false};
  for (int k = 0; k < 3; ++k) {
    const double ex = core.e[k][0], ey = core.e[k][1], ez = core.e[k][2];
    axes[na++] = {{0, ez, -ey}, w == 0};
    axes[na++] = {{-ez, 0, ex}, w == 1};
    axes[na++] = {{ey, -ex, 0}, w == 2};
  }

  s.rowO[0] = s.rowI[0] = s.rowX[0] = -1e300;
  s.rowO[1] = s.rowI[1] = s.rowX[1] = 1e300;
  s.ncol = 0;
  s.nxcol = 0;
  int nw = 0;
  bool interior_ok = true;
  double lo_n = 0, hi_n = 0, tau_n = 0;
  for (int ai = 0; ai < na; ++ai) {
    const double* a = axes[ai].a;
    const bool edge_w = axes[ai].edge_w;
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) {
      if (edge_w) interior_ok = false;
      continue;
    }
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < 3; ++i) {
      const double p = a[0] * V[i][0] + a[1] * V[i][1] + a[2] * V[i][2];
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    }
    const double l1 = std::fabs(a[0]) + std::fabs(a[1]) + std::fabs(a[2]);
    const double r = 0.5 * l1, tau = l1 * Tm;
    if (ai == 3) lo_n = lo, hi_n = hi, tau_n = tau;
    Con c;
    c.au = a[u], c.av = a[v], c.aw = a[w];
    c.Lo = lo - r - tau, c.Ho = hi + r + tau;
    c.Li = lo - r + tau, c.Hi = hi + r - tau;
    c.Lx = lo + r + tau, c.Hx = hi - r - tau;
    if (c.aw != 0 && c.au == 0 && c.av == 0 && ai != w) {
      // Parallel to w: in exact arithmetic the same slab as box-w (c_w within the
      // triangle's w range +- 1/2), with the same margin tau/|a_w| = Tm. Redundant.
    } else if (c.aw != 0) {
      const double inv = 1.0 / c.aw;
      s.w_au[nw] = c.au, s.w_av[nw] = c.av, s.w_inv[nw] = inv;
      if (c.aw > 0) {
        s.w_loO[nw] = c.Lo, s.w_hiO[nw] = c.Ho, s.w_loI[nw] = c.Li, s.w_hiI[nw] = c.Hi;
      } else {
        s.w_loO[nw] = c.Ho, s.w_hiO[nw] = c.Lo, s.w_loI[nw] = c.Hi, s.w_hiI[nw] = c.Li;
      }
      ++nw;
    } else if (c.au != 0) {
      const int k = s.ncol++;
      s.col_inv[k] = 1.0 / c.au, s.col_av[k] = c.av;
      s.col_Lo[k] = c.Lo, s.col_Ho[k] = c.Ho, s.col_Li[k] = c.Li, s.col_Hi[k] = c.Hi;
    } else {
      // Depends on c_v only.
      const double inv = 1.0 / c.av;
      double o0 = c.Lo * inv, o1 = c.Ho * inv, i0 = c.Li * inv, i1 = c.Hi * inv;
      if (inv < 0) std::swap(o0, o1), std::swap(i0, i1);
      intersect(s.rowO, o0, o1);
      intersect(s.rowI, i0, i1);
    }
    if (edge_w) {
      if (c.au != 0) {
        const int k = s.nxcol++;
        s.xcol_inv[k] = 1.0 / c.au, s.xcol_av[k] = c.av, s.xcol_L[k] = c.Lx, s.xcol_H[k] = c.Hx;
      } else {
        const double inv = 1.0 / c.av;
        double x0 = c.Lx * inv, x1 = c.Hx * inv;
        if (inv < 0) std::swap(x0, x1);
        intersect(s.rowX, x0, x1);
      }
    }
  }
  // Order: constraints varying along rows (a_u != 0) first; the rest are folded per row.
  s.nw = nw;
  s.nwc = 0;
  for (int k = 0; k < nw; ++k)
    if (s.w_au[k] != 0) {
      std::swap(s.w_au[k], s.w_au[s.nwc]);
      std::swap(s.w_av[k], s.w_av[s.nwc]);
      std::swap(s.w_inv[k], s.w_inv[s.nwc]);
      std::swap(s.w_loO[k], s.w_loO[s.nwc]);
      std::swap(s.w_hiO[k], s.w_hiO[s.nwc]);
      std::swap(s.w_loI[k], s.w_loI[s.nwc]);
      std::swap(s.w_hiI[k], s.w_hiI[s.nwc]);
      ++s.nwc;
    }
  for (; nw < 8; ++nw) {
    s.w_au[nw] = 0, s.w_av[nw] = 0, s.w_inv[nw] = 1;
    s.w_loO[nw] = s.w_loI[nw] = -1e300;
    s.w_hiO[nw] = s.w_hiI[nw] = 1e300;
  }

  // Interior plane shortcut, with its error bound F (in w units).
  s.interior = false;
  s.planar_w = false;
  if (!interior_ok || n[w] == 0) return;
  const auto& e0 = core.e[0];
  const auto& e1 = core.e[1];
  auto eta = [&](int a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    return 5.0 * kU * (std::fabs(e0[b] * e1[c]) + std::fabs(e0[c] * e1[b]));
  };
  const double nw_abs = std::fabs(n[w]);
  const double eta_u = eta(u), eta_v = eta(v), eta_w = eta(w);
  if (!(eta_w <= 0.25 * nw_abs)) return;
  const double alpha = -n[u] / n[w], beta = -n[v] / n[w];
  const double rho_u = (std::fabs(n[u]) + eta_u) / (nw_abs - eta_w);
  const double rho_v = (std::fabs(n[v]) + eta_v) / (nw_abs - eta_w);
  const double Ka = (eta_u + eta_w * rho_u) / nw_abs + 2 * kU * std::fabs(alpha);
  const double Kb = (eta_v + eta_w * rho_v) / nw_abs + 2 * kU * std::fabs(beta);
  const double delta = Tm;
  const double F_cert = Ka * (ext[u] + 1) + Kb * (ext[v] + 1) + 0.5 * (Ka + Kb) + 3 * delta + 64 * kU * M;
  const double F_cand = (hi_n - lo_n + 2 * tau_n) / nw_abs + 64 * kU * M;
  const double F = 1.01 * std::max(F_cert, F_cand);
  if (!(F < 1e-3)) return;
  const double R = 0.5 * (1.0 + std::fabs(alpha) + std::fabs(beta));
  s.interior = true;
  s.alpha = alpha, s.beta = beta;
  s.V0u = V[0][u], s.V0v = V[0][v], s.V0w = V[0][w];
  // planar_w: the SAT's w-parallel axes decide like box-w (an exact power-of-two scaling
  // and monotone rounding); the guard keeps their products clear of underflow.
  s.planar_w = V[0][w] == V[1][w] && V[1][w] == V[2][w] && nw_abs >= 0x1p-800;
  for (int k = 0; k < 3; ++k)
    for (int a : {u, v})
      if (core.e[k][a] != 0 && std::fabs(core.e[k][a]) < 0x1p-800) s.planar_w = false;
  s.Ro = R + F;
  s.band = 4 * F;
}

}  // namespace ssv::vox
