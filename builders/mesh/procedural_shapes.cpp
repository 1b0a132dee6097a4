#include "builders/mesh/procedural_shapes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace ssv::proc {

namespace {

constexpr double kPi = std::numbers::pi;

// cos/sin of 2*pi*j/n for j in [0, n), n a multiple of 4, built so that the table is exactly
// symmetric under the axis mirrors and the quarter turns (cos(pi/2) is 0, not 6e-17).
std::vector<glm::dvec2> circle_table(int n) {
  const int quarter = n / 4;
  std::vector<glm::dvec2> first(static_cast<size_t>(quarter));
  for (int j = 0; j < quarter; ++j) {
    if (2 * j <= quarter) {
      const double a = 2.0 * kPi * j / n;
      first[j] = {std::cos(a), std::sin(a)};
    }
  }
  first[0] = {1.0, 0.0};
  for (int j = 0; j < quarter; ++j)
    if (2 * j > quarter) first[j] = {first[quarter - j].y, first[quarter - j].x};
  std::vector<glm::dvec2> table(static_cast<size_t>(n));
  for (int q = 0; q < 4; ++q)
    for (int j = 0; j < quarter; ++j) {
      glm::dvec2 v = first[j];
      for (int r = 0; r < q; ++r) v = {-v.y, v.x};  // +90 degrees
      table[q * quarter + j] = v;
    }
  return table;
}

double snap(double v, double scale) { return std::abs(v) < 1e-12 * scale ? 0.0 : v; }

glm::dvec3 any_perpendicular(const glm::dvec3& t) {
  const glm::dvec3 h = std::abs(t.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
  return glm::normalize(h - t * glm::dot(t, h));
}

// Rotation of v about unit axis b by angle with cos c and sin s (Rodrigues).
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& b, double c, double s) {
  return v * c + glm::cross(b, v) * s + b * (glm::dot(b, v) * (1.0 - c));
}

// Reserves room for `extra` more elements, keeping geometric growth (an exact reserve on
// every append would reallocate each time).
template <class T>
void grow(std::vector<T>& v, size_t extra) {
  if (v.size() + extra > v.capacity()) v.reserve(std::max(v.size() + extra, 2 * v.capacity()));
}

}  // namespace

// ---- SplitMix64 ----

uint64_t SplitMix64::next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

glm::dvec3 SplitMix64::unit_vector() {
  for (;;) {
    const glm::dvec3 v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    const double l2 = glm::dot(v, v);
    if (l2 > 1e-4 && l2 <= 1.0) return v / std::sqrt(l2);
  }
}

// ---- Xform ----

Xform Xform::translate(const glm::dvec3& d) {
  Xform x;
  x.t = d;
  return x;
}

Xform Xform::scale(const glm::dvec3& s) {
  Xform x;
  x.m = glm::dmat3(0.0);
  x.m[0][0] = s.x;
  x.m[1][1] = s.y;
  x.m[2][2] = s.z;
  return x;
}

Xform Xform::rotate_y(int quarter_turns) {
  const int q = ((quarter_turns % 4) + 4) % 4;
  const double c[4] = {1, 0, -1, 0};
  const double s[4] = {0, 1, 0, -1};
  Xform x;
  x.m = glm::dmat3(0.0);
  // Rows: x' = c x + s z, y' = y, z' = -s x + c z  (m[column][row]).
  x.m[0][0] = c[q];
  x.m[2][0] = s[q];
  x.m[1][1] = 1;
  x.m[0][2] = -s[q];
  x.m[2][2] = c[q];
  return x;
}

Xform Xform::mirror(int axis) {
  Xform x;
  x.m[axis][axis] = -1.0;
  return x;
}

Xform Xform::frame(const glm::dvec3& origin, const glm::dvec3& axis) {
  const glm::dvec3 a = glm::normalize(axis);
  const glm::dvec3 u = any_perpendicular(a);
  const glm::dvec3 w = glm::cross(u, a);
  Xform x;
  x.m = glm::dmat3(u, a, w);
  x.t = origin;
  return x;
}

Xform operator*(const Xform& a, const Xform& b) {
  Xform x;
  x.m = a.m * b.m;
  x.t = a.m * b.t + a.t;
  return x;
}

// ---- Mesh ----

uint32_t Mesh::add_vertex(const glm::dvec3& p) {
  vertices.push_back(p);
  return static_cast<uint32_t>(vertices.size() - 1);
}

void Mesh::add_triangle_facing(uint32_t a, uint32_t b, uint32_t c, const glm::dvec3& outward) {
  const glm::dvec3 n = glm::cross(vertices[b] - vertices[a], vertices[c] - vertices[a]);
  if (glm::dot(n, outward) >= 0.0)
    add_triangle(a, b, c);
  else
    add_triangle(a, c, b);
}

void Mesh::add_quad_facing(uint32_t a, uint32_t b, uint32_t c, uint32_t d, const glm::dvec3& outward) {
  add_triangle_facing(a, b, c, outward);
  add_triangle_facing(a, c, d, outward);
}

void Mesh::append(const Mesh& src, const Xform& x) {
  const uint32_t base = static_cast<uint32_t>(vertices.size());
  grow(vertices, src.vertices.size());
  for (const auto& v : src.vertices) vertices.push_back(x.apply(v));
  const bool flip = x.mirrors();
  grow(triangles, src.triangles.size());
  for (const auto& t : src.triangles) {
    if (flip)
      triangles.push_back({base + t[0], base + t[2], base + t[1]});
    else
      triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
}

namespace {
std::vector<std::array<float, 3>> to_float(const std::vector<glm::dvec3>& v) {
  std::vector<std::array<float, 3>> out(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    out[i] = {static_cast<float>(v[i].x), static_cast<float>(v[i].y), static_cast<float>(v[i].z)};
  return out;
}
}  // namespace

TriangleSoup Mesh::to_soup() const& {
  TriangleSoup soup;
  soup.vertices = to_float(vertices);
  soup.triangles = triangles;
  return soup;
}

TriangleSoup Mesh::to_soup() && {
  TriangleSoup soup;
  soup.vertices = to_float(vertices);
  std::vector<glm::dvec3>().swap(vertices);
  soup.triangles = std::move(triangles);
  return soup;
}

// ---- Primitives ----

int segments_for(double radius, double edge, int min_segments) {
  const double raw = std::ceil(2.0 * kPi * radius / edge);
  int n = raw > 1024.0 ? 1024 : static_cast<int>(raw);
  n = std::max(n, std::max(min_segments, 4));
  n = (n + 3) / 4 * 4;
  return std::min(n, 1024);
}

int pieces_for(double length, double edge, int min_pieces) {
  const double raw = std::ceil(length / edge);
  const int n = raw > 4096.0 ? 4096 : static_cast<int>(raw);
  return std::max(n, min_pieces);
}

void add_box(Mesh& m, const glm::dvec3& lo, const glm::dvec3& hi, const Xform& x) {
  Mesh b;
  b.vertices.reserve(8);
  for (int i = 0; i < 8; ++i)
    b.add_vertex({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Faces as corner-index quads around their boundary, with the outward axis.
  b.add_quad_facing(0, 2, 6, 4, {-1, 0, 0});
  b.add_quad_facing(1, 3, 7, 5, {1, 0, 0});
  b.add_quad_facing(0, 1, 5, 4, {0, -1, 0});
  b.add_quad_facing(2, 3, 7, 6, {0, 1, 0});
  b.add_quad_facing(0, 1, 3, 2, {0, 0, -1});
  b.add_quad_facing(4, 5, 7, 6, {0, 0, 1});
  m.append(b, x);
}

Mesh revolve(std::span<const glm::dvec2> profile, int segments, bool closed_loop) {
  if (profile.size() < 2 || segments < 4 || segments % 4 != 0)
    throw std::invalid_argument("revolve: bad profile or segment count");
  const auto table = circle_table(segments);
  const size_t n = profile.size();
  Mesh m;
  std::vector<uint32_t> base(n);
  std::vector<bool> pole(n, false);
  for (size_t i = 0; i < n; ++i) {
    const auto [r, h] = std::pair{profile[i].x, profile[i].y};
    pole[i] = !closed_loop && r == 0.0 && (i == 0 || i + 1 == n);
    base[i] = static_cast<uint32_t>(m.vertices.size());
    if (pole[i]) {
      m.add_vertex({0.0, h, 0.0});
    } else {
      for (int j = 0; j < segments; ++j) m.add_vertex({r * table[j].x, h, r * table[j].y});
    }
  }
  auto idx = [&](size_t i, int j) { return pole[i] ? base[i] : base[i] + static_cast<uint32_t>(j % segments); };
  const size_t bands = closed_loop ? n : n - 1;
  for (size_t i = 0; i < bands; ++i) {
    const size_t k = (i + 1) % n;
    for (int j = 0; j < segments; ++j) {
      const uint32_t a = idx(i, j), b = idx(i, j + 1), c = idx(k, j), d = idx(k, j + 1);
      if (!pole[i]) m.add_triangle(a, c, b);
      if (!pole[k]) m.add_triangle(b, c, d);
    }
  }
  return m;
}

void profile_arc(std::vector<glm::dvec2>& out, const glm::dvec2& centre, double rx, double ry, double a0,
                 double a1, double edge, bool include_first) {
  const double scale = std::max(rx, ry);
  const int k = pieces_for(scale * std::abs(a1 - a0), edge, 2);
  for (int i = include_first ? 0 : 1; i <= k; ++i) {
    const double a = a0 + (a1 - a0) * i / k;
    out.push_back(centre + glm::dvec2(rx * snap(std::cos(a), 1.0), ry * snap(std::sin(a), 1.0)));
  }
}

Mesh cylinder(double radius, double height, double edge, bool caps) {
  std::vector<glm::dvec2> p;
  if (caps) p.push_back({0.0, 0.0});
  p.push_back({radius, 0.0});
  p.push_back({radius, height});
  if (caps) p.push_back({0.0, height});
  return revolve(p, segments_for(radius, edge));
}

Mesh sphere(double radius, double edge) {
  std::vector<glm::dvec2> p;
  profile_arc(p, {0.0, 0.0}, radius, radius, -kPi / 2, kPi / 2, edge, true);
  return revolve(p, segments_for(radius, edge));
}

Mesh torus(double major, double minor, double edge) {
  std::vector<glm::dvec2> p;
  profile_arc(p, {major, 0.0}, minor, minor, 0.0, 2.0 * kPi, edge, true);
  p.pop_back();  // the loop closes on the first point
  return revolve(p, segments_for(major + minor, edge), true);
}

Mesh vessel(double radius, double height, double edge) {
  std::vector<glm::dvec2> p = {{0.0, 0.0}, {radius, 0.0}, {radius, height}};
  profile_arc(p, {0.0, height}, radius, radius / 2, 0.0, kPi / 2, edge, false);
  return revolve(p, segments_for(radius, edge));
}

Mesh drum(double radius, double length, double edge) {
  std::vector<glm::dvec2> p;
  profile_arc(p, {0.0, 0.0}, radius, radius / 2, -kPi / 2, 0.0, edge, true);
  profile_arc(p, {0.0, length}, radius, radius / 2, 0.0, kPi / 2, edge, true);
  return revolve(p, segments_for(radius, edge));
}

Mesh pipe_run(std::span<const glm::dvec3> points, double radius, double bend_radius, double edge, bool caps) {
  const size_t n = points.size();
  if (n < 2) throw std::invalid_argument("pipe_run: fewer than two points");
  const int segs = segments_for(radius, edge);
  const auto table = circle_table(segs);
  Mesh m;
  std::vector<uint32_t> ring_base;
  glm::dvec3 last_centre{};
  auto emit = [&](const glm::dvec3& c, const glm::dvec3& u, const glm::dvec3& w) {
    if (!ring_base.empty() && glm::length(c - last_centre) < 1e-9) return;
    ring_base.push_back(static_cast<uint32_t>(m.vertices.size()));
    for (int j = 0; j < segs; ++j) m.add_vertex(c + radius * (table[j].x * u + table[j].y * w));
    last_centre = c;
  };
  std::vector<glm::dvec3> dir(n - 1);
  std::vector<double> len(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    len[i] = glm::length(points[i + 1] - points[i]);
    if (!(len[i] > 0.0)) throw std::invalid_argument("pipe_run: repeated point");
    dir[i] = (points[i + 1] - points[i]) / len[i];
  }
  glm::dvec3 u = any_perpendicular(dir[0]);
  glm::dvec3 w = glm::cross(dir[0], u);
  emit(points[0], u, w);
  for (size_t i = 1; i + 1 < n; ++i) {
    const glm::dvec3 d0 = dir[i - 1], d1 = dir[i];
    const double cos_t = std::clamp(glm::dot(d0, d1), -1.0, 1.0);
    if (cos_t > 1.0 - 1e-12) continue;  // straight through
    const double theta = std::acos(cos_t);
    const double half_tan = std::tan(theta / 2);
    const double avail_prev = (i == 1 ? 1.0 : 0.5) * len[i - 1];
    const double avail_next = (i + 2 == n ? 1.0 : 0.5) * len[i];
    const double tlen = std::min({bend_radius * half_tan, 0.999 * avail_prev, 0.999 * avail_next});
    const double r_bend = tlen / half_tan;
    const glm::dvec3 nrm = glm::normalize(d1 - d0 * cos_t);
    const glm::dvec3 axis = glm::normalize(glm::cross(d0, nrm));
    const glm::dvec3 start = points[i] - d0 * tlen;
    const glm::dvec3 centre = start + nrm * r_bend;
    const int k = pieces_for((r_bend + radius) * theta, edge, 3);
    for (int j = 0; j <= k; ++j) {
      const double phi = theta * j / k;
      const double c = std::cos(phi), s = std::sin(phi);
      emit(centre + rotate(-nrm * r_bend, axis, c, s), rotate(u, axis, c, s), rotate(w, axis, c, s));
    }
    const double c = std::cos(theta), s = std::sin(theta);
    u = rotate(u, axis, c, s);
    w = rotate(w, axis, c, s);
  }
  emit(points[n - 1], u, w);
  for (size_t r = 0; r + 1 < ring_base.size(); ++r)
    for (int j = 0; j < segs; ++j) {
      const int j1 = (j + 1) % segs;
      const uint32_t a = ring_base[r] + j, b = ring_base[r] + j1;
      const uint32_t c = ring_base[r + 1] + j, d = ring_base[r + 1] + j1;
      m.add_triangle(a, b, c);
      m.add_triangle(b, d, c);
    }
  if (caps) {
    const uint32_t first = ring_base.front(), last = ring_base.back();
    const uint32_t c0 = m.add_vertex(points[0]);
    const uint32_t c1 = m.add_vertex(points[n - 1]);
    for (int j = 0; j < segs; ++j) {
      const int j1 = (j + 1) % segs;
      m.add_triangle(c0, first + j1, first + j);
      m.add_triangle(c1, last + j, last + j1);
    }
  }
  return m;
}

Mesh arch_block(double width, double r, double h, double depth, double edge) {
  if (!(r > 0.0) || r > width / 2 + 1e-12 || !(h > r)) throw std::invalid_argument("arch_block: bad size");
  const double hw = width / 2;
  const bool sides = hw > r * (1.0 + 1e-9);
  const int k = pieces_for(kPi * r, edge, 8);
  // Arc from (-r, 0) over the top to (r, 0), mirror-symmetric in x by construction.
  std::vector<glm::dvec2> arc(static_cast<size_t>(k + 1));
  for (int j = 0; 2 * j <= k; ++j) {
    const double a = kPi - kPi * j / k;
    arc[j] = {r * snap(std::cos(a), 1.0), r * snap(std::sin(a), 1.0)};
    arc[k - j] = {-arc[j].x, arc[j].y};
  }
  arc[0] = {-r, 0.0};
  arc[k] = {r, 0.0};
  // Outline x positions along the top: optional left corner, the arc's x, optional right corner.
  std::vector<double> top_x;
  if (sides) top_x.push_back(-hw);
  for (const auto& p : arc) top_x.push_back(p.x);
  if (sides) top_x.push_back(hw);

  Mesh m;
  struct Layer {
    std::vector<uint32_t> arc, top;
    uint32_t left_bottom = 0, right_bottom = 0;
  };
  Layer layer[2];
  for (int s = 0; s < 2; ++s) {
    const double z = s == 0 ? 0.0 : depth;
    for (const auto& p : arc) layer[s].arc.push_back(m.add_vertex({p.x, p.y, z}));
    for (double x : top_x) layer[s].top.push_back(m.add_vertex({x, h, z}));
    if (sides) {
      layer[s].left_bottom = m.add_vertex({-hw, 0.0, z});
      layer[s].right_bottom = m.add_vertex({hw, 0.0, z});
    }
  }
  const size_t off = sides ? 1 : 0;  // top[j + off] sits above arc[j]
  for (int s = 0; s < 2; ++s) {
    const glm::dvec3 out(0, 0, s == 0 ? -1.0 : 1.0);
    const Layer& L = layer[s];
    for (int j = 0; j < k; ++j) m.add_quad_facing(L.arc[j], L.arc[j + 1], L.top[j + 1 + off], L.top[j + off], out);
    if (sides) {
      m.add_quad_facing(L.left_bottom, L.arc[0], L.top[1], L.top[0], out);
      m.add_quad_facing(L.arc[k], L.right_bottom, L.top.back(), L.top[L.top.size() - 2], out);
    }
  }
  const Layer &F = layer[0], &B = layer[1];
  // Top.
  for (size_t j = 0; j + 1 < F.top.size(); ++j) m.add_quad_facing(F.top[j], F.top[j + 1], B.top[j + 1], B.top[j], {0, 1, 0});
  // Intrados, facing the opening.
  for (int j = 0; j < k; ++j) {
    const glm::dvec2 mid = (arc[j] + arc[j + 1]) * 0.5;
    m.add_quad_facing(F.arc[j], F.arc[j + 1], B.arc[j + 1], B.arc[j], {-mid.x, -mid.y, 0.0});
  }
  if (sides) {
    m.add_quad_facing(F.left_bottom, F.arc[0], B.arc[0], B.left_bottom, {0, -1, 0});
    m.add_quad_facing(F.arc[k], F.right_bottom, B.right_bottom, B.arc[k], {0, -1, 0});
    m.add_quad_facing(F.left_bottom, F.top[0], B.top[0], B.left_bottom, {-1, 0, 0});
    m.add_quad_facing(F.right_bottom, F.top.back(), B.top.back(), B.right_bottom, {1, 0, 0});
  } else {
    m.add_quad_facing(F.arc[0], F.top[0], B.top[0], B.arc[0], {-1, 0, 0});
    m.add_quad_facing(F.arc[k], F.top.back(), B.top.back(), B.arc[k], {1, 0, 0});
  }
  return m;
}

Mesh geodesic_sphere(int n) {
  if (n < 1 || n > 2048) throw std::invalid_argument("geodesic_sphere: bad subdivision");
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  const double base[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                              {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  std::array<glm::dvec3, 12> corner;
  for (int i = 0; i < 12; ++i) corner[i] = glm::normalize(glm::dvec3(base[i][0], base[i][1], base[i][2]));
  for (auto& f : faces) {  // outward winding
    const glm::dvec3 nrm = glm::cross(corner[f[1]] - corner[f[0]], corner[f[2]] - corner[f[0]]);
    if (glm::dot(nrm, corner[f[0]] + corner[f[1]] + corner[f[2]]) < 0) std::swap(f[1], f[2]);
  }
  // The 30 edges, each stored once from its lower corner to its higher.
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      const auto e = std::minmax(f[k], f[(k + 1) % 3]);
      if (std::find(edges.begin(), edges.end(), std::pair{e.first, e.second}) == edges.end())
        edges.emplace_back(e.first, e.second);
    }
  const uint32_t un = static_cast<uint32_t>(n);
  const uint32_t per_edge = un - 1, per_face = (un - 1) * (un - 2) / 2;
  const uint32_t edge_base = 12, face_base = edge_base + 30 * per_edge;
  Mesh m;
  m.vertices.resize(face_base + 20 * per_face);
  m.triangles.reserve(20 * size_t(un) * un);
  for (int i = 0; i < 12; ++i) m.vertices[i] = corner[i];
  for (size_t e = 0; e < edges.size(); ++e)
    for (uint32_t k = 1; k < un; ++k) {
      const double t = double(k) / n;
      m.vertices[edge_base + e * per_edge + k - 1] =
          glm::normalize(corner[edges[e].first] * (1.0 - t) + corner[edges[e].second] * t);
    }
  // Index of vertex k (0..n) along the corner-to-corner edge u -> v.
  auto on_edge = [&](uint32_t u, uint32_t v, uint32_t k) -> uint32_t {
    if (k == 0) return u;
    if (k == un) return v;
    const auto e = std::minmax(u, v);
    const size_t ei = std::find(edges.begin(), edges.end(), std::pair{e.first, e.second}) - edges.begin();
    const uint32_t kk = u < v ? k : un - k;
    return edge_base + static_cast<uint32_t>(ei) * per_edge + kk - 1;
  };
  std::vector<uint32_t> row_start(un + 1, 0);  // interior rows i = 1 .. n-2
  for (uint32_t i = 2; i + 1 < un; ++i) row_start[i] = row_start[i - 1] + (un - i);
  std::vector<uint32_t> grid;  // (i, j) -> vertex, for one face
  for (uint32_t f = 0; f < 20; ++f) {
    const uint32_t A = faces[f][0], B = faces[f][1], C = faces[f][2];
    grid.assign(size_t(un + 1) * (un + 1), 0);
    auto at = [&](uint32_t i, uint32_t j) -> uint32_t& { return grid[size_t(i) * (un + 1) + j]; };
    for (uint32_t i = 0; i <= un; ++i)
      for (uint32_t j = 0; i + j <= un; ++j) {
        if (j == 0) {
          at(i, j) = on_edge(A, B, i);
        } else if (i == 0) {
          at(i, j) = on_edge(A, C, j);
        } else if (i + j == un) {
          at(i, j) = on_edge(B, C, j);
        } else {
          const uint32_t v = face_base + f * per_face + row_start[i] + (j - 1);
          m.vertices[v] = glm::normalize(corner[A] * (double(un - i - j) / n) + corner[B] * (double(i) / n) +
                                         corner[C] * (double(j) / n));
          at(i, j) = v;
        }
      }
    for (uint32_t i = 0; i < un; ++i)
      for (uint32_t j = 0; i + j < un; ++j) {
        m.add_triangle(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i + j + 1 < un) m.add_triangle(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
  }
  return m;
}

}  // namespace ssv::proc
