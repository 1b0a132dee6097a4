#pragma once
// One hit against another: the same voxel, time and face, or both misses. Callers wrap it
// in ASSERT_NO_FATAL_FAILURE so that the first difference stops the comparison.
#include <gtest/gtest.h>

#include <string>

#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"

namespace ssv::test {

inline void expect_same_hit(const SsvHit& a, const SsvHit& b, const std::string& what) {
  ASSERT_EQ(a.hit, b.hit) << what;
  if (!a.hit) return;
  ASSERT_EQ(a.x, b.x) << what;
  ASSERT_EQ(a.y, b.y) << what;
  ASSERT_EQ(a.z, b.z) << what;
  ASSERT_EQ(a.t, b.t) << what;
  ASSERT_EQ(a.axis, b.axis) << what;
}

// Renders `s` on the CPU and GL tracers from the overview and inside views of proc:SCENE
// (64x48) and compares every pixel with `ref` on the CPU; the pixels `ref` hit are counted
// into `hits`, so a caller can check there was something to compare.
inline void expect_same_frames(const Structure& ref, const Structure& s, const std::string& scene, size_t& hits) {
  for (const std::string cam : {"overview", "inside"}) {
    RenderRequest req;
    req.width = 64;
    req.height = 48;
    req.threads = 2;
    req.view = named_view("proc:" + scene, cam);
    const RenderOutput r = render_cpu(ref, req), c = render_cpu(s, req), g = render_gl(s, req);
    ASSERT_EQ(c.hits.size(), r.hits.size());
    ASSERT_EQ(g.hits.size(), r.hits.size());
    for (size_t i = 0; i < r.hits.size(); ++i) {
      for (const RenderOutput* o : {&c, &g})
        ASSERT_NO_FATAL_FAILURE(expect_same_hit(o->hits[i], r.hits[i], cam + " pixel " + std::to_string(i) + (o == &g ? " gl" : " cpu")));
      hits += r.hits[i].hit;
    }
  }
}

}  // namespace ssv::test
