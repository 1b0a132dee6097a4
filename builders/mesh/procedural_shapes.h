#pragma once
// Geometry kit behind the built-in procedural scenes (procedural_scenes.cpp): a
// double-precision indexed mesh, affine placements (exact for axis rotations and mirrors),
// a fixed-seed PRNG, and a handful of tessellated primitives. Everything here is
// deterministic: no clocks, no addresses, no std:: distributions.
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "builders/mesh/triangle_soup.h"

namespace ssv::proc {

// splitmix64 (Steele, Lea, Flood): the same stream on every platform and library.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next();
  double uniform();                        // [0, 1), 53 random bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  glm::dvec3 unit_vector();                // uniform on the sphere (rejection sampling)

 private:
  uint64_t state_;
};

// p -> m * p + t. The axis rotations and mirrors have entries 0 and +-1 only.
struct Xform {
  glm::dmat3 m{1.0};  // column-major, as glm
  glm::dvec3 t{0.0};

  glm::dvec3 apply(const glm::dvec3& p) const { return m * p + t; }
  bool mirrors() const { return glm::determinant(m) < 0.0; }

  static Xform translate(const glm::dvec3& d);
  static Xform scale(const glm::dvec3& s);
  // quarter_turns * 90 degrees about +y, counterclockwise seen from +y (x -> -z).
  static Xform rotate_y(int quarter_turns);
  // Negates coordinate `axis` (0, 1, 2).
  static Xform mirror(int axis);
  // Local +y onto the unit vector `axis`, local origin onto `origin` (a rotation).
  static Xform frame(const glm::dvec3& origin, const glm::dvec3& axis);
};
// Composition: (a * b).apply(p) == a.apply(b.apply(p)).
Xform operator*(const Xform& a, const Xform& b);

struct Mesh {
  std::vector<glm::dvec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;

  uint32_t add_vertex(const glm::dvec3& p);
  void add_triangle(uint32_t a, uint32_t b, uint32_t c) { triangles.push_back({a, b, c}); }
  // Adds triangle (a, b, c), or (a, c, b) when that is the one facing `outward`.
  void add_triangle_facing(uint32_t a, uint32_t b, uint32_t c, const glm::dvec3& outward);
  // Quad a-b-c-d (in order around its boundary) as two triangles facing `outward`.
  void add_quad_facing(uint32_t a, uint32_t b, uint32_t c, uint32_t d, const glm::dvec3& outward);
  // Appends src mapped by x; a mirroring map reverses the winding, so outward stays outward.
  void append(const Mesh& src, const Xform& x = {});
  // Single precision, as the voxelizer reads it (the rvalue form moves the indices).
  TriangleSoup to_soup() const&;
  TriangleSoup to_soup() &&;
};

// Segments around a circle of `radius` so chords are at most about `edge`; a multiple of
// 4 (rings keep the axis-plane symmetries), between min_segments and 1024.
int segments_for(double radius, double edge, int min_segments = 12);
// Pieces for an arc of `length` so each piece is at most about `edge`; at least min_pieces.
int pieces_for(double length, double edge, int min_pieces = 1);

// Closed axis-aligned box [lo, hi], 12 triangles.
void add_box(Mesh& m, const glm::dvec3& lo, const glm::dvec3& hi, const Xform& x = {});

// Surface of revolution about local +y. Profile points are (radius, height), ordered so the
// solid lies to their left (counterclockwise in the (r, h) half-plane); a zero radius at the
// first or last point closes that end with a pole, and `closed_loop` joins the last point
// back to the first (a torus-like ring). `segments` as from segments_for.
Mesh revolve(std::span<const glm::dvec2> profile, int segments, bool closed_loop = false);

// Appends points of the elliptic arc centre + (rx cos a, ry sin a), a from a0 to a1
// (radians), spaced at most about `edge`; the first point only when include_first.
void profile_arc(std::vector<glm::dvec2>& out, const glm::dvec2& centre, double rx, double ry, double a0,
                 double a1, double edge, bool include_first);

// Capped cylinder about local +y from height 0 to `height`.
Mesh cylinder(double radius, double height, double edge, bool caps = true);
// Sphere about the local origin (a revolved half circle).
Mesh sphere(double radius, double edge);
// Ring about local +y in the xz plane: tube of radius `minor` around a circle of `major`.
Mesh torus(double major, double minor, double edge);
// Vertical vessel about local +y: shell of `radius` from 0 to `height`, flat bottom,
// 2:1 elliptical top head above `height`.
Mesh vessel(double radius, double height, double edge);
// Horizontal drum about local +y from 0 to `length`, with 2:1 elliptical heads beyond
// both ends (a capped tank laid on its side once placed).
Mesh drum(double radius, double length, double edge);

// A pipe of `radius` along the polyline; each interior corner becomes a bend (torus
// segment) of `bend_radius` (reduced where the legs are too short). The tube is one
// continuous sweep; `caps` closes both ends with flat discs.
Mesh pipe_run(std::span<const glm::dvec3> points, double radius, double bend_radius, double edge, bool caps = true);

// Arch block of an arcade or arched window: the box x in [-width/2, width/2], y in [0, h],
// z in [0, depth] minus the half cylinder of radius r (r <= width/2, r < h) about the z
// axis through the origin. A closed solid.
Mesh arch_block(double width, double r, double h, double depth, double edge);

// Geodesic unit sphere: each face of the icosahedron split into n^2 triangles (20 n^2 in
// all; n = 2^k gives the level-k icosphere's connectivity), vertices projected onto the
// sphere and shared between faces (watertight), outward winding.
Mesh geodesic_sphere(int n);

// sin(x) for |x| < 1e6 by explicit range reduction and a fixed polynomial (error < 1e-7):
// the same bits with any maths library, and cheaper than std::sin.
inline double poly_sin(double x) {
  constexpr double pi = 3.141592653589793238462643383279502884;
  double r = x - 2.0 * pi * std::floor(x * (0.5 / pi) + 0.5);  // [-pi, pi]
  if (r > pi / 2) r = pi - r;
  if (r < -pi / 2) r = -pi - r;
  const double r2 = r * r;
  // sin r = r - r^3 (1/3! - r^2/5! + r^4/7! - ... - r^10/13!), Horner in r^2.
  double p = -1.0 / 6227020800.0;
  p = p * r2 + 1.0 / 39916800.0;
  p = p * r2 - 1.0 / 362880.0;
  p = p * r2 + 1.0 / 5040.0;
  p = p * r2 - 1.0 / 120.0;
  p = p * r2 + 1.0 / 6.0;
  return r - r * r2 * p;
}

// ---- Scenes (procedural_scenes.cpp); exposed for the tests. ----

// One placed copy of the plant's sub-assembly: its vertex and triangle ranges in the
// scene's arrays and the placement (assembly local frame -> world).
struct PlantCopy {
  std::string name;  // "identity", "rot180", "mirror_x", "rot90"
  Xform placement;
  uint32_t vertex_begin = 0, vertex_end = 0;
  uint32_t triangle_begin = 0, triangle_end = 0;
};
struct PlantLayout {
  std::vector<PlantCopy> copies;
};
TriangleSoup make_plant(PlantLayout* layout = nullptr);
TriangleSoup make_statue();
TriangleSoup make_atrium();

}  // namespace ssv::proc
