// The built-in procedural scenes: "proc:plant", "proc:statue", "proc:atrium".
// Deterministic (fixed-seed splitmix64, no clocks), tessellated so that facets stay a few
// voxels wide on a 1024^3 grid over the scene's bounding cube.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "builders/mesh/procedural_shapes.h"
#include "builders/mesh/scene_load.h"
#include "common/errors.h"

namespace ssv {
namespace proc {

namespace {

using glm::dvec2;
using glm::dvec3;
using V3 = std::vector<dvec3>;

constexpr double kPi = std::numbers::pi;

// ======================= plant =======================
// Units: metres, y up. A 52 m ground slab centred on the origin; four copies of one
// process unit (pad, vessels, drum, exchanger, pumps, pipe rack, piping) in the four
// quadrants, placed as identity, rotated 90 and 180 degrees, and mirrored in x; a main
// pipe rack along x between them; a flare stack and a control building off the axis.

constexpr double kPlantEdge = 0.15;  // ~3 voxels at 1024 over 52 m
constexpr double kPad = 0.3;         // pad top, unit-local

void add_pipe(Mesh& m, const V3& pts, double r, double bend, bool flange = true) {
  m.append(pipe_run(pts, r, bend, kPlantEdge, true));
  if (flange) {
    // A flange at the start, a short wider cylinder along the first leg.
    const dvec3 d = glm::normalize(pts[1] - pts[0]);
    m.append(cylinder(r * 1.6, 0.1, kPlantEdge), Xform::frame(pts[0] + d * 0.05, d));
  }
}

void add_pump(Mesh& m, const dvec3& at) {
  add_box(m, at + dvec3(-0.5, 0.0, -0.9), at + dvec3(0.5, 0.25, 0.9));
  m.append(sphere(0.45, kPlantEdge), Xform::translate(at + dvec3(0.0, 0.75, -0.4)));
  m.append(cylinder(0.12, 0.3, kPlantEdge), Xform::frame(at + dvec3(0.0, 0.75, -0.05), {0, 0, 1}));
  m.append(cylinder(0.35, 1.0, kPlantEdge), Xform::frame(at + dvec3(0.0, 0.75, 0.2), {0, 0, 1}));
  add_box(m, at + dvec3(-0.3, 0.25, 0.35), at + dvec3(0.3, 0.45, 1.05));
}

// Portal frame of a pipe rack at position x, spanning z in [z0, z1], beams at two levels.
void add_rack_frame(Mesh& m, double x, double y0, double z0, double z1) {
  const double p = 0.15;
  add_box(m, {x - p, y0, z0}, {x + p, 6.9, z0 + 2 * p});
  add_box(m, {x - p, y0, z1 - 2 * p}, {x + p, 6.9, z1});
  add_box(m, {x - p, 4.4, z0}, {x + p, 4.7, z1});
  add_box(m, {x - p, 6.6, z0}, {x + p, 6.9, z1});
  // Knee braces.
  add_box(m, {x - 0.08, 3.9, z0 + 2 * p}, {x + 0.08, 4.4, z0 + 2 * p + 0.5});
  add_box(m, {x - 0.08, 3.9, z1 - 2 * p - 0.5}, {x + 0.08, 4.4, z1 - 2 * p});
}

// One process unit in its local frame: x, z in [-10.5, 10.5], ground at y = 0, its pipe
// rack along the -z edge, the rack piping leaving at x = -10.8 (towards the plant centre).
Mesh plant_unit() {
  const double e = kPlantEdge;
  Mesh m;
  add_box(m, {-10.5, 0.0, -10.5}, {10.5, kPad, 10.5});

  // Tall vessel V1 with a circular platform, handrail and ladder.
  const dvec3 v1(4.0, kPad, 4.0);
  m.append(vessel(2.4, 8.5, e), Xform::translate(v1));
  {
    const double h = 8.2;
    const std::vector<dvec2> deck = {{2.4, h}, {3.4, h}, {3.4, h + 0.15}, {2.4, h + 0.15}};
    m.append(revolve(deck, segments_for(3.4, e), true), Xform::translate(v1));
    m.append(torus(3.3, 0.05, e), Xform::translate(v1 + dvec3(0, h + 1.1, 0)));
    m.append(torus(3.3, 0.04, e), Xform::translate(v1 + dvec3(0, h + 0.6, 0)));
    for (int k = 0; k < 8; ++k) {
      const double a = 2.0 * kPi * (k + 0.5) / 8;
      m.append(cylinder(0.05, 1.1, e), Xform::translate(v1 + dvec3(3.3 * std::cos(a), h + 0.15, 3.3 * std::sin(a))));
    }
    // Ladder on the +x side from the pad to the deck.
    for (double z : {-0.25, 0.25}) m.append(cylinder(0.05, h + 1.2, e), Xform::translate(v1 + dvec3(2.75, 0.0, z)));
    for (double y = 0.3; y < h; y += 0.3) add_box(m, v1 + dvec3(2.72, y, -0.25), v1 + dvec3(2.78, y + 0.06, 0.25));
  }
  // Smaller vessel V2.
  m.append(vessel(1.3, 5.5, e), Xform::translate({-5.0, kPad, 6.0}));
  // Drum D1 along x on two saddles.
  m.append(drum(1.4, 5.0, e), Xform::frame({-6.0, 2.6, -3.0}, {1, 0, 0}));
  for (double x : {-5.2, -1.8}) add_box(m, {x - 0.25, kPad, -4.1}, {x + 0.25, 1.5, -1.9});
  // Exchanger E1 along z: shell, channel flanges, saddles.
  m.append(drum(0.8, 4.5, e), Xform::frame({6.5, 1.6, -7.5}, {0, 0, 1}));
  for (double z : {-7.6, -3.05}) m.append(cylinder(0.95, 0.15, e), Xform::frame({6.5, 1.6, z}, {0, 0, 1}));
  for (double z : {-6.8, -3.7}) add_box(m, {5.8, kPad, z - 0.2}, {7.2, 1.0, z + 0.2});
  // Pumps.
  add_pump(m, {-2.0, kPad, -0.5});
  add_pump(m, {0.5, kPad, -0.5});
  // Local pipe rack along the -z edge.
  for (double x : {-9.0, -5.0, -1.0, 3.0, 7.0}) add_rack_frame(m, x, kPad, -10.0, -8.0);
  // Steel platform structure.
  for (double x : {-9.5, -7.0})
    for (double z : {1.0, 4.0}) add_box(m, {x - 0.12, kPad, z - 0.12}, {x + 0.12, 4.0, z + 0.12});
  add_box(m, {-9.7, 4.0, 0.8}, {-6.8, 4.15, 4.2});
  for (double z : {0.85, 4.15}) add_box(m, {-9.7, 5.0, z - 0.04}, {-6.8, 5.08, z + 0.04});

  // Piping. Rack slots: lower level (beam top 4.7) z = -9.6, -9.0, -8.4; upper (6.9) the same.
  add_pipe(m, {{4.0, 10.0, 4.0}, {4.0, 11.0, 4.0}, {4.0, 11.0, -9.0}, {4.0, 7.15, -9.0}, {-10.8, 7.15, -9.0}}, 0.25, 0.9);
  add_pipe(m, {{-5.0, 6.4, 6.0}, {-5.0, 8.2, 6.0}, {-5.0, 8.2, -9.6}, {-5.0, 7.1, -9.6}, {-10.8, 7.1, -9.6}}, 0.2, 0.5);
  add_pipe(m, {{-2.0, 1.3, -3.0}, {-2.0, 0.8, -3.0}, {-2.0, 0.8, -0.9}}, 0.15, 0.45, false);
  add_pipe(m, {{-2.0, 1.4, -0.9}, {-2.0, 4.0, -0.9}, {-2.0, 4.0, -8.4}, {-2.0, 4.85, -8.4}, {-10.8, 4.85, -8.4}}, 0.15, 0.4);
  add_pipe(m, {{1.8, 2.0, 4.0}, {0.5, 2.0, 4.0}, {0.5, 2.0, -0.9}, {0.5, 1.3, -0.9}}, 0.15, 0.45);
  add_pipe(m, {{0.5, 1.05, -1.2}, {0.5, 1.05, -2.2}, {0.5, 3.6, -2.2}, {0.5, 3.6, -9.6}, {0.5, 4.9, -9.6}, {-10.8, 4.9, -9.6}},
           0.2, 0.6);
  add_pipe(m, {{6.5, 2.3, -3.7}, {6.5, 3.2, -3.7}, {6.5, 3.2, 0.5}, {4.0, 3.2, 0.5}, {4.0, 3.2, 1.8}}, 0.15, 0.5);
  add_pipe(m, {{6.5, 2.3, -6.8}, {6.5, 3.4, -6.8}, {6.5, 3.4, -9.0}, {6.5, 4.95, -9.0}, {-10.8, 4.95, -9.0}}, 0.25, 0.75);
  add_pipe(m, {{10.3, 7.05, -8.4}, {-10.8, 7.05, -8.4}}, 0.15, 0.45);
  return m;
}

}  // namespace

TriangleSoup make_plant(PlantLayout* layout) {
  const double e = kPlantEdge;
  Mesh scene;
  add_box(scene, {-26.0, -0.5, -26.0}, {26.0, 0.0, 26.0});
  const Mesh unit = plant_unit();
  struct Placement {
    const char* name;
    Xform x;
  };
  const Placement placements[] = {
      {"identity", Xform::translate({13.0, 0.0, 13.0})},
      {"rot180", Xform::translate({-13.0, 0.0, -13.0}) * Xform::rotate_y(2)},
      {"mirror_x", Xform::translate({-13.0, 0.0, 13.0}) * Xform::mirror(0)},
      {"rot90", Xform::translate({13.0, 0.0, -13.0}) * Xform::rotate_y(1)},
  };
  if (layout) layout->copies.clear();
  for (const auto& p : placements) {
    PlantCopy c;
    c.name = p.name;
    c.placement = p.x;
    c.vertex_begin = static_cast<uint32_t>(scene.vertices.size());
    c.triangle_begin = static_cast<uint32_t>(scene.triangles.size());
    scene.append(unit, p.x);
    c.vertex_end = static_cast<uint32_t>(scene.vertices.size());
    c.triangle_end = static_cast<uint32_t>(scene.triangles.size());
    if (layout) layout->copies.push_back(c);
  }
  // Main pipe rack along x between the units.
  for (int i = -6; i <= 6; ++i) add_rack_frame(scene, 4.0 * i, 0.0, -1.35, 1.35);
  const struct {
    double y, z, r;
  } main_pipes[] = {{4.7, -0.85, 0.3}, {4.7, -0.1, 0.2}, {4.7, 0.6, 0.25}, {6.9, -0.6, 0.35}, {6.9, 0.55, 0.15}};
  for (const auto& p : main_pipes)
    scene.append(pipe_run(V3{{-25.5, p.y + p.r, p.z}, {25.5, p.y + p.r, p.z}}, p.r, 3 * p.r, e));
  // Flare stack north of the rack, fed from the upper rack level.
  {
    std::vector<dvec2> prof = {{0.0, 0.0}, {1.4, 0.0}, {1.4, 0.6}, {0.6, 0.6}, {0.6, 20.0}, {0.9, 20.8}, {0.9, 22.0}, {0.0, 22.0}};
    scene.append(revolve(prof, segments_for(1.4, e)), Xform::translate({0.0, 0.0, 18.0}));
    for (double y : {5.0, 10.0, 15.0}) scene.append(torus(0.68, 0.08, e), Xform::translate({0.0, y, 18.0}));
    scene.append(pipe_run(V3{{0.0, 7.25, -0.6}, {0.0, 9.0, -0.6}, {0.0, 9.0, 17.6}}, 0.35, 1.0, e));
  }
  // Control building south of the rack.
  add_box(scene, {-2.0, 0.0, -22.0}, {2.0, 3.5, -15.0});
  add_box(scene, {-2.2, 3.5, -22.2}, {2.2, 3.7, -14.8});
  return std::move(scene).to_soup();
}

// ======================= statue =======================
// One closed, smooth, asymmetric surface: a geodesic sphere (20 * 128^2 = 327,680 triangles) whose
// radius is modulated by random low- and mid-frequency waves and a few broad bumps, then
// stretched, twisted and leaned. Every step is a bijection of space applied to a
// star-shaped surface, so it stays watertight and free of self-intersections.

constexpr int kStatueGrid = 128;

TriangleSoup make_statue() {
  Mesh m = geodesic_sphere(kStatueGrid);
  SplitMix64 rng(0x5747'0E5C'A11Eull);
  struct Wave {
    dvec3 f;
    double phase, amp;
  };
  std::vector<Wave> waves;
  for (int i = 0; i < 12; ++i) {
    const double freq = rng.uniform(1.0, 3.5);
    waves.push_back({rng.unit_vector() * freq, rng.uniform(0.0, 2.0 * kPi), 0.05 / freq});
  }
  for (int i = 0; i < 20; ++i) {
    const double freq = rng.uniform(5.0, 11.0);
    waves.push_back({rng.unit_vector() * freq, rng.uniform(0.0, 2.0 * kPi), 0.006});
  }
  struct Bump {
    dvec3 c;
    double amp, inv_w2;
  };
  std::vector<Bump> bumps;
  for (int i = 0; i < 7; ++i) {
    const dvec3 c = rng.unit_vector();
    const double amp = rng.uniform(0.12, 0.4);
    const double w = rng.uniform(0.25, 0.55);
    bumps.push_back({c, amp, 1.0 / (w * w)});
  }
  for (auto& v : m.vertices) {
    const dvec3 d = v;  // unit
    double r = 1.0;
    for (const auto& w : waves) r += w.amp * poly_sin(glm::dot(w.f, d) + w.phase);
    for (const auto& b : bumps) r += b.amp * std::exp(-2.0 * (1.0 - glm::dot(d, b.c)) * b.inv_w2);
    r = std::max(r, 0.4);
    dvec3 p = d * r * dvec3(0.9, 1.4, 0.78);
    const double twist = 0.3 * p.y;
    const double c = std::cos(twist), s = std::sin(twist);
    p = dvec3(c * p.x + s * p.z + 0.08 * p.y, p.y, -s * p.x + c * p.z);
    v = p;
  }
  return std::move(m).to_soup();
}

// ======================= atrium =======================
// Units: metres, y up. A 40 x 24 m two-storey building around an open courtyard: arcades of
// columns (moulded bases, tapered shafts, capitals on square plinths and abaci) carrying
// round arches on all four sides, galleries behind them, outer walls with arched windows
// and doors, a balustrade on the upper gallery, slabs, parapet and a fountain.

namespace {

constexpr double kAtriumEdge = 0.12;  // ~3 voxels at 1024 over 40 m

// Column of shaft radius s and total height h (plinth and abacus excluded), base at 0.
Mesh column(double s, double h) {
  const double e = kAtriumEdge;
  std::vector<dvec2> p = {{0.0, 0.0}, {1.4 * s, 0.0}, {1.4 * s, 0.12 * s}};
  profile_arc(p, {1.2 * s, 0.35 * s}, 0.23 * s, 0.23 * s, -kPi / 2, kPi / 2, e, true);  // torus moulding
  p.push_back({1.05 * s, 0.66 * s});
  const double h0 = 0.8 * s, h1 = h - 1.2 * s;
  const int k = pieces_for(h1 - h0, 0.6, 4);
  for (int i = 0; i <= k; ++i) {
    const double t = double(i) / k;
    p.push_back({s * (1.0 - 0.12 * t * t), h0 + (h1 - h0) * t});  // entasis-like taper
  }
  profile_arc(p, {1.45 * s, h1}, 0.57 * s, h - h1, kPi, kPi / 2, e, false);  // echinus
  p.push_back({0.0, h});
  return revolve(p, segments_for(1.45 * s, e, 16));
}

Mesh baluster() {
  const double e = kAtriumEdge;
  std::vector<dvec2> p = {{0.0, 0.0}, {0.09, 0.0}, {0.09, 0.06}, {0.055, 0.09}};
  for (int i = 1; i <= 10; ++i) {
    const double t = i / 10.0;
    const double sn = std::sin(kPi * t);
    p.push_back({0.04 + 0.045 * sn * sn * (1.0 - 0.5 * t), 0.09 + 0.66 * t});
  }
  p.insert(p.end(), {{0.06, 0.78}, {0.085, 0.8}, {0.085, 0.85}, {0.0, 0.85}});
  return revolve(p, segments_for(0.09, e, 12));
}

struct Storey {
  double y0;       // floor level
  double plinth;   // plinth top
  double s;        // shaft radius
  double abacus;   // abacus bottom (column top)
  double spring;   // arch springing (abacus top)
  double top;      // slab underside above
};

// Arcade along local x at z = 0 (the arcade line), columns at x = x0, x0 + 4, ..., x1.
void add_arcade(Mesh& m, const Xform& place, double x0, double x1, const Storey& st, bool end_columns,
                bool balustrade) {
  const double e = kAtriumEdge;
  const Mesh col = column(st.s, st.abacus - st.plinth);
  const Mesh bal = baluster();
  const double pw = 1.55 * st.s, aw = 1.6 * st.s, depth = 0.7;
  const int bays = static_cast<int>(std::lround((x1 - x0) / 4.0));
  for (int i = 0; i <= bays; ++i) {
    if (!end_columns && (i == 0 || i == bays)) continue;
    const double x = x0 + 4.0 * i;
    Mesh c;
    add_box(c, {x - pw, st.y0, -pw}, {x + pw, st.plinth, pw});
    c.append(col, Xform::translate({x, st.plinth, 0.0}));
    add_box(c, {x - aw, st.abacus, -aw}, {x + aw, st.spring, aw});
    m.append(c, place);
  }
  const Mesh arch = arch_block(4.0, 2.0 - aw, st.top - st.spring, depth, e);
  for (int i = 0; i < bays; ++i) {
    const double cx = x0 + 4.0 * i + 2.0;
    m.append(arch, place * Xform::translate({cx, st.spring, -depth / 2}));
    if (balustrade) {
      Mesh b;
      const double clear0 = cx - 2.0 + pw + 0.1, clear1 = cx + 2.0 - pw - 0.1;
      add_box(b, {clear0, st.y0, -0.15}, {clear1, st.y0 + 0.15, 0.15});
      const int n = static_cast<int>((clear1 - clear0) / 0.3);
      for (int k = 0; k < n; ++k) {
        const double bx = clear0 + (clear1 - clear0) * (k + 0.5) / n;
        b.append(bal, Xform::translate({bx, st.y0 + 0.15, 0.0}));
      }
      add_box(b, {clear0, st.y0 + 1.0, -0.13}, {clear1, st.y0 + 1.12, 0.13});
      m.append(b, place);
    }
  }
}

// Outer wall along local x in [x0, x1], outer face z = 0, inner face z = t, bays of 4 m
// centred at bay_c0 + 4k, an arched opening per bay and storey. `door_bays` lists bay
// indices that get a ground-floor door instead of a window.
void add_outer_wall(Mesh& m, const Xform& place, double x0, double x1, double bay_c0, int bays,
                    const std::vector<int>& door_bays) {
  const double e = kAtriumEdge, t = 0.5;
  struct Opening {
    double y0, y1, sill, spring, r, rise;
  };
  Mesh w;
  for (int b = 0; b < bays; ++b) {
    const double c = bay_c0 + 4.0 * b;
    const double lo = std::max(x0, c - 2.0), hi = std::min(x1, c + 2.0);
    bool door = false;
    for (int d : door_bays) door = door || d == b;
    const Opening ops[2] = {door ? Opening{0.0, 7.0, 0.0, 3.2, 1.0, 1.5} : Opening{0.0, 7.0, 1.0, 3.6, 0.7, 1.1},
                            Opening{7.0, 13.4, 8.0, 10.4, 0.7, 1.1}};
    for (const auto& o : ops) {
      if (o.sill > o.y0) add_box(w, {lo, o.y0, 0.0}, {hi, o.sill, t});
      add_box(w, {lo, o.sill, 0.0}, {c - o.r, o.spring + o.rise, t});
      add_box(w, {c + o.r, o.sill, 0.0}, {hi, o.spring + o.rise, t});
      w.append(arch_block(2.0 * o.r, o.r, o.rise, t, e), Xform::translate({c, o.spring, 0.0}));
      add_box(w, {lo, o.spring + o.rise, 0.0}, {hi, o.y1, t});
    }
  }
  add_box(w, {x0, 13.4, 0.0}, {x1, 14.2, t});  // parapet
  m.append(w, place);
}

Mesh fountain() {
  const double e = kAtriumEdge;
  Mesh m;
  const std::vector<dvec2> basin = {{3.0, 0.0}, {3.3, 0.0}, {3.3, 0.5}, {3.0, 0.5}};
  m.append(revolve(basin, segments_for(3.3, e), true));
  m.append(torus(3.15, 0.18, e), Xform::translate({0.0, 0.55, 0.0}));
  std::vector<dvec2> p = {{0.0, 0.0}, {0.55, 0.0}, {0.55, 0.15}, {0.3, 0.4}, {0.22, 0.5}, {0.2, 1.1}};
  profile_arc(p, {1.25, 1.1}, 1.05, 0.3, kPi, kPi / 2, e, false);  // bowl underside
  p.insert(p.end(), {{1.3, 1.4}, {1.3, 1.62}, {1.15, 1.62}});
  profile_arc(p, {0.0, 1.62}, 1.15, 0.25, 0.0, -kPi / 2, e, false);  // bowl inside, down to the pole
  m.append(revolve(p, segments_for(1.3, e, 16)));
  m.append(sphere(0.22, e), Xform::translate({0.0, 1.55, 0.0}));
  return m;
}

}  // namespace

TriangleSoup make_atrium() {
  Mesh m;
  add_box(m, {-20.0, -0.4, -12.0}, {20.0, 0.0, 12.0});
  const Storey ground{0.0, 0.3, 0.35, 4.8, 5.0, 6.6};
  const Storey upper{7.0, 7.2, 0.28, 10.9, 11.1, 13.0};
  for (const Storey* st : {&ground, &upper}) {
    const bool bal = st == &upper;
    // Long sides at z = -8 and +8 (with the corner columns), short sides at x = -16 and +16.
    add_arcade(m, Xform::translate({0.0, 0.0, -8.0}), -16.0, 16.0, *st, true, bal);
    add_arcade(m, Xform::translate({0.0, 0.0, 8.0}), -16.0, 16.0, *st, true, bal);
    add_arcade(m, Xform::translate({-16.0, 0.0, 0.0}) * Xform::rotate_y(1), -8.0, 8.0, *st, false, bal);
    add_arcade(m, Xform::translate({16.0, 0.0, 0.0}) * Xform::rotate_y(1), -8.0, 8.0, *st, false, bal);
  }
  // Gallery floor and roof slabs: the ring between the arcade line and the outer walls.
  for (const double y : {6.6, 13.0}) {
    add_box(m, {-20.0, y, 7.65}, {20.0, y + 0.4, 12.0});
    add_box(m, {-20.0, y, -12.0}, {20.0, y + 0.4, -7.65});
    add_box(m, {15.65, y, -7.65}, {20.0, y + 0.4, 7.65});
    add_box(m, {-20.0, y, -7.65}, {-15.65, y + 0.4, 7.65});
  }
  // Courtyard-side parapet on the roof.
  add_box(m, {-16.35, 13.4, 7.65}, {16.35, 14.0, 8.35});
  add_box(m, {-16.35, 13.4, -8.35}, {16.35, 14.0, -7.65});
  add_box(m, {15.65, 13.4, -7.65}, {16.35, 14.0, 7.65});
  add_box(m, {-16.35, 13.4, -7.65}, {-15.65, 14.0, 7.65});
  // Outer walls: z = -12 and +12 (full length), x = -20 and +20 (between them), doors
  // in the two middle bays of the short walls.
  add_outer_wall(m, Xform::translate({0.0, 0.0, -12.0}), -20.0, 20.0, -18.0, 10, {});
  add_outer_wall(m, Xform::translate({0.0, 0.0, 12.0}) * Xform::mirror(2), -20.0, 20.0, -18.0, 10, {});
  add_outer_wall(m, Xform::translate({-20.0, 0.0, 0.0}) * Xform::rotate_y(1), -11.5, 11.5, -10.0, 6, {2, 3});
  add_outer_wall(m, Xform::translate({20.0, 0.0, 0.0}) * Xform::rotate_y(1) * Xform::mirror(2), -11.5, 11.5, -10.0, 6,
                 {2, 3});
  m.append(fountain());
  return std::move(m).to_soup();
}

}  // namespace proc

std::vector<std::string> procedural_scene_names() { return {"plant", "statue", "atrium"}; }

TriangleSoup make_procedural_scene(const std::string& name) {
  if (name == "plant") return proc::make_plant();
  if (name == "statue") return proc::make_statue();
  if (name == "atrium") return proc::make_atrium();
  std::string known;
  for (const auto& n : procedural_scene_names()) known += (known.empty() ? "proc:" : ", proc:") + n;
  throw InputError("unknown procedural scene 'proc:" + name + "'; known: " + known);
}

}  // namespace ssv
