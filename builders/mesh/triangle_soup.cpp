#include "builders/mesh/triangle_soup.h"

#include <algorithm>
#include <limits>

namespace ssv {

void TriangleSoup::bounds(std::array<double, 3>& lo, std::array<double, 3>& hi) const {
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const auto& t : triangles)
    for (uint32_t vi : t)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], double(vertices[vi][a]));
        hi[a] = std::max(hi[a], double(vertices[vi][a]));
      }
}

uint64_t TriangleSoup::degenerate_count() const {
  uint64_t n = 0;
  for (const auto& t : triangles) {
    const auto &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(b[k]) - a[k];
      e2[k] = double(c[k]) - a[k];
    }
    double cx = e1[1] * e2[2] - e1[2] * e2[1];
    double cy = e1[2] * e2[0] - e1[0] * e2[2];
    double cz = e1[0] * e2[1] - e1[1] * e2[0];
    if (cx == 0 && cy == 0 && cz == 0) ++n;
  }
  return n;
}

}  // namespace ssv
