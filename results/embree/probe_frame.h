// The frame most hand-compiled probes of results/embree/s*_probes work on: a structure,
// one named view's 1280x720 primary rays and their splat starts (one thread, the
// structure's node boxes), as `render` and `accuracy` trace them.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "structures/structure_file.h"

struct ProbeFrame {
  ssv::Structure s;
  ssv::View v;
  std::vector<ssv::SsvRay> rays;
  std::vector<float> start;
};

inline ProbeFrame probe_frame(const char* structure, const char* scene, const char* view) {
  ProbeFrame f{ssv::load_structure(structure), ssv::named_view(scene, view), {}, {}};
  f.rays = ssv::primary_rays(f.v, f.s.info().grid, 1280, 720);
  ssv::SplatPass splat(ssv::splat_camera(f.v, f.s.info().grid, 1280, 720), 1);
  splat.prepare(f.s, ssv::splat_boxes_of(f.s));
  f.start.resize(f.rays.size());
  splat.starts_into(f.s, f.rays, f.start);
  return f;
}

// A ray's direction length: grid voxels per unit of its parameter t.
inline float ray_length(const ssv::SsvRay& r) { return std::sqrt(r.dx * r.dx + r.dy * r.dy + r.dz * r.dz); }

// The grid cell (unmirrored) of ray r's point at time t, clamped into a grid of 2^levels a side.
inline std::array<uint32_t, 3> cell_at(const ssv::SsvRay& r, float t, uint32_t levels) {
  const float top = float((1u << levels) - 1);
  auto c = [&](float o, float d) { return uint32_t(std::clamp(std::floor(o + t * d), 0.0f, top)); };
  return {c(r.ox, r.dx), c(r.oy, r.dy), c(r.oz, r.dz)};
}
