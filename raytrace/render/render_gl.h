#pragma once
// The GL backend: the same traversal and shading sources compiled as GLSL compute
// shaders on a headless EGL context (Mesa llvmpipe here, the EGL device platform on
// NVIDIA), timed with GL timer queries.
#include "raytrace/render/render.h"

namespace ssv {

RenderOutput render_gl(const Structure& s, const RenderRequest& req);

}  // namespace ssv
