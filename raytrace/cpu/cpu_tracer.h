#pragma once
// The C++ reference tracer: raytrace/shaders/traverse.h compiled as C++, once per
// format, over the same layout headers the GLSL tracer includes.
#include <cstdint>
#include <span>
#include <vector>

#include "structures/structure.h"

namespace ssv::rt {
using uint = uint32_t;
#include "raytrace/shaders/trace_types.h"
}  // namespace ssv::rt

namespace ssv {

using rt::SsvHit;
using rt::SsvRay;

SsvHit trace_ray(const Structure& s, const SsvRay& ray);

// Traces many rays on `threads` threads; results in ray order.
std::vector<SsvHit> trace_rays(const Structure& s, std::span<const SsvRay> rays, int threads);

// A ray from world space into the structure's grid space, with its reciprocal direction.
SsvRay make_grid_ray(const GridSpec& g, const double origin[3], const double dir[3], double tmax);

}  // namespace ssv
