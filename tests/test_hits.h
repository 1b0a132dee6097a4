#pragma once
// One hit against another: the same voxel, time and face, or both misses. Callers wrap it
// in ASSERT_NO_FATAL_FAILURE so that the first difference stops the comparison.
#include <gtest/gtest.h>

#include <string>

#include "raytrace/cpu/cpu_tracer.h"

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

}  // namespace ssv::test
